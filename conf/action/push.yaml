# Put the gripper at the base's near side, push it away from the robot.
defaults:
  - push_schema
  - _self_
program: push
partner: base
placement: {ontop: 0.35, inside: 0.15, beside: 0.5, behind: 0.0}
push_distance: 0.25
success_distance: 0.15
