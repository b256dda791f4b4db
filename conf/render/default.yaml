# The simulated Kinect v1 opposite the robot (docs/SPEC.md section 5).
camera:
  position: [2.3, 0.0, 1.6]  # metres, robot frame
  target: [0.7, 0.0, 0.0]
  up: [0.0, 0.0, 1.0]
  width: 640                 # pixels
  height: 480
  focal_px: 580.0            # 57.8 x 45.0 degrees at 640 x 480
  near: 0.8                  # metres; the sensor's range: depth outside [near, far] is NaN
  far: 4.0
  clip_near: 0.05            # the renderer's frustum, wider than the range, so near things occlude
  clip_far: 20.0
# Kinect v1 noise; each term has its own switch.
noise:
  axial:                     # Nguyen, Izadi, Lovell 2012
    enabled: true
    base: 0.0012             # sigma_z = base + quadratic*(z - offset)^2 metres
    quadratic: 0.0019
    offset: 0.4
    angular: 0.0001          # + angular/sqrt(z) * theta^2/(pi/2 - theta)^2 above min_angle_deg
    min_angle_deg: 60.0
  lateral:                   # Nguyen et al. 2012: pixel displacement
    enabled: true
    base_px: 0.8             # sigma_L = base_px + angular*theta/(pi/2 - theta) pixels
    angular: 0.035
    max_px: 3.0              # displacement clipped here (the theta term diverges at 90 degrees)
  quantisation:              # Khoshelham and Oude Elberink 2012
    enabled: true
    baseline: 0.075          # metres, IR camera to projector
    subpixel: 0.125          # disparity steps, pixels: the depth step grows as z^2
  shadow:                    # no depth where the projector cannot see (beside occluding edges)
    enabled: true
  grazing:                   # no depth where the surface grazes the ray (and at occluding edges)
    enabled: true
    max_angle_deg: 78.0
  colour:
    enabled: true
    std: 2.0                 # Gaussian, 8-bit levels per channel
# TinyRenderer lighting: ambient + diffuse + specular <= 1 (checked), so colours only change
# brightness and never saturate.
light:
  direction: [1.0, 0.5, 2.0]
  ambient: 0.6
  diffuse: 0.4
  specular: 0.0
  shadow: false
# Region-of-interest rendering: only a window around each object is drawn and kept.
window:
  enabled: true
  margin_px: 2               # pixels kept around the objects' pixels
  join_px: 16000             # draw both objects in one window when it costs at most this many more pixels
# Depth without quantisation is stored in uint16 steps of this (with it: disparity levels, exact).
depth_storage:
  step_m: 0.0001
