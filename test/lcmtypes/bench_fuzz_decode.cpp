// Decoding fuzzer at scale: 10^6 hostile cases per message type through the pre-decode check
// (lcmtypes/check.hpp), and the decode of whatever passes, as every subscriber does. Reports
// cases/s per type; a crash or an exhausted memory would end the program (the counters show
// how many cases passed the check and decoded).
//   build/bin/bench_fuzz_decode
#include <benchmark/benchmark.h>

#include "fuzz_cases.hpp"

namespace {

constexpr int64_t kCasesPerType = 1000000;

template <class Msg>
void BM_FuzzDecode(benchmark::State& state) {
  glint::fuzz::CaseGenerator<Msg> gen(0xbe7c4000u);
  std::vector<uint8_t> bytes;
  int64_t cases = 0, passed = 0, decoded = 0;
  for (auto _ : state) {
    gen.next(&bytes);
    ++cases;
    Msg msg;
    if (!glint::lcmtypes::checkEncoded<Msg>(bytes.data(), bytes.size())) continue;
    ++passed;
    if (msg.decode(bytes.data(), 0, static_cast<int>(bytes.size())) >= 0) ++decoded;
    benchmark::DoNotOptimize(msg);
  }
  state.SetItemsProcessed(cases);
  state.counters["cases"] = static_cast<double>(cases);
  state.counters["passed"] = static_cast<double>(passed);
  state.counters["decoded"] = static_cast<double>(decoded);
}

#define GLINT_FUZZ(T) BENCHMARK_TEMPLATE(BM_FuzzDecode, glint::T)->Iterations(kCasesPerType)->Unit(benchmark::kMillisecond)
GLINT_FUZZ(agent_state_t);
GLINT_FUZZ(blob_observation_t);
GLINT_FUZZ(blob_t);
GLINT_FUZZ(formation_t);
GLINT_FUZZ(image_t);
GLINT_FUZZ(odometry_t);
GLINT_FUZZ(relative_pose_t);
GLINT_FUZZ(relative_poses_t);
GLINT_FUZZ(status_t);
GLINT_FUZZ(dataset_info_t);
GLINT_FUZZ(truth_t);
GLINT_FUZZ(uwb_range_t);
GLINT_FUZZ(velocity_cmd_t);

}  // namespace

BENCHMARK_MAIN();
