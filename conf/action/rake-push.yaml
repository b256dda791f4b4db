# Lower the rake where it is held, push it away from the robot.
defaults:
  - rake-push_schema
  - _self_
program: rake-push
partner: rake
placement:            # mixture weights of the scene layouts (normalised)
  ontop: 0.0
  inside: 0.0
  beside: 0.5
  behind: 0.5
  near: 0.8           # share of beside draws that put the toy right next to the rake's head ...
  near_gap: 0.08      # ... its footprint at most this far (m) from the other's
  spread: 0.9         # (no ontop or inside scenes here)
wait_steps: 60
trials: null          # this action's trials (null: simulate.trials)
hold_height: 0.12
head_side: near       # `behind` scenes put the head between the robot and the toy
tine_clearance: 0.005
push_distance: 0.30
success_distance: 0.10
