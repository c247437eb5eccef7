# twin_131_path.yaml with the two causes of its damping bias removed (README, "Twins with the
# path"): the spectrum feature's background is free (psd_background; the twin's white noise,
# 0.2 x RMS, sits in the measured bands and not in the model's), and the model's features are the
# mean of 3 realisations of its cage-speed wander (model_realisations), as the measured ones are a
# mean over segments. The background's truth is
# not a model value (the noise's share of each band is not known in advance): 0.01 is a
# placeholder, and its coverage row is not a figure.
model: ../runs/cwru_131_outer_007_path.yaml
calibration:
  family: bpfo
  harmonics: 5
  band: protrugram
  segment_s: 1.0
  shape_bands: 8
  psd_bands: 16
  psd_range_hz: [2000, 4400]
  model_realisations: 3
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
    - {name: psd_background, initial: 0.01, lower: 1e-5, upper: 1}
twin:
  duration_s: 8
  noise_rms_fraction: 0.2
  slip_jitter_rad: 0
  seed: 7
  start_offset: 0.1
  truth:
    path_mode1_frequency_hz: 2856
    path_mode1_damping_ratio: 0.005
    path_mode1_mass_kg: 4.7
    path_mode2_frequency_hz: 3345
    path_mode2_damping_ratio: 0.0092
    path_mode2_mass_kg: 3.15
    psd_background: 0.01
