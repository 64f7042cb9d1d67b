#!/bin/bash
# Each of the bridge's safety rules switched off in a copy of autopilot/bridge.cpp, the rules'
# tests (test/autopilot/test_bridge.cpp) built against the copy and run: the test of that rule
# must fail. Needs a configured build (build/rooms) and libgtest. Usage: docs/evidence/bridge-rules-off.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
rule_off() {  # NAME SED-EXPRESSION
  sed "$2" autopilot/bridge.cpp > "$work/bridge_$1.cpp"
  cmp -s autopilot/bridge.cpp "$work/bridge_$1.cpp" && { echo "$1: the edit no longer applies"; return 1; }
  g++ -O1 -std=c++17 -I build/rooms/autopilot -I build/rooms/sanity test/autopilot/test_bridge.cpp \
    "$work/bridge_$1.cpp" autopilot/telemetry.cpp autopilot/mavlink_codec.cpp \
    -lgtest -lgtest_main -lcrypto -lpthread -o "$work/t_$1"
  local failed
  failed=$("$work/t_$1" 2>&1 | grep -E '^\[  FAILED  \] Bridge' | sed 's/\[  FAILED  \] //; s/ (.*//' | sort -u | tr '\n' ' ' || true)
  printf '%-14s %s\n' "$1" "${failed:-NOTHING FAILED}"
}
echo "rule off       tests that fail"
rule_off arm 's/  if (config_.arm \&\& heard_ \&\& !armed_/  if (heard_ \&\& !armed_/'
rule_off release '/^  if (state_ == BridgeState::kOffboard) {$/,/^    ++counts_.releases;$/ s/    state_ = BridgeState::kReleased;/    state_ = BridgeState::kStreaming;/'
rule_off timeout 's/  if (commandFresh(now_us) \&\& !command_->hover) c = limited(\*command_);/  if (command_ \&\& !command_->hover) c = limited(*command_);/'
rule_off lost 's/  if (sample \&\& heard_ \&\& state_ != BridgeState::kLost) odometry_.push_back(\*sample);/  if (sample \&\& heard_) odometry_.push_back(*sample);/'
rule_off fence 's/      c.vel_mps\[a\] = std::clamp(c.vel_mps\[a\], lo, hi);/      (void)lo; (void)hi;/'
rule_off stream_first 's/          now_us - stream_started_us_ >= secondsToUs(config_.stream_before_mode_s) \&\& commandFresh(now_us)) {/          commandFresh(now_us)) {/'
rule_off hold 's/        requestMode(holdMode(), now_us);/        (void)0;/'
rule_off speed 's/  if (h > config_.max_speed_mps) {/  if (false) {/'
