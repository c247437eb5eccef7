# The paper's second case on the real record: CWRU 198 (0.014 in outer race, 1772 rpm), drive end.
# Free: the resonator (its frequency starts at the band's centre), the radial load, and the
# contact loss factor; everything else at the model's values (docs/model.md §10).
model: ../runs/cwru_198_outer_014.yaml
records:
  - path: ${BEARINGCAL_DATA_DIR}/198.mat
    channel: DE
calibration:
  family: bpfo
  harmonics: 5
  band: protrugram
  segment_s: 1.0
  shape_bands: 8
  derivatives: autodiff
  starts: 4
  start_iterations: 3
  refine: 2
  max_iterations: 25
  seed: 1
  threads: 2
  parameters:
    - {name: resonator_frequency_hz, lower: 1000, upper: 5500}
    - {name: resonator_damping_ratio, initial: 0.05, lower: 0.005, upper: 0.5}
    - {name: radial_load, initial: 500, lower: 100, upper: 3000}
    - {name: contact_loss_factor, initial: 0.05, lower: 0.005, upper: 0.3}
