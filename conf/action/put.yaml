# Take the toy, carry it above the base, open the gripper.
defaults:
  - put_schema
  - _self_
program: put
partner: base
placement: {ontop: 0.2, inside: 0.2, beside: 0.6, behind: 0.0}
carry_height: 0.25
