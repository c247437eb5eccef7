#ecord of thee
  config: ../ive end  {ate-133








, record CWRU drive end  {flow} ma130, kind: diagnose, rec diagnose, record: "${BEARINGC#L_DATA_DIR}/130.matdiagnose-131, kind: diagnose? record: "${BEARINGCAL_Dkind: dia}/133.mat"}





ire 