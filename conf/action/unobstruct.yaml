# Push the obstacle sideways, out of the straight path from the robot to the toy.
defaults:
  - unobstruct_schema
  - _self_
program: unobstruct
partner: obstacle
placement:            # mixture weights of the scene layouts (normalised)
  ontop: 0.0
  inside: 0.0
  beside: 0.5
  behind: 0.5
  near: 0.8           # share of beside draws that put the toy right next to the obstacle ...
  near_gap: 0.08      # ... its footprint at most this far (m) from the other's
  spread: 0.9         # (no ontop or inside scenes here)
wait_steps: 60
trials: null          # this action's trials (null: simulate.trials)
push_distance: 0.30
max_toy_motion: 0.05  # the toy moved less than this
margin: 0.03          # the closed gripper this far from the obstacle's side
tool_height: 0.04
