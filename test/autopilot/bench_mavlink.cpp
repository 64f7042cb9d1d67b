// The bridge's per-message cost: a PX4-like telemetry stream (DISTANCE_SENSOR, ATTITUDE,
// LOCAL_POSITION_NED per sample) through the parser and the conversion to glint's odometry, beside
// the parser alone (the baseline in the same run); a setpoint's encoding.
#include <benchmark/benchmark.h>

#include "autopilot/bridge.hpp"

namespace ap = glint::autopilot;
namespace mav = glint::mavlink;

namespace {

// `samples` samples of telemetry, 3 frames each, 20 ms apart, after a HEARTBEAT.
std::vector<uint8_t> telemetry(int samples) {
  mav::Encoder enc(1, 1);
  std::vector<uint8_t> out;
  auto add = [&](const std::vector<uint8_t>& f) { out.insert(out.end(), f.begin(), f.end()); };
  mav::Heartbeat hb;
  hb.type = mav::mav_type::kQuadrotor;
  hb.autopilot = mav::mav_autopilot::kPx4;
  add(enc.encode(hb));
  for (int k = 0; k < samples; ++k) {
    const auto t = static_cast<uint32_t>(1000 + 20 * k);
    mav::DistanceSensor d;
    d.time_boot_ms = t; d.min_distance = 5; d.max_distance = 4000; d.current_distance = static_cast<uint16_t>(150 + k % 7);
    d.orientation = mav::mav_sensor_orientation::kPitch270;
    add(enc.encode(d));
    mav::Attitude a;
    a.time_boot_ms = t; a.roll = 0.02f; a.pitch = -0.03f; a.yaw = 0.001f * k; a.yawspeed = 0.01f;
    add(enc.encode(a));
    mav::LocalPositionNed p;
    p.time_boot_ms = t; p.x = 0.01f * k; p.y = -0.02f * k; p.z = -1.5f; p.vx = 0.5f; p.vy = -1.0f; p.vz = 0.01f;
    add(enc.encode(p));
  }
  return out;
}

constexpr int kSamples = 1000;

void BM_ParseOnly(benchmark::State& state) {
  const auto bytes = telemetry(kSamples);
  int64_t frames = 0;
  for (auto _ : state) {
    mav::Parser parser([&](const mav::Frame& f) { benchmark::DoNotOptimize(f.msgid); ++frames; });
    parser.feed(bytes.data(), bytes.size());
  }
  state.SetItemsProcessed(frames);
}
BENCHMARK(BM_ParseOnly);

// Decode and convert: what the bridge does per received message (per item: one frame).
void BM_DecodeAndConvert(benchmark::State& state) {
  const auto bytes = telemetry(kSamples);
  int64_t frames = 0, samples = 0;
  for (auto _ : state) {
    ap::BridgeConfig c;
    c.telemetry.clock.mode = ap::ClockMode::kDevice;
    ap::AutopilotBridge bridge(c);
    bridge.onBytes(bytes.data(), bytes.size(), 0, 0);
    const auto out = bridge.takeOdometry();
    samples += static_cast<int64_t>(out.size());
    frames += static_cast<int64_t>(bridge.parserCounts().frames);
  }
  if (samples != static_cast<int64_t>(state.iterations()) * kSamples) state.SkipWithError("a sample was not made");
  state.SetItemsProcessed(frames);
}
BENCHMARK(BM_DecodeAndConvert);

void BM_SetpointEncode(benchmark::State& state) {
  mav::Encoder enc(245, 191);
  mav::SetPositionTargetLocalNed sp;
  sp.type_mask = mav::position_target_mask::kVelocityAndYawRate;
  sp.vx = 0.4f; sp.vy = -0.2f; sp.vz = 0.05f; sp.yaw_rate = 0.1f;
  for (auto _ : state) {
    auto f = enc.encode(sp);
    benchmark::DoNotOptimize(f.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SetpointEncode);

}  // namespace

BENCHMARK_MAIN();
