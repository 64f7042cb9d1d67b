# Paper 001, experiment 2 (Sec. IV-B): the five aircraft take off already in formation (same
# 2.0 m square, leader in the centre) and hold it with no motion beyond control fluctuations.
# The simulator flies the takeoff itself (commands are ignored for takeoff.duration_s).
name: formation-hold
description: paper 001 experiment 2, taking off in formation and holding it
seed: 2
duration_s: 90
leader_id: 0
formation:
  yaw_deg: 0
  offsets_m:
    - [ 0.0,  0.0, 0.0]
    - [ 1.0,  1.0, 0.0]
    - [-1.0,  1.0, 0.0]
    - [-1.0, -1.0, 0.0]
    - [ 1.0, -1.0, 0.0]
agents:
  - {id: 0, position_m: [ 0.0,  0.0, 0.0], yaw_deg:   20}
  - {id: 1, position_m: [ 1.0,  1.0, 0.0], yaw_deg:  -75}
  - {id: 2, position_m: [-1.0,  1.0, 0.0], yaw_deg:  140}
  - {id: 3, position_m: [-1.0, -1.0, 0.0], yaw_deg:  -10}
  - {id: 4, position_m: [ 1.0, -1.0, 0.0], yaw_deg:   60}
takeoff: {height_m: 1.0, duration_s: 4.0}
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
  heading_drift_max_deg: 3.0
  gust_sigma_mps2: 0.10
  gust_tau_s: 1.5
dynamics: {tau_s: 0.4, max_speed_xy_mps: 1.0, max_speed_z_mps: 0.5, max_accel_mps2: 2.0,
           command_timeout_s: 0.5}
layout: {spacing_m: 2.0, height_m: 1.0, start_offset_min_m: 0.0, start_offset_max_m: 0.0,
         takeoff: true, takeoff_duration_s: 4.0}
