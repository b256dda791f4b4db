# Learning curves per state space (DESIGN section 7).
spaces: [pca, 1d, 2d, 3d]
min_size: 10
max_size: 3000   # training sizes are log-spaced from min_size to this, as the data allows
sizes: 6
repeats: 5       # different training subsets per size
estimator:       # any scikit-learn classifier; random_state is passed in
  _target_: sklearn.ensemble.RandomForestClassifier
  n_estimators: 50
