# CWRU 130-133 (0.007 in outer race, 0-3 hp) fitted jointly with the four-mode transfer path of the drive-end housing (cwru_131_outer_007_path4.yaml), the records' spectra and the slip process.
# Free: the four modes' frequencies, damping ratios and effective modal masses at the sensor (12
# parameters; the signs are the run config's). Profiled: the cage-speed spread on a 0.1-2 % grid,
# shared, then each record's own (slip depends on the running condition). Not free: the gain, the
# load, the contact. 32 multi-starts and 4 full runs at the grid's first
# value; each later value continues from the best fit so far (grid_search: continuation).
# A continuation along the grid ends at the whole search's cost in a third of the time.
# The spectrum feature covers 1.5-4.4 kHz in 20 bands, every mode's range: with 2-4.4 kHz mode 1
# (about 1.9 kHz) was seen only through the SES lines and the band shape, and in the path twins its
# intervals missed the truth in up to half the runs (README, "Twins with the four-mode path").
model: ../runs/cwru_131_outer_007_path4.yaml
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
  psd_bands: 20
  psd_range_hz: [1500, 4400]
  mean_slip: record
  cage_speed_sd_grid_percent: [0.1, 0.25, 0.5, 1, 2]
  cage_speed_sd_per_record: true
  grid_search: continuation
  derivatives: autodiff
  starts: 32
  start_iterations: 5
  refine: 4
  max_iterations: 60
  seed: 1
  threads: 2
  parameters:
    - {name: path_mode1_frequency_hz, initial: 1750, lower: 1400, upper: 2300}
    - {name: path_mode1_damping_ratio, initial: 0.01, lower: 0.002, upper: 0.2}
    - {name: path_mode1_mass_kg, initial: 8.0, lower: 0.05, upper: 200}
    - {name: path_mode2_frequency_hz, initial: 2800, lower: 2400, upper: 3100}
    - {name: path_mode2_damping_ratio, initial: 0.01, lower: 0.002, upper: 0.2}
    - {name: path_mode2_mass_kg, initial: 8.0, lower: 0.05, upper: 200}
    - {name: path_mode3_frequency_hz, initial: 3450, lower: 3100, upper: 3700}
    - {name: path_mode3_damping_ratio, initial: 0.01, lower: 0.002, upper: 0.2}
    - {name: path_mode3_mass_kg, initial: 8.0, lower: 0.05, upper: 200}
    - {name: path_mode4_frequency_hz, initial: 3650, lower: 3300, upper: 4200}
    - {name: path_mode4_damping_ratio, initial: 0.01, lower: 0.002, upper: 0.2}
    - {name: path_mode4_mass_kg, initial: 8.0, lower: 0.05, upper: 200}
