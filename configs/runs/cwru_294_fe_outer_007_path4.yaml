# CWRU 294/295 (fan-end SKF 6203, outer race 0.007 in, 0 and 1 hp; FE channel) as
# cwru_294_fe_outer_007_path.yaml, with a four-mode path of the fan-end housing: its spectrum (FE,
# 0.8-4.4 kHz in 225 Hz bands) has humps at 0.8-1.25, 1.9-2.4 and 3.05-3.7 kHz, and 295's
# demodulation band (3.55-4.75 kHz) falls 40 dB from its bottom to its top. One mode per low hump
# and two on the upper one, all of positive modal constant (with the third negative the fit
# merges modes 3 and 4 into a cancelling pair). Nominal values as the two-mode path's: 6.638 kg and
# ζ 0.05 on each mode.
bearing: ../bearings/skf6203.yaml
rig: ../rigs/sawalhi_3k3.yaml
operating:
  speed_rpm: 1797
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
    - {frequency_hz: 1050, damping_ratio: 0.05, modal_mass_kg: 6.638}
    - {frequency_hz: 2150, damping_ratio: 0.05, modal_mass_kg: 6.638}
    - {frequency_hz: 3400, damping_ratio: 0.05, modal_mass_kg: 6.638}
    - {frequency_hz: 3800, damping_ratio: 0.05, modal_mass_kg: 6.638}
simulation:
  output_fs_hz: 12000
  duration_s: 1.0
  transient_s: 0.1
