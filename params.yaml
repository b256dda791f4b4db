profile: default
conf_digest: 18f7d058e4761091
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
      near: 0.5
      near_gap: 0.08
      spread: 0.9
    wait_steps: 60
    trials: null
    drag_distance: 0.25
    success_distance: 0.15
    margin: 0.045
    tool_height: 0.006
  push:
    program: push
    partner: base
    placement:
      ontop: 0.35
      inside: 0.15
      beside: 0.5
      behind: 0.0
      near: 0.5
      near_gap: 0.08
      spread: 0.9
    wait_steps: 60
    trials: null
    push_distance: 0.25
    success_distance: 0.15
    margin: 0.045
    tool_height: 0.006
  lift:
    program: lift
    partner: base
    placement:
      ontop: 0.3
      inside: 0.35
      beside: 0.35
      behind: 0.0
      near: 0.5
      near_gap: 0.08
      spread: 0.9
    wait_steps: 60
    trials: null
    grip_depth: 0.03
    min_tool_height: 0.008
    rim_inset: 0.006
    rim_gap: 0.05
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
      near: 0.5
      near_gap: 0.08
      spread: 0.9
    wait_steps: 180
    trials: null
    grip_depth: 0.03
    min_tool_height: 0.008
    rim_inset: 0.006
    rim_gap: 0.05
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
      near: 0.5
      near_gap: 0.08
      spread: 0.9
    wait_steps: 60
    trials: null
    grip_depth: 0.04
    min_tool_height: 0.008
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
      near: 0.5
      near_gap: 0.08
      spread: 0.9
    wait_steps: 60
    trials: null
    grip_depth: 0.04
    min_tool_height: 0.008
    carry_height: 0.25
    release_height: 0.03
  unobstruct:
    program: unobstruct
    partner: obstacle
    placement:
      ontop: 0.0
      inside: 0.0
      beside: 0.5
      behind: 0.5
      near: 0.8
      near_gap: 0.08
      spread: 0.9
    wait_steps: 60
    trials: null
    push_distance: 0.3
    max_toy_motion: 0.05
    margin: 0.03
    tool_height: 0.04
  rake-pull:
    program: rake-pull
    partner: rake
    placement:
      ontop: 0.0
      inside: 0.0
      beside: 0.5
      behind: 0.5
      near: 0.8
      near_gap: 0.08
      spread: 0.9
    wait_steps: 60
    trials: null
    hold_height: 0.12
    head_side: far
    tine_clearance: 0.005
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
      near: 0.8
      near_gap: 0.08
      spread: 0.9
    wait_steps: 60
    trials: null
    hold_height: 0.12
    head_side: near
    tine_clearance: 0.005
    push_distance: 0.3
    success_distance: 0.1
simulate:
  trials: 700
  time_step: 0.004166666666666667
  solver_iterations: 20
  robot_scale: 1.7
  table_friction: 0.5
  settle_max_steps: 480
  settle_speed: 0.005
  settle_attempts: 4
  min_radius: 0.45
  max_radius: 1.15
  max_bearing_deg: 75.0
  workspace_radius: 1.8
  beside_max_radius: 1.4
  drop_height: 0.01
  arm_speed: 1.2
  descend_speed: 0.6
  action_max_seconds: 6.0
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
    up:
    - 0.0
    - 0.0
    - 1.0
    width: 640
    height: 480
    focal_px: 580.0
    near: 0.8
    far: 4.0
    clip_near: 0.05
    clip_far: 20.0
  noise:
    axial:
      enabled: true
      base: 0.0012
      quadratic: 0.0019
      offset: 0.4
      angular: 0.0001
      min_angle_deg: 60.0
    lateral:
      enabled: true
      base_px: 0.8
      angular: 0.035
      max_px: 3.0
    quantisation:
      enabled: true
      baseline: 0.075
      subpixel: 0.125
    shadow:
      enabled: true
    grazing:
      enabled: true
      max_angle_deg: 78.0
    colour:
      enabled: true
      std: 2.0
  light:
    direction:
    - 1.0
    - 0.5
    - 2.0
    ambient: 0.6
    diffuse: 0.4
    specular: 0.0
    shadow: false
  window:
    enabled: true
    margin_px: 2
    join_px: 16000
  depth_storage:
    step_m: 0.0001
segment:
  min_points: 10
  max_chroma_distance: 0.06
  min_brightness: 60
  rim_filter: true
  rim_tolerance: 0.02
featurize:
  d0: 0.01
  dmax: 2.0
  bins_1d: 50
  bins_2d: 15
  bins_3d: 10
  smooth_sigma: 1.0
  method: fast
balance:
  test_fraction: 0.25
  caliper: 0.0
  unseen_objects:
  - pot
  - duck
  - fence
  - L-hook
train:
  spaces:
  - pca
  - 1d
  - 2d
  - 3d
  - hist1d
  - hist2d
  - hist3d
  - distance
  - relation
  min_size: 10
  max_size: 3000
  sizes: 6
  repeats: 4
  estimator:
    _target_: sklearn.ensemble.RandomForestClassifier
    n_estimators: 50
  calibration: sigmoid
  calibration_folds: 5
  calibration_fraction: 0.25
evaluate:
  ci: 0.95
  bootstrap: 1000
  margin: 0.02
  ece_bins: 10
correlate:
  space: 1d
  threshold: 0.5
