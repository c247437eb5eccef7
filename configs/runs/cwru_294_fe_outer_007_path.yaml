# CWRU 294/295 (FAN-END bearing SKF 6203, outer race 0.007 in at 6 o'clock, 0 and 1 hp; read the
# FE channel) with the transfer path and the slip process. The fan-end housing is another path:
# its spectrum (294, FE) has humps at 1.0-1.1 kHz and 3.3-3.6 kHz, where the modes start. The rig
# (shaft, pedestal) is the drive end's; the bearing load is the paper's 500 N.
# The path's nominal values (what a calibration's nominal gap and its attribution start from)
# are the paper's dynamic constants put on the path: each mode's effective mass is the rig's
# pedestal mass (6.638 kg, rigs/sawalhi_3k3.yaml, S2) and its damping ratio the unit
# resonator's (0.05); only the frequencies come from the record's spectrum. The calibrations
# start elsewhere (their own initial values).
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
    - {frequency_hz: 1100, damping_ratio: 0.05, modal_mass_kg: 6.638}
    - {frequency_hz: 3450, damping_ratio: 0.05, modal_mass_kg: 6.638}
simulation:
  output_fs_hz: 12000
  duration_s: 1.0
  transient_s: 0.1
