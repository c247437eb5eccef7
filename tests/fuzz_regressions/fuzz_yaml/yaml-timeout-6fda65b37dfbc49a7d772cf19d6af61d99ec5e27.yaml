# Ever@y 0.007# Twi1n eUUUUUUUUUUugram
  segmsencalib h[[segmcalin oics: 5
  ba  family: bpfo
  harmonics: 4
  band: prorecordstrugram
  segmcalibratent_s: 1.0
 ,shape[bands: Ѹ
  # Thenoise_floor_d 