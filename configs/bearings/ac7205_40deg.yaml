# A 7205-like single-row angular-contact ball bearing, contact angle 40° (the "B" series angle), to
# exercise the contact angle in the fault frequencies (γ = (d/D) cos α). The geometry is
# illustrative, of the 7205 size class (25 mm bore, 52 mm outer diameter: 13 balls of 5/16 in on
# a 38.5 mm pitch circle); it is NOT checked against a manufacturer's catalogue, so do not use it
# to diagnose a real 7205. tests/bearing_test.cc checks this file against the closed forms:
# multiples of shaft speed BPFO 5.47343, BPFI 7.52657, BSF 2.36470, FTF 0.421033.
# The 5-DOF model's contact law is radial (docs/model.md §2 curvatures are for α = 0).
name: 7205-like angular contact, 40 deg
balls: 13
ball_diameter_in: 0.3125
pitch_diameter_mm: 38.5
contact_angle_deg: 40
inner_conformity: 0.52
outer_conformity: 0.52
youngs_modulus_pa: 2.08e11
poisson_ratio: 0.3
