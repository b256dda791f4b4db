# Grasp the toy from above and lift it.
defaults:
  - take_schema
  - _self_
program: take
partner: base
placement:            # mixture weights of the scene layouts (normalised)
  ontop: 0.3
  inside: 0.3
  beside: 0.4
  behind: 0.0
  near: 0.5           # share of beside draws that put the toy right next to the base ...
  near_gap: 0.08      # ... its footprint at most this far (m) from the other's
  spread: 0.9         # ontop/inside toys land within this share of the room left on top (in it)
wait_steps: 60
trials: null          # this action's trials (null: simulate.trials)
grip_depth: 0.04
min_tool_height: 0.008
lift_height: 0.20
success_rise: 0.10     # the toy rose at least this much, held by the gripper
