# Grasp the base at its rim or side and lift it.
defaults:
  - lift_schema
  - _self_
program: lift
partner: base
placement: {ontop: 0.3, inside: 0.35, beside: 0.35, behind: 0.0}
lift_height: 0.20
success_rise: 0.10  # the toy rose at least this much
