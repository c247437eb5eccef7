# CWRU 294 and 295 (fan-end SKF 6203, outer race 0.007 in, 0 and 1 hp; FE channel) fitted jointly
# with the fan end's four-mode transfer path (cwru_294_fe_outer_007_path4.yaml) and the slip
# process. Free: the four modes' frequencies, damping ratios and effective masses (12). Profiled:
# the cage-speed spread on a 0.1-2 % grid, shared, then each record's own. 32 multi-starts and 4
# full runs.
# Whole search at every grid point (grid_search: full): a continuation along the grid ends at a
# higher cost here (734 against 635; 294 5.99 against 5.01 dB).
model: ../runs/cwru_294_fe_outer_007_path4.yaml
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
  cage_speed_sd_grid_percent: [0.1, 0.25, 0.5, 1, 2]
  cage_speed_sd_per_record: true
  grid_search: full
  derivatives: autodiff
  starts: 32
  start_iterations: 5
  refine: 4
  max_iterations: 100
  seed: 1
  threads: 2
  parameters:
    - {name: path_mode1_frequency_hz, initial: 1050, lower: 800, upper: 1600}
    - {name: path_mode1_damping_ratio, initial: 0.01, lower: 0.002, upper: 0.2}
    - {name: path_mode1_mass_kg, initial: 8.0, lower: 0.05, upper: 200}
    - {name: path_mode2_frequency_hz, initial: 2150, lower: 1600, upper: 2800}
    - {name: path_mode2_damping_ratio, initial: 0.01, lower: 0.002, upper: 0.2}
    - {name: path_mode2_mass_kg, initial: 8.0, lower: 0.05, upper: 200}
    - {name: path_mode3_frequency_hz, initial: 3400, lower: 2800, upper: 3650}
    - {name: path_mode3_damping_ratio, initial: 0.01, lower: 0.002, upper: 0.2}
    - {name: path_mode3_mass_kg, initial: 8.0, lower: 0.05, upper: 200}
    - {name: path_mode4_frequency_hz, initial: 3800, lower: 3500, upper: 4800}
    - {name: path_mode4_damping_ratio, initial: 0.01, lower: 0.002, upper: 0.2}
    - {name: path_mode4_mass_kg, initial: 8.0, lower: 0.05, upper: 200}
