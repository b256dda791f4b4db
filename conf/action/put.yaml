# Take the toy, carry it above the base, open the gripper.
defaults:
  - put_schema
  - _self_
program: put
partner: base
placement:            # mixture weights of the scene layouts (normalised)
  ontop: 0.2
  inside: 0.2
  beside: 0.6
  behind: 0.0
  near: 0.5           # share of beside draws that put the toy right next to the base ...
  near_gap: 0.08      # ... its footprint at most this far (m) from the other's
  spread: 0.9         # ontop/inside toys land within this share of the room left on top (in it)
wait_steps: 60
trials: null          # this action's trials (null: simulate.trials)
grip_depth: 0.04
min_tool_height: 0.008
carry_height: 0.25     # carried this far above the base's top
release_height: 0.03   # released with the toy's bottom this far above the base's top
