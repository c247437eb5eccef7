# CWRU 130-133 (0.007 in outer race, 0-3 hp) fitted jointly with the transfer path, the slip process and the rig's radial load under a prior: the paper's 500 N is the nominal value, the rotor's weight share the prior.
# Free: each path mode's frequency, damping ratio and effective modal mass at the sensor, and the
# bearing's radial load under a log-normal prior from the rig (below). Profiled: the cage-speed
# spread. Measured (README, "The gap explained"): the data cannot tell the load from the modal
# masses (correlation 0.996), and at a reduced chi2 near 470 the prior cannot hold it either: the
# load runs to its 10 N bound.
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
  cage_speed_sd_grid_percent: [0.5, 1, 2]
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

    # The rig's only radial load is the rotor's weight (shared/data/cwru/README.md). The drive-end
    # bearing carries about half the weight of the motor's rotor and shaft (5-10 kg for a 2 hp
    # four-pole motor, a class figure [M], not this motor's catalogue value) plus a share of the
    # coupling's: 25-75 N; docs/model.md's S2 shaft mass, 3.26 kg, gives 32 N. Log-normal prior,
    # median 50 N, factor 2 at one sigma.
    - name: radial_load
      initial: 100
      lower: 10
      upper: 1000
      prior: {median: 50, factor: 2, source: "rotor weight share: half of 5-10 kg of rotor and shaft (2 hp four-pole motor, class figure) plus the coupling's share; S2 shaft mass 3.26 kg = 32 N"}
