# The paper's second case: CWRU record 198, SKF 6205 drive end, 0.014 in outer-race fault at
# 6 o'clock, 1772 rpm (1 hp), with the paper's 500 N radial load carried by the bearing and its
# lubricant (LGMT3 base oil). Starting values of docs/model.md §10.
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
  entrainment_speed_m_s: 3.0   # the paper's value; omit for the kinematic 1.74 m/s
defect:
  location: outer_race
  profile: sine_entry
  length_in: 0.014
  depth_in: 0.011
  angle_deg: 270
  entry_fraction: 0.2
contact:
  clearance_um: 5
  loss_factor: 0.05
  damping_excitation: bpfo
  friction_coefficient: 0.01
slip:
  jitter_rad: 0.01
  seed: 1
sensor:
  output: resonator
  unit: m_s2
simulation:
  output_fs_hz: 12000
  duration_s: 1.0
  transient_s: 0.1
