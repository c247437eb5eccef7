# The amplitude-gap issue's model comparison: three variants of the model, each fitted to CWRU
# 130 and 132 and judged first by how well it predicts 131 and 133, which it was not fitted to.
#   resonator       the paper's unit resonator (f_r, ζ_r, load, loss factor free)
#   path+slip       the transfer path's two modes (6 parameters) and slip as a process
#   path+slip+pit   the same with the EDM pit's geometric profile instead of the sine entry
# bearingcal compare --config=configs/comparisons/predict_131_133.yaml --out_dir=out/compare
variants:
  - {name: resonator, config: ../calibrations/calibrate_130_132_predict.yaml}
  - {name: path+slip, config: ../calibrations/calibrate_130_132_predict_path.yaml}
  - {name: path+slip+pit, config: ../calibrations/calibrate_130_132_predict_path_pit.yaml}
