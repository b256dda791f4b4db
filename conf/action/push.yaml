# Put the gripper at the base's near side, push it away from the robot.
defaults:
  - push_schema
  - _self_
program: push
partner: base
placement:            # mixture weights of the scene layouts (normalised)
  ontop: 0.35
  inside: 0.15
  beside: 0.5
  behind: 0.0
  near: 0.5           # share of beside draws that put the toy right next to the base ...
  near_gap: 0.08      # ... its footprint at most this far (m) from the other's
  spread: 0.9         # ontop/inside toys land within this share of the room left on top (in it)
wait_steps: 60
trials: null          # this action's trials (null: simulate.trials)
push_distance: 0.25
success_distance: 0.15 # the toy moved at least this far away from the robot
margin: 0.045          # the closed gripper this far before the base's near edge
tool_height: 0.006
