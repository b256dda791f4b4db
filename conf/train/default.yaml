# Learning curves per state space (docs/SPEC.md section 8).
spaces: [pca, 1d, 2d, 3d]
min_size: 10
max_size: 3000   # training sizes are log-spaced from min_size to this, as the training pool allows
sizes: 6         # log-spaced sizes (the last is the whole pool when it is below max_size)
repeats: 5       # different stratified training subsets per size, the same for every space
estimator:       # any scikit-learn classifier with predict_proba; random_state is passed in
  _target_: sklearn.ensemble.RandomForestClassifier
  # 50 trees keep the default run's 9 actions x 4 spaces x 6 sizes x 5 repeats of fits
  # affordable on two cores (benchmarks/train.py): sklearn's cost here is per tree, not per scene
  n_estimators: 50
