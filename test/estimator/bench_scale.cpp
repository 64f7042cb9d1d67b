// Google Benchmark of the estimator's cost as the swarm grows (not a ctest), N = 5, 10, 20, 40
// aircraft of formation-converge (formation-converge-N for N > 5), flown by a truth-fed
// controller towards the shape (with gusts and a slow wobble), through glint::sim::World with its
// ranging schedule and the agents' AgentStateBuilder, as glint-sim and glint-agent produce it.
//  - BM_ReplayPerObserver/N: CPU (this thread) of a whole flight per observer: every broadcast
//    of the swarm into SwarmEstimator, estimates() at 10 Hz, as glint-estimator does; counters:
//    ms of CPU per observer per second of flight, and the accuracy reached (after 20 s).
//  - BM_ReplayLateBroadcasts/N: the same with each agent's broadcasts now and then held back for up
//    to 1 s and then delivered together (a machine that cannot keep up).
//  - BM_Estimates/N: one estimates() call of a follower (the broadcasts in between not timed).
//  - BM_HeadingFullSolve / BM_HeadingTrack: one pairwise AML estimate() with the full 360°
//    heading search, and one warm-started tracking update, per neighbour.
// The curve: run with --benchmark_filter=ReplayPerObserver and read ms_per_obs_s over N.
// Diagnosis (not timed differently): BENCH_SCALE_DURATION_S=60 flies longer than the default 40 s
// (the accuracy counters still start at 20 s); BENCH_SCALE_TRACE=PREFIX writes PREFIX_N.csv with
// every observer's every neighbour at each 0.5 s (time, observer, neighbour, position and heading
// error, origin, joint, stale) and PREFIX_N_ranges.csv with every range of the flight (utime, ids).
#include <benchmark/benchmark.h>

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "estimator/estimator_node.hpp"
#include "estimator/swarm_estimator.hpp"
#include "geometry/rotation.hpp"
#include "sensor_simulator.hpp"
#include "sim/scenario_path.hpp"

namespace {

namespace ge = glint::estimator;
using Batch = std::vector<ge::AgentStateSample>;  // broadcasts of one 100 ms

struct Flight {
  int n = 0;
  double duration_s = 0.0;
  std::vector<Batch> batches;
  std::vector<int64_t> end_utime;                       // per batch
  std::map<int64_t, std::vector<glint::sim::AgentTruth>> truth;  // every 10 ms
};

double threadCpuS() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

glint::sim::Scenario scenarioFor(int n) {
  const std::string name = n == 5 ? "formation-converge" : "formation-converge-" + std::to_string(n);
  return glint::sim::loadScenario(glint::sim::resolveScenarioPath(name));
}

const Flight& flight(int n) {
  static std::map<int, Flight> cache;
  auto it = cache.find(n);
  if (it != cache.end()) return it->second;
  Flight f;
  f.n = n;
  const char* dur = std::getenv("BENCH_SCALE_DURATION_S");
  f.duration_s = dur != nullptr ? std::stod(dur) : 40.0;
  auto scenario = scenarioFor(n);
  scenario.duration_s = f.duration_s;
  ge::testing::WorldSensorSimulator sensors(scenario);
  glint::sim::World& world = sensors.world();
  std::mt19937_64 rng(11);
  std::normal_distribution<double> gauss(0.0, 0.1);
  std::vector<Eigen::Vector3d> wobble(n, Eigen::Vector3d::Zero());
  const auto lead0 = world.truth(scenario.leader_id).position_m;
  f.batches.emplace_back();
  while (!sensors.done()) {
    if (world.utime() % 2000000 == 0)
      for (auto& w : wobble) w = Eigen::Vector3d(gauss(rng), gauss(rng), 0.3 * gauss(rng));
    for (int id = 0; id < n; ++id) {
      // Truth-fed controller: to the shape around the leader's start, in the aircraft's own frame.
      const auto t = world.truth(id);
      const Eigen::Vector3d target = lead0 + glint::geometry::rotZ(scenario.formation_yaw_rad, scenario.formation_offsets_m[id]);
      Eigen::Vector3d v_w = 0.5 * (target - t.position_m) + wobble[id];
      world.setVelocityCommand(id, glint::geometry::rotZ(-t.frame_yaw_offset_rad, v_w), world.utime());
    }
    for (const auto& msg : sensors.step(0.002).broadcasts) f.batches.back().push_back(ge::toSample(msg));
    if (world.utime() % 10000 == 0) {
      std::vector<glint::sim::AgentTruth> all;
      for (int id = 0; id < n; ++id) all.push_back(world.truth(id));
      f.truth[world.utime()] = all;
    }
    if (world.utime() % 100000 == 0) {
      f.end_utime.push_back(world.utime());
      f.batches.emplace_back();
    }
  }
  f.batches.pop_back();
  return cache.emplace(n, std::move(f)).first->second;
}

// Errors of one estimates() answer against truth at each pose's time: position (m), heading (rad).
void accumulateErrors(const Flight& f, int self, const std::vector<ge::NeighbourPose>& poses, int64_t now,
                      double* pos_sum, double* yaw_sum, int* count) {
  for (const auto& n : poses) {
    if (!n.pose.valid || n.stale) continue;
    const int64_t t = n.utime >= 0 ? n.utime : now;
    auto it = f.truth.lower_bound(t);
    if (it == f.truth.end()) continue;
    const auto& ti = it->second[self];
    const auto& tj = it->second[n.id];
    const Eigen::Vector3d p = glint::geometry::rotZ(-ti.frame_yaw_offset_rad, tj.position_m - ti.position_m);
    *pos_sum += (n.pose.p_m - p).norm();
    *yaw_sum += std::abs(glint::geometry::wrapAngle(n.pose.yaw_rad - (tj.frame_yaw_offset_rad - ti.frame_yaw_offset_rad)));
    ++*count;
  }
}

// BENCH_SCALE_SET="name=value,...": estimator parameters to compare variants without rebuilding.
ge::SwarmEstimatorParams benchParams() {
  ge::SwarmEstimatorParams p;
  const char* env = std::getenv("BENCH_SCALE_SET");
  std::string spec = env ? env : "";
  std::map<std::string, int*> ints{{"joint_max_iterations", &p.joint.max_iterations},
                                   {"joint_max_pair_ranges_own", &p.joint.budget.max_pair_ranges_own},
                                   {"joint_max_pair_ranges", &p.joint.budget.max_pair_ranges},
                                   {"joint_min_pair_ranges", &p.joint.budget.min_pair_ranges},
                                   {"joint_max_ranges", &p.joint.budget.max_ranges},
                                   {"joint_max_heights", &p.joint.budget.max_heights},
                                   {"joint_neighbours_per_solve", &p.joint.neighbours_per_solve},
                                   {"joint_restart_iterations", &p.joint.restarts.iterations},
                                   {"joint_cold_iterations", &p.joint.cold_iterations},
                                   {"joint_min_ranges", &p.joint.min_ranges},
                                   {"joint_anchored_start_min_ranges", &p.joint.anchored_start_min_ranges},
                                   {"joint_restart_thinning", &p.joint.restarts.thinning}};
  std::map<std::string, bool*> bools{{"joint_heading_prior", &p.joint.heading_prior.enabled},
                                     {"joint_restarts", &p.joint.restarts.enabled}};
  std::map<std::string, double*> doubles{{"joint_window_s", &p.joint.window_s},
                                         {"joint_tau_s", &p.joint.tau_s},
                                         {"joint_restart_period_s", &p.joint.restarts.period_s},
                                         {"joint_restart_settle_s", &p.joint.restarts.settle_s},
                                         {"joint_bias_sigma_mps", &p.joint.bias_sigma_mps},
                                         {"joint_window_neighbours", &p.joint.window_neighbours},
                                         {"joint_tracking_step", &p.joint.tracking_step},
                                         {"joint_robust_k_sigma", &p.joint.robust_k_sigma},
                                         {"tau_s", &p.pairwise.tau_s}};
  size_t at = 0;
  while (at < spec.size()) {
    const size_t end = std::min(spec.find(',', at), spec.size());
    const std::string item = spec.substr(at, end - at);
    const size_t eq = item.find('=');
    if (eq != std::string::npos) {
      const std::string k = item.substr(0, eq), v = item.substr(eq + 1);
      if (ints.count(k)) *ints[k] = std::stoi(v);
      else if (doubles.count(k)) *doubles[k] = std::stod(v);
      else if (bools.count(k)) *bools[k] = std::stoi(v) != 0;
      else std::fprintf(stderr, "BENCH_SCALE_SET: unknown %s\n", k.c_str());
    }
    at = end + 1;
  }
  return p;
}

// The observers timed: the leader and up to four followers spread over the ids.
std::vector<int> observers(int n) {
  std::vector<int> out{0};
  for (int k = 1; k <= 4 && k < n; ++k) out.push_back(std::max(1, k * (n - 1) / 4));
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

// The broadcasts as a machine that cannot keep up delivers them (the live 40-aircraft run): each
// agent's broadcasts are held back now and then (probability hold_p per 100 ms, for up to
// hold_max_s) and then arrive together, in order. Deterministic.
std::vector<Batch> lateBatches(const Flight& f, double hold_p, double hold_max_s) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Batch> out(f.batches.size());
  std::vector<size_t> hold_until(f.n, 0);
  std::vector<Batch> held(f.n);
  for (size_t k = 0; k < f.batches.size(); ++k) {
    for (int id = 0; id < f.n; ++id) {
      if (k >= hold_until[id] && !held[id].empty()) {
        out[k].insert(out[k].end(), held[id].begin(), held[id].end());
        held[id].clear();
      }
      if (k >= hold_until[id] && u(rng) < hold_p) hold_until[id] = k + 1 + static_cast<size_t>(u(rng) * hold_max_s * 10.0);
    }
    for (const auto& s : f.batches[k]) (k < hold_until[s.id] ? held[s.id] : out[k]).push_back(s);
  }
  return out;
}

// Every observer's estimator fed the batches, estimates() at each batch's end; counters as below.
// BENCH_SCALE_TRACE (see the file comment): one row per neighbour of an estimates() answer.
void tracePoses(std::FILE* out, const Flight& f, int self, const std::vector<ge::NeighbourPose>& poses, int64_t now) {
  for (const auto& n : poses) {
    double pos = NAN, yaw = NAN;
    const int64_t t = n.utime >= 0 ? n.utime : now;
    auto it = f.truth.lower_bound(t);
    if (n.pose.valid && it != f.truth.end()) {
      const auto& ti = it->second[self];
      const auto& tj = it->second[n.id];
      const Eigen::Vector3d p = glint::geometry::rotZ(-ti.frame_yaw_offset_rad, tj.position_m - ti.position_m);
      pos = (n.pose.p_m - p).norm();
      yaw = std::abs(glint::geometry::wrapAngle(n.pose.yaw_rad - (tj.frame_yaw_offset_rad - ti.frame_yaw_offset_rad))) * 180.0 / M_PI;
    }
    std::fprintf(out, "%.1f,%d,%d,%.4f,%.3f,%d,%d,%d,%d\n", now * 1e-6, self, n.id, pos, yaw, static_cast<int>(n.origin),
                 n.joint ? 1 : 0, n.stale ? 1 : 0, n.pose.num_ranges);
  }
}

std::FILE* openTrace(const Flight& f, const std::vector<Batch>& batches) {
  const char* prefix = std::getenv("BENCH_SCALE_TRACE");
  if (prefix == nullptr) return nullptr;
  const std::string base = std::string(prefix) + "_" + std::to_string(f.n);
  std::FILE* rf = std::fopen((base + "_ranges.csv").c_str(), "w");
  if (rf != nullptr) {
    std::fprintf(rf, "utime,a,b,sender\n");
    for (const auto& b : batches)
      for (const auto& s : b)
        for (const auto& r : s.ranges) std::fprintf(rf, "%lld,%d,%d,%d\n", static_cast<long long>(r.utime), r.id_a, r.id_b, s.id);
    std::fclose(rf);
  }
  std::FILE* out = std::fopen((base + ".csv").c_str(), "w");
  if (out != nullptr) std::fprintf(out, "t,obs,id,pos_err,yaw_err,origin,joint,stale,num_ranges\n");
  return out;
}

void replay(benchmark::State& state, const Flight& f, const std::vector<Batch>& batches) {
  const std::vector<int> obs = observers(f.n);
  std::FILE* trace = openTrace(f, batches);
  double cpu_s = 0.0, pos_sum = 0.0, yaw_sum = 0.0;
  int count = 0;
  for (auto _ : state) {
    cpu_s = 0.0;
    pos_sum = yaw_sum = 0.0;
    count = 0;
    for (int self : obs) {
      const double c0 = threadCpuS();
      ge::SwarmEstimator est(self, benchParams());
      std::vector<ge::NeighbourPose> poses;
      for (size_t k = 0; k < batches.size(); ++k) {
        for (const auto& s : batches[k]) est.addAgentState(s);
        poses = est.estimates(f.end_utime[k]);
        if (trace != nullptr && f.end_utime[k] % 500000 == 0) {
          state.PauseTiming();
          const double c1 = threadCpuS();
          tracePoses(trace, f, self, poses, f.end_utime[k]);
          cpu_s -= threadCpuS() - c1;
          state.ResumeTiming();
        }
        if (f.end_utime[k] >= 20000000) {
          state.PauseTiming();
          const double c1 = threadCpuS();
          accumulateErrors(f, self, poses, f.end_utime[k], &pos_sum, &yaw_sum, &count);
          cpu_s -= threadCpuS() - c1;
          state.ResumeTiming();
        }
      }
      cpu_s += threadCpuS() - c0;
    }
  }
  if (trace != nullptr) std::fclose(trace);
  state.counters["ms_per_obs_s"] = 1e3 * cpu_s / (static_cast<double>(obs.size()) * f.duration_s);
  state.counters["pos_err_m"] = count > 0 ? pos_sum / count : NAN;
  state.counters["yaw_err_deg"] = count > 0 ? yaw_sum / count * 180.0 / M_PI : NAN;
  state.counters["observers"] = static_cast<double>(obs.size());
}

void BM_ReplayPerObserver(benchmark::State& state) {
  const Flight& f = flight(static_cast<int>(state.range(0)));
  replay(state, f, f.batches);
}

// The same with late broadcasts (5 % chance per agent and 100 ms of a hold of up to 1 s).
void BM_ReplayLateBroadcasts(benchmark::State& state) {
  const Flight& f = flight(static_cast<int>(state.range(0)));
  replay(state, f, lateBatches(f, 0.05, 1.0));
}

void BM_Estimates(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Flight& f = flight(n);
  const int self = 1;
  std::unique_ptr<ge::SwarmEstimator> est;
  size_t next = f.batches.size();
  const size_t warmup = 200;  // 20 s: the window is full and the joint solve warm
  for (auto _ : state) {
    state.PauseTiming();
    if (next >= f.batches.size()) {
      est = std::make_unique<ge::SwarmEstimator>(self, benchParams());
      for (next = 0; next < warmup; ++next) {
        for (const auto& s : f.batches[next]) est->addAgentState(s);
        est->estimates(f.end_utime[next]);
      }
    }
    for (const auto& s : f.batches[next]) est->addAgentState(s);
    const int64_t now = f.end_utime[next++];
    state.ResumeTiming();
    benchmark::DoNotOptimize(est->estimates(now));
  }
}

// One observer–neighbour pair's pairwise estimator fed from the 5-aircraft flight.
struct PairStream {
  std::vector<ge::RangeStep> steps;
};

PairStream pairStream() {
  const Flight& f = flight(5);
  // Reconstruct the pair 1–0 steps through SwarmEstimator's pairing logic would need its
  // internals; instead integrate the broadcasts directly: velocities held over each period.
  PairStream ps;
  std::map<int, std::vector<std::pair<int64_t, Eigen::Vector3d>>> vel;  // id → (end utime, vel)
  std::vector<ge::RangeSample> ranges;
  std::map<int, double> height;
  for (const auto& b : f.batches)
    for (const auto& s : b) {
      vel[s.id].emplace_back(s.utime, s.vel_mps);
      if (s.id == 1)
        for (const auto& r : s.ranges)
          if ((r.id_a == 0 || r.id_b == 0)) ranges.push_back(r);
    }
  auto velAt = [&](int id, int64_t t) {
    const auto& v = vel[id];
    auto it = std::lower_bound(v.begin(), v.end(), t, [](const auto& e, int64_t x) { return e.first < x; });
    return it == v.end() ? v.back().second : it->second;
  };
  for (const auto& r : ranges) {
    ge::RangeStep s;
    s.t_s = r.utime * 1e-6;
    s.range_m = r.range_m;
    s.v_i_mps = velAt(1, r.utime);
    s.v_j_mps = velAt(0, r.utime);
    s.z_i_m = 1.0;
    s.z_j_m = 1.0;
    if (ps.steps.empty() || s.t_s > ps.steps.back().t_s) ps.steps.push_back(s);
  }
  return ps;
}

void headingBench(benchmark::State& state, bool track) {
  static const PairStream ps = pairStream();
  ge::PairwiseParams params;
  params.heading_track = track;
  ge::AmlPoseEstimator est(params);
  size_t k = 0;
  double t_off = 0.0;
  const double span = ps.steps.back().t_s - ps.steps.front().t_s + 1.0;
  auto feed = [&](size_t count) {
    for (size_t m = 0; m < count; ++m, ++k) {
      if (k >= ps.steps.size()) {
        k = 0;
        t_off += span;
      }
      ge::RangeStep s = ps.steps[k];
      s.t_s += t_off;
      est.update(s, nullptr);
    }
  };
  feed(1000);
  est.estimate();
  std::vector<double> times_us;
  for (auto _ : state) {
    state.PauseTiming();
    feed(2);  // 100 ms of this pair's ranges (25 Hz)
    state.ResumeTiming();
    const double t0 = threadCpuS();  // CPU time: the others' load does not count
    benchmark::DoNotOptimize(est.estimate());
    times_us.push_back(1e6 * (threadCpuS() - t0));
  }
  std::nth_element(times_us.begin(), times_us.begin() + times_us.size() / 2, times_us.end());
  state.counters["median_us"] = times_us.empty() ? NAN : times_us[times_us.size() / 2];
  state.counters["full_solves"] = static_cast<double>(est.fullSolves());
}

void BM_HeadingFullSolve(benchmark::State& state) { headingBench(state, false); }
void BM_HeadingTrack(benchmark::State& state) { headingBench(state, true); }

}  // namespace

BENCHMARK(BM_ReplayPerObserver)->ArgName("N")->Arg(5)->Arg(10)->Arg(20)->Arg(40)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReplayLateBroadcasts)->ArgName("N")->Arg(5)->Arg(20)->Arg(40)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Estimates)->ArgName("N")->Arg(5)->Arg(10)->Arg(20)->Arg(40)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_HeadingFullSolve)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_HeadingTrack)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
