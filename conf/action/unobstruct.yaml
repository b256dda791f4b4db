# Push the obstacle sideways, out of the straight path from the robot to the toy.
defaults:
  - unobstruct_schema
  - _self_
program: unobstruct
partner: obstacle
placement: {ontop: 0.0, inside: 0.0, beside: 0.5, behind: 0.5}
push_distance: 0.30
max_toy_motion: 0.05  # the toy moved less than this
