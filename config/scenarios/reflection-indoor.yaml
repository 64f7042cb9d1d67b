# Paper 000, indoor experiments (Sec. IV-A, Tables I-III): one observer hovering 1.25 m above a
# PVC-like floor looks along +x with its UV fisheye camera; one transmitter carrying a single
# compact LED array (micro-UAV style, no usable marker spacing) flies out from 2 m to 10 m along
# the camera's view and back, weaving sideways and changing height, then out and back once more.
# Frames: positions in the simulator's world frame (z up, the floor z = 0 is the mirror).
# The aircraft fly their paths (scripted); the controllers' commands are ignored.
name: reflection-indoor
description: paper 000 indoor, observer hovering over a PVC floor, transmitter 2-10 m away
seed: 11
duration_s: 60
leader_id: 0
formation:
  offsets_m:
    - [0.0, 0.0, 0.0]
    - [4.0, 0.0, 0.0]
agents:
  - id: 0
    # L_0 = the world frame at the start (drifting by <= 3 deg): the error axes of glint-eval
    # (frame L_0) are then the camera's, x along the optical axis, as in paper 000's Table III.
    frame_yaw_offset_deg: 0
    position_m: [0.0, 0.0, 1.25]
    yaw_deg: 0
    path:
      - {t_s: 0, position_m: [0.0, 0.0, 1.25]}
  - id: 1
    position_m: [2.0, 0.0, 1.0]
    yaw_deg: 180
    path:
      - {t_s: 0,  position_m: [ 2.0,  0.0, 1.0]}
      - {t_s: 4,  position_m: [ 2.0,  0.0, 1.0]}
      - {t_s: 14, position_m: [ 6.0,  1.5, 1.4]}
      - {t_s: 24, position_m: [10.0,  0.0, 1.8]}
      - {t_s: 28, position_m: [10.0, -1.0, 1.8]}
      - {t_s: 38, position_m: [ 6.0, -1.5, 1.2]}
      - {t_s: 46, position_m: [ 3.0,  0.0, 1.0]}
      - {t_s: 54, position_m: [ 8.0,  0.5, 1.5]}
      - {t_s: 60, position_m: [ 5.0,  0.0, 1.3]}
camera:
  observers: [0]
  calibration: cameras/calib_results_bf_uv_fe.txt
  frame_rate_hz: 60
  exposure_ms: 20       # Table I, indoor
  threshold: 40
  sigma: 40
  surface: floor-pvc
  markers: compact
  reflection: indoor    # Table I indoor: x_m 15 m, z_m 2.5 m
rates: {ranging_hz: 250, odometry_hz: 50, truth_hz: 50}
noise:
  range_sigma_m: 0.10
  range_bias_m: 0.03
  range_outlier_prob: 0.03
  odom_vel_sigma_mps: 0.05
  odom_bias_sigma_mps: 0.01
  height_sigma_m: 0.02
  attitude_sigma_rad: 0.003
  heading_drift_max_deg: 3.0
  gust_sigma_mps2: 0.10
  gust_tau_s: 1.5
dynamics: {tau_s: 0.4, max_speed_xy_mps: 1.0, max_speed_z_mps: 0.5, max_accel_mps2: 2.0}
