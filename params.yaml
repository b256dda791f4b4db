profile: default
seed: 0
paths:
  simulate: data/simulate
  render: data/render
  segment: data/segment
  featurize: data/featurize
  balance: data/balance
  train: data/train
  models: models
  reports: reports
  figures: reports/figures
  rerun: reports/rerun
rerun:
  samples: 3
actions:
  pull:
    program: pull
    partner: base
    placement:
      ontop: 0.35
      inside: 0.15
      beside: 0.5
      behind: 0.0
    drag_distance: 0.25
    success_distance: 0.15
  push:
    program: push
    partner: base
    placement:
      ontop: 0.35
      inside: 0.15
      beside: 0.5
      behind: 0.0
    push_distance: 0.25
    success_distance: 0.15
  lift:
    program: lift
    partner: base
    placement:
      ontop: 0.3
      inside: 0.35
      beside: 0.35
      behind: 0.0
    lift_height: 0.2
    success_rise: 0.1
  pour:
    program: pour
    partner: base
    placement:
      ontop: 0.3
      inside: 0.35
      beside: 0.35
      behind: 0.0
    lift_height: 0.15
    tilt_deg: 120.0
    success_distance: 0.1
  take:
    program: take
    partner: base
    placement:
      ontop: 0.3
      inside: 0.3
      beside: 0.4
      behind: 0.0
    lift_height: 0.2
    success_rise: 0.1
  put:
    program: put
    partner: base
    placement:
      ontop: 0.2
      inside: 0.2
      beside: 0.6
      behind: 0.0
    carry_height: 0.25
  unobstruct:
    program: unobstruct
    partner: obstacle
    placement:
      ontop: 0.0
      inside: 0.0
      beside: 0.5
      behind: 0.5
    push_distance: 0.3
    max_toy_motion: 0.05
  rake-pull:
    program: rake-pull
    partner: rake
    placement:
      ontop: 0.0
      inside: 0.0
      beside: 0.5
      behind: 0.5
    drag_distance: 0.4
    success_distance: 0.1
  rake-push:
    program: rake-push
    partner: rake
    placement:
      ontop: 0.0
      inside: 0.0
      beside: 0.5
      behind: 0.5
    push_distance: 0.3
    success_distance: 0.1
simulate:
  trials: 300
  time_step: 0.004166666666666667
  robot_scale: 1.7
  settle_max_steps: 480
render:
  camera:
    position:
    - 2.3
    - 0.0
    - 1.6
    target:
    - 0.7
    - 0.0
    - 0.0
    width: 640
    height: 480
    focal_px: 580.0
    near: 0.8
    far: 4.0
segment:
  min_points: 50
featurize:
  d0: 0.01
  dmax: 2.0
  bins_1d: 50
  bins_2d: 15
  bins_3d: 10
  smooth_sigma: 1.0
balance:
  test_fraction: 0.25
train:
  spaces:
  - pca
  - 1d
  - 2d
  - 3d
  min_size: 10
  max_size: 3000
  sizes: 8
  repeats: 5
  estimator:
    _target_: sklearn.ensemble.RandomForestClassifier
    n_estimators: 100
evaluate:
  ci: 0.95
correlate:
  space: 2d
