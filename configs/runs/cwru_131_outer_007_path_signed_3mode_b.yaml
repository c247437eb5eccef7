# CWRU 131 as cwru_131_outer_007_path_signed.yaml (the second mode negative), with a third, positive
# mode at 4.4 kHz: its starting mass 27.5 kg cancels what is left of the first two fitted mass lines
# (1/4.53 - 1/3.89 + 1/27.5 = 0, the joint fit of calibrate_130_133_path_signed.yaml).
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
    - {frequency_hz: 2775, damping_ratio: 0.018, modal_mass_kg: 4.53}
    - {frequency_hz: 3485, damping_ratio: 0.014, modal_mass_kg: 3.89, sign: -1}
    - {frequency_hz: 4400, damping_ratio: 0.02, modal_mass_kg: 27.5}
simulation:
  output_fs_hz: 12000
  duration_s: 1.0
  transient_s: 0.1
