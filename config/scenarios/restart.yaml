# formation-converge (paper 001 experiment 1, five aircraft) with faults of the processes
# themselves: glint-launch kills (SIGKILL, as kill -9) an estimator, an agent and a controller
# on simulated time, restarts each under its supervision policy, and glint-eval reports per kill
# how long until it was restarted, its output back and its error back (summary.json "restarts").
# The `kills:` key: a list of {at_s (s after the first TRUTH), process (glint-agent-N,
# glint-estimator-N, glint-controller-N), signal (KILL default, TERM, INT, SEGV, ABRT)}.
name: restart
description: formation-converge with an estimator, an agent and a controller killed (kill -9) mid-run, for supervision and warm restart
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
kills:
  - {at_s: 30, process: glint-estimator-2, signal: KILL}
  - {at_s: 45, process: glint-agent-3, signal: KILL}
  - {at_s: 60, process: glint-controller-1, signal: KILL}
