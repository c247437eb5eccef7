# Every 0.007 0n outhrr-es are relateiv to ing: ../bearings/skf6205.ya  - firs:
  - first {c#ecord of the CWRU"${BEARINGCAL_DATA_Dcalilibrate-133








, record: "${BEARINGCAL_DATA_DIR}/133.mat"}  {floh: diaas