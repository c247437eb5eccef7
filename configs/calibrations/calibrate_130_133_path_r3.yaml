# As calibrate_130_133_path.yaml with the model's features averaged over 3 realisations of its
# cage-speed wander (model_realisations: 3; docs/model.md §12.1), which removed the damping bias
# of the path twins; 3 times the cost of an evaluation. The cage-speed spread is the 2 % that
# calibrate_130_133_path.yaml's profile (0.5, 1, 2 %) chose.
model: ../runs/cwru_131_outer_007_path.yaml
records:
  - {path: "${BEARINGCAL_DATA_DIR}/130.mat", channel: DE}
  - {path: "${BEARINGCAL_DATA_DIR}/131.mat", channel: DE}
  - {path: "${BEARINGCAL_DATA_DIR}/132.mat", channel: DE}
  - {path: "${BEARINGCAL_DATA_DIR}/133.mat", channel: DE}
calibration:
  family: bpfo
  harmonics: 5
  band: protrugram
  segment_s: 1.0
  shape_bands: 8
  psd_bands: 16
  psd_range_hz: [2000, 4400]
  mean_slip: record
  model_realisations: 3
  cage_speed_sd_grid_percent: [2]
  derivatives: autodiff
  starts: 4
  start_iterations: 3
  refine: 2
  max_iterations: 30
  seed: 1
  threads: 2
  parameters:
    - {name: path_mode1_frequency_hz, initial: 2800, lower: 2400, upper: 3100}
    - {name: path_mode1_damping_ratio, initial: 0.01, lower: 0.002, upper: 0.2}
    - {name: path_mode1_mass_kg, initial: 5.0, lower: 0.05, upper: 200}
    - {name: path_mode2_frequency_hz, initial: 3350, lower: 3100, upper: 4000}
    - {name: path_mode2_damping_ratio, initial: 0.01, lower: 0.002, upper: 0.2}
    - {name: path_mode2_mass_kg, initial: 5.0, lower: 0.05, upper: 200}

