# A swarm that survives its faults (testing; docs/faults.md): formation-converge's five aircraft
# over a lossy radio with wrong clocks, the leader falling silent for 10 s, one aircraft cut off
# for 6 s, and (from the supervision work) processes killed and restarted — every fault injected
# on message time, so a run is reproducible whatever the load. glint-eval reports each phase.
# Frames as in formation-converge.yaml (world positions, formation offsets in F).
name: faults
description: formation-converge with loss, clock offsets, a silent leader and a partition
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

# Injected faults (swarm/fault_plan.hpp). Rules apply in order to the processes they name
# (sim, agent, estimator, controller; or all) of the aircraft they name; times are seconds of
# message time (the simulator's clock, from 0).
faults:
  seed: 7
  rules:
    # The radio: 5 % of what every process receives is lost, independently.
    - {processes: all, aircraft: all, loss: 0.05}
    # Wrong clocks: each aircraft's computer stamps its own sensors; 50 ms between hosts.
    - {processes: [agent, estimator, controller], aircraft: [1, 3], clock_offset_ms: 50}
    - {processes: [agent, estimator, controller], aircraft: [2], clock_offset_ms: -25, clock_drift_ppm: 100}
    # The leader falls silent for 10 s: nobody hears its agent's broadcasts or its estimator.
    - {processes: [agent, estimator], aircraft: [0], mute_s: [[30, 40]]}
    # Aircraft 4 is cut off for 6 s: its radio hears nobody and nobody hears it.
    - {processes: [estimator], aircraft: [4], partition_s: [[58, 64]]}
    - {processes: [agent], aircraft: [4], mute_s: [[58, 64]]}
# The scheduled kill -9 of an estimator, an agent and a controller (s after the first TRUTH; glint-launch
# restarts each, summary.json "restarts"); the `kills` phase below is kept free of other faults.
kills:
  - {at_s: 77, process: glint-estimator-2, signal: KILL}
  - {at_s: 81, process: glint-agent-3, signal: KILL}
  - {at_s: 85, process: glint-controller-1, signal: KILL}

# Figures per phase (glint-eval --phases RUN/faults.json; s of message time).
phases:
  - {name: converge, from_s: 0, to_s: 30}
  - {name: leader-silent, from_s: 30, to_s: 40}
  - {name: leader-back, from_s: 40, to_s: 58}
  - {name: partition-4, from_s: 58, to_s: 64}
  - {name: rejoined, from_s: 64, to_s: 75}
  - {name: kills, from_s: 75, to_s: 90}
