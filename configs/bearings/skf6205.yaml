# SKF 6205-2RS JEM: the CWRU drive-end bearing (CWRU Bearing Data Center; docs/model.md §1).
# Fault multiples of shaft speed: BPFI 5.4152, BPFO 3.5848, FTF 0.39828, 2·BSF 4.7135.
name: SKF 6205-2RS JEM
balls: 9
ball_diameter_in: 0.3126
pitch_diameter_in: 1.537
contact_angle_deg: 0
# Groove conformity f = r_groove / d (assumed; docs/model.md §2 gives K_b = 9.30e9 N/m^1.5 at 0.52).
inner_conformity: 0.52
outer_conformity: 0.52
youngs_modulus_pa: 2.08e11
poisson_ratio: 0.3
