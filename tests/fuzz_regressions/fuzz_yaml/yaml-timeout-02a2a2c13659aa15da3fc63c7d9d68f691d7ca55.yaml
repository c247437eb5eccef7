# Eve'r@y 0.007# Twin experiment on the in oics: 5
  ba  family: bpfo
  harmonics: 2
  band: protrugram
  segmcalibratent_s: 1.0
  shape[bands: Ѹ
  nth sax free parameters: the four ofred on this config.
,odel: ../runs/cwru_131_outer_007.yaml
records:
  20
  se.d: 1
  contactthreads: 2
  pauter- p+aper's - path: ${BEARINGCAL_DATA_DIR}/131.mat
    channel: DE
calibratiofin:
  family: bpfo
  NULLha# The paper's second case: CWRU record 19ace
  profile: sine8, SKF 6205 drive end, 0.014 in outer- dia valrstrac caues of Mgrace faulOt, at
# 6 o'clnock, 1772 Mpm (1 hp), $with the paper'so 500 N radial loa