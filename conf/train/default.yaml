# Learning curves per state space (docs/SPEC.md section 8). The spaces: pca; the paper's extended
# spaces 1d, 2d, 3d (PCA + one histogram); the histograms alone; and two baselines, the
# centroid distance alone and the ground-truth relation label (an oracle ceiling).
spaces: [pca, 1d, 2d, 3d, hist1d, hist2d, hist3d, distance, relation]
min_size: 10
max_size: 3000   # training sizes are log-spaced from min_size to this, as the training pool allows
sizes: 6         # log-spaced sizes (the last is the whole pool when it is below max_size)
# different stratified training subsets per size, the same for every space. Four, not five,
# keep nine spaces' fits within the default run's budget for train (benchmarks/train.py);
# evaluate's intervals resample the test scenes too, which dominate their width.
repeats: 4
estimator:       # any scikit-learn classifier with predict_proba; random_state is passed in
  _target_: sklearn.ensemble.RandomForestClassifier
  # at a few hundred scenes sklearn's cost is mostly per tree, little per scene: trees,
  # spaces and repeats, not the pool, set train's cost
  n_estimators: 50
# Calibration of the final models' P(success), always on scenes of the training pool that the
# calibrated model did not see: sigmoid (Platt scaling), isotonic, or none (the forest's votes).
# calibration_folds >= 2: out-of-fold votes of that many stratified folds calibrate the forest
# fitted on the whole pool; 0: the forest is fitted on the pool less a stratified
# calibration_fraction, which calibrates it.
calibration: sigmoid
calibration_folds: 5
calibration_fraction: 0.25
