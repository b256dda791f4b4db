# The simulated Kinect v1 opposite the robot (DESIGN section 3).
camera:
  position: [2.3, 0.0, 1.6]  # metres, robot frame
  target: [0.7, 0.0, 0.0]
  width: 640
  height: 480
  focal_px: 580.0
  near: 0.8                  # metres; depth outside [near, far] is NaN
  far: 4.0
