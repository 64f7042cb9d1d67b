# formation-converge's five aircraft (the same starts, formation, noise and dynamics; seed 7, as
# the mavlink scenario) with every device edge emulated, as on real aircraft: each aircraft flies
# behind an emulated PX4 (UDP 127.0.0.1:(14560 + id), bridged by glint-mavlink, as in mavlink.yaml)
# AND ranges through an emulated Nooploop LinkTrack (sim/emulated_linktrack.hpp): glint-sim writes
# each exchange as an NLink NodeFrame2 to both ends' radios, one pseudo-terminal per aircraft
# (named in the run folder's linktrack_<id>.pty), and publishes no UWB_RANGE; glint-launch starts
# one glint-uwb per aircraft on its terminal (--clock device: the module's system time is
# simulation time in ms), which publishes UWB_RANGE.
name: devices
description: formation-converge behind emulated PX4 autopilots and emulated LinkTrack radios (glint-mavlink, glint-uwb)
seed: 7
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
# Used for --agents N: the lattice around the leader (five agents: the square above).
layout: {spacing_m: 2.0, height_m: 1.0, start_offset_min_m: 1.0, start_offset_max_m: 2.0}
# Every aircraft's flight controller: MAVLink on UDP; flavour px4 or ardupilot; PX4's COM_OF_LOSS_T.
autopilot: {kind: mavlink, flavour: px4, base_port: 14560, offboard_loss_s: 1.0}
# Every aircraft's UWB radio: an emulated LinkTrack on a pseudo-terminal, read by glint-uwb.
uwb: {device: linktrack}
