# Grasp the base, lift it, tilt it about the radial axis.
defaults:
  - pour_schema
  - _self_
program: pour
partner: base
placement:            # mixture weights of the scene layouts (normalised)
  ontop: 0.3
  inside: 0.35
  beside: 0.35
  behind: 0.0
  near: 0.5           # share of beside draws that put the toy right next to the base ...
  near_gap: 0.08      # ... its footprint at most this far (m) from the other's
  spread: 0.9         # ontop/inside toys land within this share of the room left on top (in it)
wait_steps: 180
trials: null          # this action's trials (null: simulate.trials)
grip_depth: 0.03
min_tool_height: 0.008
rim_inset: 0.006
rim_gap: 0.05
lift_height: 0.15
tilt_deg: 120.0
success_distance: 0.10 # the toy moved at least this far and rests on the table
