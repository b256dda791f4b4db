# @package _global_
# The main job: minutes on two cores.
profile: default
