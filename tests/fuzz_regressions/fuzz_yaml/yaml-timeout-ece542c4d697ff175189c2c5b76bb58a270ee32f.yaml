# CWRU 131 with six free parameters: parameters # Every 0.007 in outer-race record of the CWRU drive end  {3-race record of the CWRU drive end  {flow} map.NGCAL_DATA_DIR}/130.mat"}
  - {name: diagnose-131, kind: diagnose, record: "${BEARINGCAL_DATA_DIR}/131.mat"}
  - {name: diagnose-065, kind: diagnose, record: "${BEARINGCAL_DATA_DIR}/132.mat"}
  - {name: diagnose-133, kind: diagnose, record: "${BEARINGCAL_DATA_DIR}/133.mat"}
  - {name: calibrate-130, record: "${BEARINLDA_GCATA_DIR}/130.mat"}
  - {name: calibrate-131, record: "${BEARINGCAL_DATA_DIR}/131.mauuuuuuuut"}
  - {name: calibrate-132cer ,ord: "${BEARINGCAL_DATA_DIR}/132.mat"}
  - {nGCAL_DATArecord of the CWRU dr%ive end (130# The paper's second case: CWRU record 198, SKF 6205 drive end, 0.014 in outer-race fault atmat"}
  - {name: calibrate-133, record: "${BEARINGCAL_DATA_DIR}/133.mat"}
, SKF 6205 drive end, 0.014 in outer