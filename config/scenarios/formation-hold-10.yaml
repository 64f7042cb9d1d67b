# formation-hold with 10 aircraft: they take off already in formation on the lattice of
# formation-converge-10 (leader in the centre, 2.0 m pitch) and hold it; the simulator flies the
# take-off. The ranging budget stays 250 ranges/s (sim/ranging_schedule.hpp, policy auto).
name: formation-hold-10
description: formation-hold at scale, 10 aircraft taking off in formation and holding it
seed: 2
duration_s: 60
leader_id: 0
num_agents: 10
layout: {spacing_m: 2.0, height_m: 1.0, start_offset_min_m: 0.0, start_offset_max_m: 0.0,
         takeoff: true, takeoff_duration_s: 4.0}
rates: {ranging_hz: 250, odometry_hz: 50, truth_hz: 50}
ranging: {policy: auto, neighbours: 4, background_pair_hz: 0.3, reserved_fraction: 0.15}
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
