# CWRU 294 and 295 (fan-end SKF 6203, outer race 0.007 in, 0 and 1 hp; FE channel) fitted jointly
# with the fan end's own transfer path and the slip process.
model: ../runs/cwru_294_fe_outer_007_path.yaml
records:
  - {path: "${BEARINGCAL_DATA_DIR}/294.mat", channel: FE}
  - {path: "${BEARINGCAL_DATA_DIR}/295.mat", channel: FE}
calibration:
  family: bpfo
  harmonics: 5
  band: protrugram
  segment_s: 1.0
  shape_bands: 8
  psd_bands: 16
  psd_range_hz: [800, 4400]
  mean_slip: record
  cage_speed_sd_grid_percent: [0.5, 1, 2]
  derivatives: autodiff
  starts: 4
  start_iterations: 3
  refine: 2
  max_iterations: 30
  seed: 1
  threads: 2
  parameters:
    - {name: path_mode1_frequency_hz, initial: 1100, lower: 800, upper: 1600}
    - {name: path_mode1_damping_ratio, initial: 0.02, lower: 0.002, upper: 0.2}
    - {name: path_mode1_mass_kg, initial: 5.0, lower: 0.05, upper: 200}
    - {name: path_mode2_frequency_hz, initial: 3450, lower: 3000, upper: 4000}
    - {name: path_mode2_damping_ratio, initial: 0.02, lower: 0.002, upper: 0.2}
    - {name: path_mode2_mass_kg, initial: 5.0, lower: 0.05, upper: 200}

