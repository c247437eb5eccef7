# CWRU 131 (drive end, outer race 0.007 in at 6 o'clock, 1 hp) as cwru_131_outer_007_path.yaml, with
# a four-mode transfer path of the drive-end housing in place of its two modes (docs/model.md
# §12.1): the records' spectra (Welch PSD, 2.0-4.4 kHz) show two broad humps, 2.45-2.9 and
# 3.2-3.65 kHz, that fall 25 dB within 600 Hz above them, and the demodulation bands that the
# protrugram picks on 130 and 133 (1.56-2.76 kHz) carry a hump near 1.7 kHz with a notch at
# 2.0-2.15 kHz. Two modes cannot give broad humps with steep skirts: the joint fit of 130-133 puts
# both at sharp peaks (ζ 0.005-0.01) and leaves a reduced χ² of 499. Here a mode below the band
# (near 1.9 kHz), one per hump, and a fourth above the upper hump whose modal constant is negative
# (sign: -1, a transfer FRF: its mass line cancels the others' so the response falls above it).
# Nominal values as the two-mode path's: the paper's pedestal mass 6.638 kg and resonator damping
# ratio 0.05 on each mode, at frequencies inside the humps; the calibrations start elsewhere.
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
    - {frequency_hz: 1750, damping_ratio: 0.05, modal_mass_kg: 6.638}
    - {frequency_hz: 2800, damping_ratio: 0.05, modal_mass_kg: 6.638}
    - {frequency_hz: 3450, damping_ratio: 0.05, modal_mass_kg: 6.638, sign: -1}
    - {frequency_hz: 3650, damping_ratio: 0.05, modal_mass_kg: 6.638}
simulation:
  output_fs_hz: 12000
  duration_s: 1.0
  transient_s: 0.1
