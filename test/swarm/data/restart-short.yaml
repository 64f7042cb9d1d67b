# A short restart test for the suite (test_supervised_swarm): three aircraft of the square of
# formation-converge, 30 s, and one kill of each kind, far enough apart that each recovery is
# measured on its own. Run with --agents 3 --speed 2.
name: restart-short
seed: 3
duration_s: 30
leader_id: 0
formation:
  yaw_deg: 0
  offsets_m:
    - [ 0.0,  0.0, 0.0]
    - [ 1.0,  1.0, 0.0]
    - [-1.0,  1.0, 0.0]
agents:
  - {id: 0, position_m: [ 0.0,  0.0, 1.0], yaw_deg:   20}
  - {id: 1, position_m: [ 1.1, -0.2, 0.9], yaw_deg:  -75}
  - {id: 2, position_m: [-1.1, -0.3, 1.2], yaw_deg:  140}
rates: {ranging_hz: 250, odometry_hz: 50, truth_hz: 50}
dynamics: {tau_s: 0.4, max_speed_xy_mps: 1.0, max_speed_z_mps: 0.5, max_accel_mps2: 2.0,
           command_timeout_s: 0.5}
kills:
  - {at_s: 12, process: glint-estimator-1, signal: KILL}
  - {at_s: 19, process: glint-agent-2, signal: KILL}
  - {at_s: 25, process: glint-controller-2, signal: KILL}
