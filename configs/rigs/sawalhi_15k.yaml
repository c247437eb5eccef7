# Sawalhi-type 5-DOF rig with the published 15 kHz, 5 % unit resonator (docs/model.md §6:
# k_r = 8.8826e9 N/m, c_r = 9424.8 N s/m with m_r = 1 kg). Needs 48 kHz output to be seen.
name: Sawalhi-type rig, resonator at 15 kHz
shaft:
  mass_kg: 3.2638
  stiffness_n_per_m: 7.42e7
  damping_n_s_per_m: 1376.8
pedestal:
  mass_kg: 6.638
  stiffness_n_per_m: 1.51e7
  damping_n_s_per_m: 2210.7
resonator:
  mass_kg: 1.0
  stiffness_n_per_m: 8.8826e9
  damping_n_s_per_m: 9424.8
