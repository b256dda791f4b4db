# Grasp the base at its rim or side and lift it.
defaults:
  - lift_schema
  - _self_
program: lift
partner: base
placement:            # mixture weights of the scene layouts (normalised)
  ontop: 0.3
  inside: 0.35
  beside: 0.35
  behind: 0.0
  near: 0.5           # share of beside draws that put the toy right next to the base ...
  near_gap: 0.08      # ... its footprint at most this far (m) from the other's
  spread: 0.9         # ontop/inside toys land within this share of the room left on top (in it)
wait_steps: 60
trials: null          # this action's trials (null: simulate.trials)
grip_depth: 0.03       # fingertips this far below the base's top ...
min_tool_height: 0.008 # ... but never lower than this above the table
rim_inset: 0.006       # the grasp aims this far inside the base's near edge
rim_gap: 0.05          # the fingers open this far apart over the rim
lift_height: 0.20
success_rise: 0.10     # the toy rose at least this much
