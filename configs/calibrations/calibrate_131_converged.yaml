# CWRU 131 with two free parameters that the record determines and that end inside their bounds:
# the resonator frequency (started at the band's centre) and a sensor gain (a transfer factor
# between the model's unit resonator and the accelerometer: not physics). The resonator's damping
# coefficient stays the rig's (ζ_r = 0.05 at the rig's 3.3 kHz, 0.061 at the fitted frequency);
# load, loss factor and the rest stay at the model's values. With ζ_r free the fit drives it to
# its lower bound whatever that bound is (0.005 or 0.0005: the measured band shape wants a sharper
# resonance than the model gives), so ζ_r is left out here; calibrate_131.yaml frees it and ends
# NO_CONVERGENCE at its bound. This config converges (7 iterations): the README's "a converged
# fit" table and tests/calibrate_real_test.cc hold its figures.
model: ../runs/cwru_131_outer_007.yaml
records:
  - path: ${BEARINGCAL_DATA_DIR}/131.mat
    channel: DE
calibration:
  family: bpfo
  harmonics: 5
  band: protrugram
  segment_s: 1.0
  shape_bands: 8
  derivatives: autodiff
  starts: 0
  refine: 1
  max_iterations: 50
  seed: 1
  threads: 2
  parameters:
    - {name: resonator_frequency_hz, lower: 1000, upper: 5500}
    - {name: sensor_gain, initial: 1.0, lower: 0.2, upper: 20.0}
