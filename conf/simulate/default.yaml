# The pybullet world (docs/SPEC.md section 2). Trials per action are scaled by the profile.
# Lengths in metres, times in seconds, speeds in m/s.
trials: 700
time_step: 0.004166666666666667  # 1/240 s
solver_iterations: 20
robot_scale: 1.7                 # xArm6 lengths scaled: reach about 1.2 m
table_friction: 0.5
settle_max_steps: 480            # at most 2 s of settling before the action
settle_speed: 0.005              # settled when both objects move slower than this
settle_attempts: 4               # a scene that does not settle is drawn again, this often
min_radius: 0.45                 # the other object's distance from the robot base ...
max_radius: 1.15                 # ... (the arm reaches about 1.2 m)
max_bearing_deg: 75.0            # ... and bearing from the robot's x axis
workspace_radius: 1.8            # the half disc of the workspace (docs/SPEC.md section 2)
beside_max_radius: 1.4           # toys placed `beside` lie anywhere out to here
drop_height: 0.01                # objects are dropped from this far above their support
arm_speed: 1.2                   # tcp speed of moves over the scene
descend_speed: 0.6               # tcp speed of descents and retreats
action_max_seconds: 6.0          # the motion of one trial is cut off after this
