# twin_131_path_bg.yaml with the drive end's four-mode path (cwru_131_outer_007_path4.yaml): the
# "measured" record is the four-mode model at the joint 130-133 fit's values
# (calibrate_130_133_path4.yaml, README "The gap explained"), its own cage-speed realisation
# (twin.seed, the run config's 1 % spread) and white noise 0.2 x RMS; the fit starts 10 % off and
# recovers the twelve path parameters and the spectrum's background from the SES lines, the band
# shape and the spectrum, its features the mean of 3 model realisations. scripts/twin_coverage.sh
# runs it over 20 seeds. The background's truth, 0.01, is a placeholder (its row is no figure).
# The truth is the joint fit with the spectrum over 2-4.4 kHz; the spectrum now covers 1.5-4.4 kHz
# in 20 bands, as in the real-record configs, so that mode 1 (1.9 kHz) is seen by it.
model: ../runs/cwru_131_outer_007_path4.yaml
calibration:
  family: bpfo
  harmonics: 5
  band: protrugram
  segment_s: 1.0
  shape_bands: 8
  psd_bands: 20
  psd_range_hz: [1500, 4400]
  model_realisations: 3
  derivatives: autodiff
  starts: 4
  start_iterations: 3
  refine: 2
  max_iterations: 100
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
    - {name: psd_background, initial: 0.01, lower: 1e-5, upper: 1}
twin:
  duration_s: 8
  noise_rms_fraction: 0.2
  slip_jitter_rad: 0
  seed: 7
  start_offset: 0.1
  truth:
    path_mode1_frequency_hz: 1902
    path_mode1_damping_ratio: 0.058
    path_mode1_mass_kg: 43.4
    path_mode2_frequency_hz: 2744
    path_mode2_damping_ratio: 0.0233
    path_mode2_mass_kg: 4.47
    path_mode3_frequency_hz: 3444
    path_mode3_damping_ratio: 0.0249
    path_mode3_mass_kg: 2.64
    path_mode4_frequency_hz: 3851
    path_mode4_damping_ratio: 0.0388
    path_mode4_mass_kg: 11.3
    psd_background: 0.01
