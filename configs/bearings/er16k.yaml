# Rexnord ER-16K: the SpectraQuest machine-fault-simulator bearing of the paper's second rig
# (geometry from the manufacturer's catalogue as recalled in docs/model.md §1 [M]; it reproduces the
# catalogue multiples BPFO 3.572, BPFI 5.428, FTF 0.397).
name: Rexnord ER-16K
balls: 9
ball_diameter_in: 0.3125
pitch_diameter_in: 1.516
contact_angle_deg: 0
inner_conformity: 0.52
outer_conformity: 0.52
youngs_modulus_pa: 2.08e11
poisson_ratio: 0.3
