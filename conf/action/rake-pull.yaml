# Lower the rake where it is held, drag it towards the robot.
defaults:
  - rake-pull_schema
  - _self_
program: rake-pull
partner: rake
placement: {ontop: 0.0, inside: 0.0, beside: 0.5, behind: 0.5}
drag_distance: 0.40
success_distance: 0.10
