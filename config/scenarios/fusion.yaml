# Fusion of the UWB pose (paper 001) and the reflection estimate (paper 000).
# Four aircraft over a PVC-like floor, one on each corner of a 4 m square, each facing the
# square's centre with its UV fisheye camera, so the other three stay in view (adjacent ones about
# 45 deg off the optical axis, 4 m away; the opposite one on the axis, 5.7 m away); all four carry
# cameras and compact LED arrays, and range over UWB as usual. Each flies a slow loop (0.7 m
# radius, 20 s period, phases a quarter turn apart, height +-0.25 m) around its corner, so the
# relative motion keeps the UWB relative pose observable. glint-eval reports mae_m for uwb,
# reflection and fused.
# Frames: positions and yaws in the simulator's world frame (z up, the floor z = 0 is the
# mirror); formation offsets in the formation frame F, leader-relative. The aircraft fly their
# paths (scripted); the controllers' commands are ignored. Own-frame yaw offsets: from the seed.
name: fusion
description: four aircraft on a 4 m square over a PVC floor, cameras facing the centre, UWB + reflection fused
seed: 6
duration_s: 60
leader_id: 0
formation:
  offsets_m:
    - [0.0, 0.0, 0.0]
    - [4.0, 0.0, 0.0]
    - [4.0, 4.0, 0.0]
    - [0.0, 4.0, 0.0]
agents:
  - id: 0
    position_m: [-1.3, -2.0, 1.2]
    yaw_deg: 45
    path:
      - {t_s:  0, position_m: [-1.30, -2.00, 1.20]}
      - {t_s:  2, position_m: [-1.43, -1.59, 1.39]}
      - {t_s:  4, position_m: [-1.78, -1.33, 1.45]}
      - {t_s:  6, position_m: [-2.22, -1.33, 1.35]}
      - {t_s:  8, position_m: [-2.57, -1.59, 1.15]}
      - {t_s: 10, position_m: [-2.70, -2.00, 0.98]}
      - {t_s: 12, position_m: [-2.57, -2.41, 0.96]}
      - {t_s: 14, position_m: [-2.22, -2.67, 1.10]}
      - {t_s: 16, position_m: [-1.78, -2.67, 1.30]}
      - {t_s: 18, position_m: [-1.43, -2.41, 1.44]}
      - {t_s: 20, position_m: [-1.30, -2.00, 1.42]}
      - {t_s: 22, position_m: [-1.43, -1.59, 1.25]}
      - {t_s: 24, position_m: [-1.78, -1.33, 1.05]}
      - {t_s: 26, position_m: [-2.22, -1.33, 0.95]}
      - {t_s: 28, position_m: [-2.57, -1.59, 1.01]}
      - {t_s: 30, position_m: [-2.70, -2.00, 1.20]}
      - {t_s: 32, position_m: [-2.57, -2.41, 1.39]}
      - {t_s: 34, position_m: [-2.22, -2.67, 1.45]}
      - {t_s: 36, position_m: [-1.78, -2.67, 1.35]}
      - {t_s: 38, position_m: [-1.43, -2.41, 1.15]}
      - {t_s: 40, position_m: [-1.30, -2.00, 0.98]}
      - {t_s: 42, position_m: [-1.43, -1.59, 0.96]}
      - {t_s: 44, position_m: [-1.78, -1.33, 1.10]}
      - {t_s: 46, position_m: [-2.22, -1.33, 1.30]}
      - {t_s: 48, position_m: [-2.57, -1.59, 1.44]}
      - {t_s: 50, position_m: [-2.70, -2.00, 1.42]}
      - {t_s: 52, position_m: [-2.57, -2.41, 1.25]}
      - {t_s: 54, position_m: [-2.22, -2.67, 1.05]}
      - {t_s: 56, position_m: [-1.78, -2.67, 0.95]}
      - {t_s: 58, position_m: [-1.43, -2.41, 1.01]}
      - {t_s: 60, position_m: [-1.30, -2.00, 1.20]}
  - id: 1
    position_m: [2.0, -2.7, 1.71]
    yaw_deg: 135
    path:
      - {t_s:  0, position_m: [ 2.00, -2.70, 1.71]}
      - {t_s:  2, position_m: [ 1.59, -2.57, 1.74]}
      - {t_s:  4, position_m: [ 1.33, -2.22, 1.61]}
      - {t_s:  6, position_m: [ 1.33, -1.78, 1.41]}
      - {t_s:  8, position_m: [ 1.59, -1.43, 1.27]}
      - {t_s: 10, position_m: [ 2.00, -1.30, 1.28]}
      - {t_s: 12, position_m: [ 2.41, -1.43, 1.44]}
      - {t_s: 14, position_m: [ 2.67, -1.78, 1.64]}
      - {t_s: 16, position_m: [ 2.67, -2.22, 1.75]}
      - {t_s: 18, position_m: [ 2.41, -2.57, 1.69]}
      - {t_s: 20, position_m: [ 2.00, -2.70, 1.51]}
      - {t_s: 22, position_m: [ 1.59, -2.57, 1.32]}
      - {t_s: 24, position_m: [ 1.33, -2.22, 1.25]}
      - {t_s: 26, position_m: [ 1.33, -1.78, 1.34]}
      - {t_s: 28, position_m: [ 1.59, -1.43, 1.54]}
      - {t_s: 30, position_m: [ 2.00, -1.30, 1.71]}
      - {t_s: 32, position_m: [ 2.41, -1.43, 1.74]}
      - {t_s: 34, position_m: [ 2.67, -1.78, 1.61]}
      - {t_s: 36, position_m: [ 2.67, -2.22, 1.41]}
      - {t_s: 38, position_m: [ 2.41, -2.57, 1.27]}
      - {t_s: 40, position_m: [ 2.00, -2.70, 1.28]}
      - {t_s: 42, position_m: [ 1.59, -2.57, 1.44]}
      - {t_s: 44, position_m: [ 1.33, -2.22, 1.64]}
      - {t_s: 46, position_m: [ 1.33, -1.78, 1.75]}
      - {t_s: 48, position_m: [ 1.59, -1.43, 1.69]}
      - {t_s: 50, position_m: [ 2.00, -1.30, 1.51]}
      - {t_s: 52, position_m: [ 2.41, -1.43, 1.32]}
      - {t_s: 54, position_m: [ 2.67, -1.78, 1.25]}
      - {t_s: 56, position_m: [ 2.67, -2.22, 1.34]}
      - {t_s: 58, position_m: [ 2.41, -2.57, 1.54]}
      - {t_s: 60, position_m: [ 2.00, -2.70, 1.71]}
  - id: 2
    position_m: [1.3, 2.0, 1.53]
    yaw_deg: -135
    path:
      - {t_s:  0, position_m: [ 1.30,  2.00, 1.53]}
      - {t_s:  2, position_m: [ 1.43,  1.59, 1.37]}
      - {t_s:  4, position_m: [ 1.78,  1.33, 1.17]}
      - {t_s:  6, position_m: [ 2.22,  1.33, 1.05]}
      - {t_s:  8, position_m: [ 2.57,  1.59, 1.10]}
      - {t_s: 10, position_m: [ 2.70,  2.00, 1.28]}
      - {t_s: 12, position_m: [ 2.57,  2.41, 1.47]}
      - {t_s: 14, position_m: [ 2.22,  2.67, 1.55]}
      - {t_s: 16, position_m: [ 1.78,  2.67, 1.47]}
      - {t_s: 18, position_m: [ 1.43,  2.41, 1.27]}
      - {t_s: 20, position_m: [ 1.30,  2.00, 1.10]}
      - {t_s: 22, position_m: [ 1.43,  1.59, 1.06]}
      - {t_s: 24, position_m: [ 1.78,  1.33, 1.18]}
      - {t_s: 26, position_m: [ 2.22,  1.33, 1.38]}
      - {t_s: 28, position_m: [ 2.57,  1.59, 1.53]}
      - {t_s: 30, position_m: [ 2.70,  2.00, 1.53]}
      - {t_s: 32, position_m: [ 2.57,  2.41, 1.37]}
      - {t_s: 34, position_m: [ 2.22,  2.67, 1.17]}
      - {t_s: 36, position_m: [ 1.78,  2.67, 1.05]}
      - {t_s: 38, position_m: [ 1.43,  2.41, 1.10]}
      - {t_s: 40, position_m: [ 1.30,  2.00, 1.28]}
      - {t_s: 42, position_m: [ 1.43,  1.59, 1.47]}
      - {t_s: 44, position_m: [ 1.78,  1.33, 1.55]}
      - {t_s: 46, position_m: [ 2.22,  1.33, 1.47]}
      - {t_s: 48, position_m: [ 2.57,  1.59, 1.27]}
      - {t_s: 50, position_m: [ 2.70,  2.00, 1.10]}
      - {t_s: 52, position_m: [ 2.57,  2.41, 1.06]}
      - {t_s: 54, position_m: [ 2.22,  2.67, 1.18]}
      - {t_s: 56, position_m: [ 1.78,  2.67, 1.38]}
      - {t_s: 58, position_m: [ 1.43,  2.41, 1.53]}
      - {t_s: 60, position_m: [ 1.30,  2.00, 1.53]}
  - id: 3
    position_m: [-2.0, 2.7, 1.64]
    yaw_deg: -45
    path:
      - {t_s:  0, position_m: [-2.00,  2.70, 1.64]}
      - {t_s:  2, position_m: [-1.59,  2.57, 1.44]}
      - {t_s:  4, position_m: [-1.33,  2.22, 1.35]}
      - {t_s:  6, position_m: [-1.33,  1.78, 1.43]}
      - {t_s:  8, position_m: [-1.59,  1.43, 1.62]}
      - {t_s: 10, position_m: [-2.00,  1.30, 1.80]}
      - {t_s: 12, position_m: [-2.41,  1.43, 1.85]}
      - {t_s: 14, position_m: [-2.67,  1.78, 1.73]}
      - {t_s: 16, position_m: [-2.67,  2.22, 1.53]}
      - {t_s: 18, position_m: [-2.41,  2.57, 1.38]}
      - {t_s: 20, position_m: [-2.00,  2.70, 1.37]}
      - {t_s: 22, position_m: [-1.59,  2.57, 1.51]}
      - {t_s: 24, position_m: [-1.33,  2.22, 1.72]}
      - {t_s: 26, position_m: [-1.33,  1.78, 1.84]}
      - {t_s: 28, position_m: [-1.59,  1.43, 1.81]}
      - {t_s: 30, position_m: [-2.00,  1.30, 1.64]}
      - {t_s: 32, position_m: [-2.41,  1.43, 1.44]}
      - {t_s: 34, position_m: [-2.67,  1.78, 1.35]}
      - {t_s: 36, position_m: [-2.67,  2.22, 1.43]}
      - {t_s: 38, position_m: [-2.41,  2.57, 1.62]}
      - {t_s: 40, position_m: [-2.00,  2.70, 1.80]}
      - {t_s: 42, position_m: [-1.59,  2.57, 1.85]}
      - {t_s: 44, position_m: [-1.33,  2.22, 1.73]}
      - {t_s: 46, position_m: [-1.33,  1.78, 1.53]}
      - {t_s: 48, position_m: [-1.59,  1.43, 1.38]}
      - {t_s: 50, position_m: [-2.00,  1.30, 1.37]}
      - {t_s: 52, position_m: [-2.41,  1.43, 1.51]}
      - {t_s: 54, position_m: [-2.67,  1.78, 1.72]}
      - {t_s: 56, position_m: [-2.67,  2.22, 1.84]}
      - {t_s: 58, position_m: [-2.41,  2.57, 1.81]}
      - {t_s: 60, position_m: [-2.00,  2.70, 1.64]}
camera:
  observers: [0, 1, 2, 3]
  calibration: cameras/calib_results_bf_uv_fe.txt
  frame_rate_hz: 30     # four cameras rendered on one machine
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
  range_pair_bias_sigma_m: 0.01
  range_outlier_prob: 0.03
  range_outlier_min_m: 0.5
  range_outlier_max_m: 3.0
  odom_vel_sigma_mps: 0.05
  odom_bias_sigma_mps: 0.01
  odom_bias_tau_s: 30
  height_sigma_m: 0.02
  attitude_sigma_rad: 0.003
  heading_drift_max_deg: 3.0
  gust_sigma_mps2: 0.10
  gust_tau_s: 1.5
dynamics: {tau_s: 0.4, max_speed_xy_mps: 1.0, max_speed_z_mps: 0.5, max_accel_mps2: 2.0}
