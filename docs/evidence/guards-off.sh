#!/bin/bash
# The hostile-input guards of the time and value cases switched off in a scratch copy of the
# committed tree (git archive HEAD), the tests of those guards built there and run: each test that
# tests a guard must fail without it (docs/hostile-input.md). The branch itself never holds a
# guard turned off. Every edit must match exactly once, else the script stops naming it: the code
# moved and the edit must follow it.
#
# Usage: docs/evidence/guards-off.sh [--apply-only] [DIR]
#   DIR: the scratch copy (default: a new temporary folder, kept for reading the build).
#   --apply-only: copy and edit, do not build (to check that every edit still applies).
#   JOBS=N: build jobs (default 1).
set -euo pipefail
cd "$(dirname "$0")/../.."
apply_only=0
if [[ ${1:-} == --apply-only ]]; then apply_only=1; shift; fi
work=${1:-$(mktemp -d /tmp/guards-off.XXXXXX)}
mkdir -p "$work"
git archive HEAD | tar -x -C "$work"
echo "scratch copy of $(git rev-parse --short HEAD): $work"

python3 - "$work" <<'EOF'
import sys
root = sys.argv[1]
# (file, what the guard's code reads, what it reads with the guard off)
EDITS = [
    ("agents/agent_process.cpp",
     "bool AgentProcess::timeOk(const std::string& channel, int sender_id, int64_t utime, bool* rebased) {\n",
     "bool AgentProcess::timeOk(const std::string& channel, int sender_id, int64_t utime, bool* rebased) {\n"
     "  if ((*rebased = false), true) return true;  // GUARD OFF: no time gate\n"),
    ("agents/agent_process.cpp",
     "  if (const char* why = sanity::check(range); *why) return bus_.reject(channel, why);\n",
     "  // GUARD OFF: no bounds on UWB_RANGE\n"),
    ("agents/agent_process.cpp",
     "  if (const char* why = sanity::check(odom); *why) return bus_.reject(channel, why);\n",
     "  // GUARD OFF: no bounds on ODOM\n"),
    ("controller/controller_node.cpp",
     "  if (const char* why = sanity::check(msg); *why) return {why};\n"
     "  if (msg.sender_id != selfId()) return {\"odometry of another aircraft\"};\n",
     "  // GUARD OFF: no bounds on ODOM\n"
     "  if (msg.sender_id != selfId()) return {\"odometry of another aircraft\"};\n"),
    ("controller/controller_node.cpp",
     "  if (const char* why = sanity::check(msg); *why) return {why};\n"
     "  if (msg.sender_id != selfId()) return {\"relative poses of another observer\"};\n",
     "  // GUARD OFF: no bounds on REL_POSE\n"
     "  if (msg.sender_id != selfId()) return {\"relative poses of another observer\"};\n"),
    ("controller/controller_node.cpp",
     "sanity::TimeCheck ControllerNode::checkTime(int source, int64_t utime) {\n",
     "sanity::TimeCheck ControllerNode::checkTime(int source, int64_t utime) {\n"
     "  if (source >= 0 || utime != 0) return {};  // GUARD OFF: no time gate\n"),
    ("estimator/estimator_node.cpp",
     "sanity::TimeCheck EstimatorNode::checkTime(int source, int64_t utime) {\n",
     "sanity::TimeCheck EstimatorNode::checkTime(int source, int64_t utime) {\n"
     "  if (source >= 0 || utime != 0) return {};  // GUARD OFF: no time gate\n"),
    ("estimator/estimator_node.cpp",
     "  if (const char* why = sanity::check(msg); *why) return {why};\n"
     "  const auto t = checkTime(msg.sender_id, msg.utime);\n",
     "  // GUARD OFF: no bounds on AGENT_STATE\n"
     "  const auto t = checkTime(msg.sender_id, msg.utime);\n"),
    ("estimator/estimator_node.cpp",
     "    if (d > limit || d < -limit) {\n",
     "    if (false && (d > limit || d < -limit)) {  // GUARD OFF: a neighbour's time not judged against the observer's\n"),
    ("estimator/estimator_node.cpp",
     "    if (const char* why = sanity::checkCarriedRange(msg.ranges[k], msg.utime); *why) {\n",
     "    if (const char* why = \"\"; *why) {  // GUARD OFF: carried ranges unchecked\n"),
    ("estimator/estimator_node.cpp",
     "    markImplausibleInvalid(&poses, &reasons);\n",
     "    // GUARD OFF: implausible poses published as they are\n"),
    ("sim/command_gate.hpp",
     "  if (cmd.target_id != id) return \"command target does not match its channel\";\n",
     "  // GUARD OFF: any target_id\n"),
    ("sim/command_gate.hpp",
     "  if (const char* why = sanity::check(cmd); *why) return why;\n",
     "  // GUARD OFF: no bounds on CMD_VEL\n"),
    ("sim/world.cpp",
     "  if (m > 1e3) v *= 1e3 / m;\n",
     "  (void)m;  // GUARD OFF: huge commands not scaled\n"),
    ("sim/world.cpp",
     "  a.cmd_utime = std::min(utime, now_utime_);\n",
     "  a.cmd_utime = utime;  // GUARD OFF: the command's own stamp starts its timeout\n"),
]
failed = False
for path, guard, off in EDITS:
    full = root + "/" + path
    text = open(full, encoding="utf-8").read()
    n = text.count(guard)
    if n != 1:
        print("guards-off: %s: the guard %r stands %d times (expected once): the edit no longer applies" %
              (path, guard.strip().splitlines()[0], n))
        failed = True
        continue
    open(full, "w", encoding="utf-8").write(text.replace(guard, off))
print("guards-off: not every edit applied" if failed else "guards-off: all %d edits applied" % len(EDITS))
sys.exit(1 if failed else 0)
EOF

[[ $apply_only -eq 1 ]] && exit 0

cmake -S "$work" -B "$work/build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$work/build" -j"${JOBS:-1}" --target test_agent test_controller test_sim test_localizer >/dev/null
bin="$work/build/bin"
# Each test alone (a crash in one does not hide the others), its verdict with the guards off.
run() {  # BINARY SUITE
  local t
  for t in $("$bin/$1" --gtest_list_tests --gtest_filter="$2.*" | awk '/^[^ ]/ {s=$1} /^  / {print s $1}'); do
    if "$bin/$1" --gtest_filter="$t" >"$work/$t.log" 2>&1; then echo "passes  $t"; else echo "FAILS   $t"; fi
  done
}
echo "with the guards off:"
run test_agent AgentSanity
run test_controller ControllerNode
run test_localizer EstimatorSanity
run test_sim CommandAuthority
echo "(each test's output: $work/<test>.log)"
