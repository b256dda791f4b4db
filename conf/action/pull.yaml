# Put the closed gripper behind the base's far side, drag it towards the robot.
defaults:
  - pull_schema
  - _self_
program: pull
partner: base
placement:            # mixture weights of the scene layouts (normalised)
  ontop: 0.35
  inside: 0.15
  beside: 0.5
  behind: 0.0
  near: 0.5           # share of beside draws that put the toy right next to the base ...
  near_gap: 0.08      # ... its footprint at most this far (m) from the other's
  spread: 0.9         # ontop/inside toys land within this share of the room left on top (in it)
wait_steps: 60         # at most this many physics steps after the motion (fewer at rest)
trials: null          # this action's trials (null: simulate.trials)
drag_distance: 0.25    # metres
success_distance: 0.15 # the toy moved at least this far towards the robot
margin: 0.045          # the closed gripper this far beyond the base's far edge
tool_height: 0.006     # fingertips above the table during the stroke
