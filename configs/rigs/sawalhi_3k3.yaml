# Sawalhi-type 5-DOF rig (docs/model.md §6: the structural values of the public Modelica bench S2,
# also in S4), with the unit resonator re-tuned from 15 kHz to 3.3 kHz so that it lies inside the
# 6 kHz Nyquist band of the 12 kHz CWRU records (docs/model.md §8, §10).
name: Sawalhi-type rig, resonator at 3.3 kHz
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
  frequency_hz: 3300
  damping_ratio: 0.05
