// The LinkTrack parser's cost per range: a stream of NodeFrame2 (4 and 10 nodes: a small and a
// large swarm) and NodeFrame3 frames, fed in 256-byte reads as a serial port hands them over,
// decoded into the frame the callback sees. Target: <= 0.5 us per range. The encoder's cost per
// frame beside it (the simulator's emulated LinkTrack). Report the median of repetitions:
//   bench_linktrack --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "uwb/linktrack.hpp"

namespace lt = glint::linktrack;

namespace {

lt::LinkTrackFrame sampleFrame(lt::FrameType type, int nodes, uint32_t t_ms) {
  lt::LinkTrackFrame f;
  f.type = type;
  f.role = lt::role::kTag;
  f.id = 3;
  f.system_time_ms = t_ms;
  f.local_time_ms = t_ms + 17;
  f.supply_voltage_v = 5.0;
  f.position_m = {1.5, -2.0, 0.8};
  if (type == lt::FrameType::kNodeFrame3) f.position_m = {};
  for (int k = 0; k < nodes; ++k) {
    lt::LinkTrackNode n;
    n.role = lt::role::kNode;
    n.id = static_cast<uint8_t>(k);
    n.distance_m = 1.0 + 0.731 * k + 0.001 * (t_ms % 97);
    n.fp_rssi_dbm = -80.5;
    n.rx_rssi_dbm = -78.0;
    n.system_time_ms = type == lt::FrameType::kNodeFrame2 ? t_ms - 3 : 0;
    f.nodes.push_back(n);
  }
  return f;
}

constexpr int kFrames = 1000;

std::vector<uint8_t> stream(lt::FrameType type, int nodes) {
  std::vector<uint8_t> out;
  for (int k = 0; k < kFrames; ++k) {
    const auto f = lt::encodeFrame(sampleFrame(type, nodes, static_cast<uint32_t>(1000 + 20 * k)));
    out.insert(out.end(), f.begin(), f.end());
  }
  return out;
}

void parsePerRange(benchmark::State& state, lt::FrameType type) {
  const int nodes = static_cast<int>(state.range(0));
  const auto bytes = stream(type, nodes);
  double sum_m = 0.0;
  lt::LinkTrackParser parser([&](const lt::LinkTrackFrame& f) {
    for (const auto& n : f.nodes) sum_m += n.distance_m;
  });
  for (auto _ : state) {
    for (std::size_t at = 0; at < bytes.size(); at += 256)
      parser.feed(bytes.data() + at, std::min<std::size_t>(256, bytes.size() - at));
    benchmark::DoNotOptimize(sum_m);
  }
  const double ranges = static_cast<double>(state.iterations()) * kFrames * nodes;
  state.SetItemsProcessed(static_cast<int64_t>(ranges));
  // Seconds per range (shown with an SI prefix: "n" is ns).
  state.counters["per_range"] = benchmark::Counter(ranges, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  if (parser.counts().frames != static_cast<uint64_t>(kFrames) * state.iterations()) state.SkipWithError("frames lost");
}

void BM_ParseNodeFrame2(benchmark::State& state) { parsePerRange(state, lt::FrameType::kNodeFrame2); }
void BM_ParseNodeFrame3(benchmark::State& state) { parsePerRange(state, lt::FrameType::kNodeFrame3); }
BENCHMARK(BM_ParseNodeFrame2)->Arg(4)->Arg(10);
BENCHMARK(BM_ParseNodeFrame3)->Arg(4)->Arg(10);

void BM_EncodeNodeFrame2(benchmark::State& state) {
  const auto f = sampleFrame(lt::FrameType::kNodeFrame2, static_cast<int>(state.range(0)), 5000);
  for (auto _ : state) {
    auto bytes = lt::encodeNodeFrame2(f);
    benchmark::DoNotOptimize(bytes.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_EncodeNodeFrame2)->Arg(4)->Arg(10);

}  // namespace

BENCHMARK_MAIN();
