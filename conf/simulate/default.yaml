# The pybullet world (DESIGN section 1). Trials per action are scaled by the profile.
trials: 300
time_step: 0.004166666666666667  # 1/240 s
robot_scale: 1.7                 # xArm6 globalScaling: reach about 1.2 m
settle_max_steps: 480            # at most 2 s of settling before the action
