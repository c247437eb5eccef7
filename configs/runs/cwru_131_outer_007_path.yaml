# CWRU 131 (drive end, outer race 0.007 in at 6 o'clock, 1 hp) as cwru_131_outer_007.yaml, with the
# amplitude-gap issue's two mechanisms in place of the paper's unit resonator and per-ball jitter:
# - the transfer path: two structural modes of the drive-end housing driven by the bearing force
#   (docs/model.md §9); their starting values are the two humps of the record's own spectrum
#   (Welch PSD of 131's DE channel: 2.77-2.87 kHz and 3.29-3.51 kHz); calibrations free them;
# - slip as a process: the cage speed wanders about its mean with a 1 % standard deviation and a
#   0.1 s correlation time (docs/model.md §1.3); the mean slip comes from each record's own BPFO
#   line when a calibration says mean_slip: record.
# The path's nominal values (what a calibration's nominal gap and its attribution start from)
# are the paper's dynamic constants put on the path: each mode's effective mass is the rig's
# pedestal mass (6.638 kg, rigs/sawalhi_3k3.yaml, S2) and its damping ratio the unit
# resonator's (0.05); only the frequencies come from the record's spectrum. The calibrations
# start elsewhere (their own initial values).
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
    - {frequency_hz: 2800, damping_ratio: 0.05, modal_mass_kg: 6.638}
    - {frequency_hz: 3350, damping_ratio: 0.05, modal_mass_kg: 6.638}
simulation:
  output_fs_hz: 12000
  duration_s: 1.0
  transient_s: 0.1
