# twin_131_path4.yaml with priors on the four modes' damping ratios: the twin of a MAP fit. Each
# ratio carries a log-normal prior of median 0.03 and factor 3 (95 % within 0.0035-0.26; bolted
# steel machine structures are damped 1-5 % of critical: a class figure, not this housing's
# measurement), the same for every mode and not centred on the truth (0.023-0.058). The 95 %
# intervals of the MAP fit are then to hold the truth as the plain fit's do, and the report says
# per mode how far the data moved each ratio from its prior (posterior sd / prior sd).
# scripts/twin_coverage.sh runs it over 20 seeds.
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
    - name: path_mode1_damping_ratio
      initial: 0.01
      lower: 0.002
      upper: 0.2
      prior: {median: 0.03, factor: 3, source: "structural damping of bolted steel machine structures, 1-5 % of critical (class figure)"}
    - {name: path_mode1_mass_kg, initial: 8.0, lower: 0.05, upper: 200}
    - {name: path_mode2_frequency_hz, initial: 2800, lower: 2400, upper: 3100}
    - name: path_mode2_damping_ratio
      initial: 0.01
      lower: 0.002
      upper: 0.2
      prior: {median: 0.03, factor: 3, source: "structural damping of bolted steel machine structures, 1-5 % of critical (class figure)"}
    - {name: path_mode2_mass_kg, initial: 8.0, lower: 0.05, upper: 200}
    - {name: path_mode3_frequency_hz, initial: 3450, lower: 3100, upper: 3700}
    - name: path_mode3_damping_ratio
      initial: 0.01
      lower: 0.002
      upper: 0.2
      prior: {median: 0.03, factor: 3, source: "structural damping of bolted steel machine structures, 1-5 % of critical (class figure)"}
    - {name: path_mode3_mass_kg, initial: 8.0, lower: 0.05, upper: 200}
    - {name: path_mode4_frequency_hz, initial: 3650, lower: 3300, upper: 4200}
    - name: path_mode4_damping_ratio
      initial: 0.01
      lower: 0.002
      upper: 0.2
      prior: {median: 0.03, factor: 3, source: "structural damping of bolted steel machine structures, 1-5 % of critical (class figure)"}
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
