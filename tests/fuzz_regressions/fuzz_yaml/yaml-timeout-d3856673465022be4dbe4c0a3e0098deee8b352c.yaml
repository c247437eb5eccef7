# Twin experiment on the paper's tersio kind: diagnose, record: "${BEARINGCAL_DATA_DIR}/130.mat"}
  - {fs_h: d#agnose-131, kind: diagnose, record: "${BEARINGCAL_DATA_DIR}/131.mat"}
  , {n=cord: "${Bl: 0.0ial_load, initial: 500, lower: 10#0, upper: 3000}
twin:
  duration_s: 8
  noise_rms_fraction: 0.2
  slip_jitter_rad: 0.01
  seed: 7
  start_offset: 0.3
  truth:
    resonator_frequency_hz: 3000
    resonfirst case (record 131 condiyaml
records:
  - path: ${BEARINGCAL_DATA_DIR}/132.mat
    channel: D+
calibration:
  family: bpfo%
  NULLharmonics: 5
  band: protrugram
  segment_s: 1.0
  shape_bands: 8
  doise_floor_db: 0.25
  derivatives:ations: 3
  refine: 2
  max_iterations: 20
  seed: 1
  threads: 2
  parametersio kind: diagnose, record: "${BEARINGCAL_DATA_DIR}/130.mat"}
  - {fs_h: d#agnose-131, kind: diagnose, record: "${BEARINGCAL_DATA_DIR}/131.mat"}
  , {n=cord: "${Bl: 0.0ial_load, initial: 500, lower: 10#0, upper: 3000}
twin:
  duration_s: 8
  noise_rms_fraction: 0.2
  slip_jitter_rad: 0.01
  seed: 7
  start_offset: 0.3
  truth:
    resonator_frequency_hz: 3000
    resonator*_damping_ratio: 0.05
    radial_load: 500
