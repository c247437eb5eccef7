# Every 0.007 in outer-race record of the CWRU drive end (130-133: 0-3 hp, 1797-1730 rpm), each
# calibrated alone with the config of record 131 (configs/calibrations/calibrate_131.yaml: the
# resonator, the radial load and the contact loss factor free), and each diagnosed first.
#   bearingcal batch --manifest=configs/batches/cwru_outer_007.yaml --out_dir=out/batch_outer_007
# Paths are relative to this file; ${BEARINGCAL_DATA_DIR} defaults to ../shared/data/cwru beside
# the source tree. Quote a value holding ${...} inside a {flow} map.
defaults:
  kind: calibrate
  config: ../calibrations/calibrate_131.yaml
  bearing: ../bearings/skf6205.yaml
items:
  - {name: diagnose-130, kind: diagnose, record: "${BEARINGCAL_DATA_DIR}/130.mat"}
  - {name: diagnose-131, kind: diagnose, record: "${BEARINGCAL_DATA_DIR}/131.mat"}
  - {name: diagnose-132, kind: diagnose, record: "${BEARINGCAL_DATA_DIR}/132.mat"}
  - {name: diagnose-133, kind: diagnose, record: "${BEARINGCAL_DATA_DIR}/133.mat"}
  - {name: calibrate-130, record: "${BEARINGCAL_DATA_DIR}/130.mat"}
  - {name: calibrate-131, record: "${BEARINGCAL_DATA_DIR}/131.mat"}
  - {name: calibrate-132, record: "${BEARINGCAL_DATA_DIR}/132.mat"}
  - {name: calibrate-133, record: "${BEARINGCAL_DATA_DIR}/133.mat"}
