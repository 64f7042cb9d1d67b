# formation-converge with antennas off the body origin and NLOS ranges: every aircraft carries two
# UWB tags 0.15 m from its body origin (on two arms), and 10 % of the ranges come through an
# obstacle, biased by +0.3 to +1.5 m. The estimators model the lever arms (glint-replay
# --ignore-lever-arms shows what ignoring them costs) and count the outliers they down-weight.
# Otherwise as formation-converge: paper 001, experiment 1 (Sec. IV-B): five aircraft go into a square formation with the leader
# (UAV 0) in its centre; each follower starts 1.2-1.4 m off its target, on paths that do not
# cross. The paper gives no size for the square: we use a 2.0 m side (leader-vertex 1.41 m).
# Frames: positions and yaws in the simulator's world frame (z up, floor z = 0); formation
# offsets in the formation frame F, leader-relative. Own-frame yaw offsets are left to the seed.
name: antennas-nlos
description: formation-converge with two tags 0.15 m off the body origin per aircraft and 10 % NLOS ranges
seed: 1
duration_s: 90
leader_id: 0
formation:
  yaw_deg: 0
  offsets_m:
    - [ 0.0,  0.0, 0.0]   # 0: leader, centre
    - [ 1.0,  1.0, 0.0]   # 1
    - [-1.0,  1.0, 0.0]   # 2
    - [-1.0, -1.0, 0.0]   # 3
    - [ 1.0, -1.0, 0.0]   # 4
agents:
  # Starts: the swarm took off shifted "south" of its square; leader at its place.
  - {id: 0, position_m: [ 0.0,  0.0, 1.0], yaw_deg:   20}
  - {id: 1, position_m: [ 1.1, -0.2, 0.9], yaw_deg:  -75}
  - {id: 2, position_m: [-1.1, -0.3, 1.2], yaw_deg:  140}
  - {id: 3, position_m: [ 0.4, -1.1, 1.1], yaw_deg:  -10}
  - {id: 4, position_m: [ 1.0, -2.4, 0.8], yaw_deg:   60}
rates: {ranging_hz: 250, odometry_hz: 50, truth_hz: 50}
noise:
  range_sigma_m: 0.10
  range_bias_m: 0.03
  range_pair_bias_sigma_m: 0.01
  range_outlier_prob: 0.10
  range_outlier_min_m: 0.3
  range_outlier_max_m: 1.5
  odom_vel_sigma_mps: 0.05
  odom_bias_sigma_mps: 0.01
  odom_bias_tau_s: 30
  height_sigma_m: 0.02
  heading_drift_max_deg: 3.0
  gust_sigma_mps2: 0.10
  gust_tau_s: 1.5
dynamics: {tau_s: 0.4, max_speed_xy_mps: 1.0, max_speed_z_mps: 0.5, max_accel_mps2: 2.0,
           command_timeout_s: 0.5}
# Used for --agents N: the lattice around the leader (five agents: the square above).
layout: {spacing_m: 2.0, height_m: 1.0, start_offset_min_m: 1.0, start_offset_max_m: 2.0}
# The UWB antennas, body frame (x forward, y left, z up), the same on every aircraft.
uwb:
  tag_offsets_m:
    - [0.15, 0.0, 0.0]
    - [0.0, 0.15, 0.0]
