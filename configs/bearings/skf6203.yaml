# SKF 6203-2RS JEM: the CWRU fan-end bearing (CWRU Bearing Data Center; docs/model.md §1).
# Fault multiples of shaft speed: BPFI 4.9469, BPFO 3.0530, FTF 0.3817, 2·BSF 3.9874.
name: SKF 6203-2RS JEM
balls: 8
ball_diameter_in: 0.2656
pitch_diameter_in: 1.122
contact_angle_deg: 0
inner_conformity: 0.52
outer_conformity: 0.52
youngs_modulus_pa: 2.08e11
poisson_ratio: 0.3
