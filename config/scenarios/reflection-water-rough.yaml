# reflection-water on rough water (surface slopes about 0.03 rad, three wave trains): the same
# flight as reflection-water (its calm water stays that scenario's default). Paper 000, outdoor
# experiments over water (Sec. IV-B, Tables I-III): one observer hovering
# 1.5 m above the water with its UV fisheye camera looking along +x; one transmitter with UV LEDs
# on its four arms (0.35 m apart, as UVDAR) flies out from 8 m to beyond 30 m (up to 36 m) along
# the camera's view and back, so the reflection estimate can be compared with the UVDAR-like
# marker-spacing baseline (glint-eval: mae_m per source, Wilcoxon signed-rank p per axis).
# Frames: positions in the simulator's world frame (z up, the water surface z = 0 is the mirror).
# The aircraft fly their paths (scripted); the controllers' commands are ignored.
name: reflection-water-rough
description: "reflection-water on rough water (slopes ~0.03 rad), transmitter out beyond 30 m, how far the glint carries"
seed: 12
duration_s: 70
leader_id: 0
formation:
  offsets_m:
    - [0.0, 0.0, 0.0]
    - [20.0, 0.0, 0.0]
agents:
  - id: 0
    # L_0 = the world frame at the start (drifting by <= 3 deg): the error axes of glint-eval
    # (frame L_0) are then the camera's, x along the optical axis, as in paper 000's Table III.
    frame_yaw_offset_deg: 0
    position_m: [0.0, 0.0, 1.5]
    yaw_deg: 0
    path:
      - {t_s: 0, position_m: [0.0, 0.0, 1.5]}
  - id: 1
    position_m: [8.0, 0.0, 2.0]
    yaw_deg: 180         # facing the observer: its two front arm LEDs are in view
    path:
      - {t_s: 0,  position_m: [ 8.0,  0.0, 2.0]}
      - {t_s: 4,  position_m: [ 8.0,  0.0, 2.0]}
      - {t_s: 22, position_m: [22.0,  1.5, 2.5]}
      - {t_s: 34, position_m: [36.0,  0.0, 2.5]}
      - {t_s: 40, position_m: [36.0, -1.5, 2.5]}
      - {t_s: 54, position_m: [22.0, -1.5, 2.2]}
      - {t_s: 70, position_m: [10.0,  0.0, 2.0]}
camera:
  observers: [0]
  calibration: cameras/calib_results_bf_uv_fe.txt
  frame_rate_hz: 60
  exposure_ms: 3        # Table I, outdoor
  threshold: 20         # dark level 6 DN + read noise 1.5 DN: still ~9 sigma above the noise
  sigma: 20
  # Rough water: the renderer spreads a glint 30 m out over ~9 x 2.6 px (sigma), its peak a few DN
  # at 3 ms: it fades with range; the direct blobs stay. What the fusion does then is the point.
  surface: water-rough
  led_intensity_scale: 3  # high-power UV LEDs: 3x the UVDAR simulator's LED
  markers: arms
  marker_spacing_m: 0.35
  reflection: outdoor   # Table I outdoor: x_m 40 m, z_m 10 m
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
dynamics: {tau_s: 0.4, max_speed_xy_mps: 1.5, max_speed_z_mps: 0.5, max_accel_mps2: 2.0}
