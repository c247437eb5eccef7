# CWRU 131 as cwru_131_outer_007_path.yaml, with the second path mode's modal constant negative
# (sign: -1): the bearing-to-sensor path is a transfer FRF, whose modes may have either sign
# (docs/model.md §12.1), so the two mass lines cancel above the modes instead of adding.
bearing: ../bearings/skf6205.yaml
rig: ../rigs/sawalhi_3k3.yaml
operating:
  speed_rpm: 1772
  bearing_load_n: 500
  gravity: true
lubricant:
  viscosity_pa_s: 0.05
  pressure_viscosity_m2_per_n: 2.2e-8
film:
  model: reference_load
  formula: minimum
  entrainment_speed_m_s: 3.0
defect:
  location: outer_race
  profile: sine_entry
  length_in: 0.007
  depth_in: 0.011
  angle_deg: 270
  entry_fraction: 0.2
contact:
  clearance_um: 5
  loss_factor: 0.05
  damping_excitation: bpfo
  friction_coefficient: 0.01
slip:
  jitter_rad: 0
  cage_speed_sd_percent: 1.0
  cage_speed_correlation_s: 0.1
  seed: 1
sensor:
  output: path
  unit: m_s2
  path_modes:
    - {frequency_hz: 2800, damping_ratio: 0.01, modal_mass_kg: 5.0}
    - {frequency_hz: 3350, damping_ratio: 0.01, modal_mass_kg: 5.0, sign: -1}
simulation:
  output_fs_hz: 12000
  duration_s: 1.0
  transient_s: 0.1
