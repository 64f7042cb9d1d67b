#!/bin/bash
# glint-view's CPU and push sizes on a recorded run played back as a ground station hears it
# (docs/view.md): the swarm bus's states, pose summaries and heartbeats, the simulator's truth and
# ranges, played with lcm-logplayer inside a private network namespace (loopback only).
#   test/view/measure_view_load.sh LOG [GLINT_VIEW] [SPEED] [SECONDS]
# Prints, over SECONDS each: glint-view's CPU (utime + stime from /proc/PID/stat over the wall
# interval) with no stream open, then with one /events?observer=0 stream read (as the page opens
# it), and that stream's updates per second and bytes per update (full and incremental ones).
set -euo pipefail
if [ "${GLINT_MEASURE_IN_NAMESPACE:-}" != 1 ]; then
  exec unshare --net env GLINT_MEASURE_IN_NAMESPACE=1 "$0" "$@"
fi
log=${1:?usage: measure_view_load.sh LOG [GLINT_VIEW] [SPEED] [SECONDS]}
view=${2:-$(dirname "$0")/../../build/bin/glint-view}
speed=${3:-3.47}
seconds=${4:-10}
url='udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304'
port=18611
channels='^(AGENT_STATE_[0-9]+|POSE_SUMMARY_[0-9]+|STATUS_.*|FORMATION|TRUTH|UWB_RANGE)$'
work=$(mktemp -d)
ip link set lo up
ip route add 224.0.0.0/4 dev lo

"$view" --lcm-url "$url" --port $port > "$work/view.log" 2>&1 &
view_pid=$!
lcm-logplayer -s "$speed" -e "$channels" -l "$url" "$log" > "$work/player.log" 2>&1 &
player_pid=$!
trap 'kill $player_pid $view_pid 2> /dev/null || true; rm -rf "$work"' EXIT
sleep 15  # the swarm in the view: every aircraft heard, trails and series filled

cpu_ticks() { awk '{ sub(/.*\) /, ""); print $12 + $13 }' "/proc/$view_pid/stat"; }
percent() { python3 -c "import os; print('%.1f' % (100.0 * ($2 - $1) / os.sysconf('SC_CLK_TCK') / $3))"; }

t0=$(cpu_ticks); w0=$(date +%s.%N)
sleep "$seconds"
t1=$(cpu_ticks); w1=$(date +%s.%N)
idle=$(percent "$t0" "$t1" "$(echo "$w1 - $w0" | bc)")

t0=$(cpu_ticks); w0=$(date +%s.%N)
timeout "$seconds" curl -s -N "http://127.0.0.1:$port/events?observer=0" > "$work/events.txt" || true
t1=$(cpu_ticks); w1=$(date +%s.%N)
streaming=$(percent "$t0" "$t1" "$(echo "$w1 - $w0" | bc)")
aircraft=$(curl -s "http://127.0.0.1:$port/state" | python3 -c "import json, sys; print(len(json.load(sys.stdin)['aircraft']))")

python3 - "$work/events.txt" "$seconds" "$idle" "$streaming" "$aircraft" <<'EOF'
import json, sys
path, seconds, idle, streaming, aircraft = sys.argv[1], float(sys.argv[2]), sys.argv[3], sys.argv[4], sys.argv[5]
events = [line[6:] for line in open(path, encoding="utf-8", errors="replace") if line.startswith("data: ")]
full = [e for e in events if '"full":true' in e or '"full"' not in e]
delta = [e for e in events if '"full":false' in e]
size = lambda xs: sum(len(x) + 8 for x in xs) / max(1, len(xs))  # "data: " + the blank line
print("aircraft %s; glint-view CPU %s %% of a core with no stream, %s %% with one /events stream" % (aircraft, idle, streaming))
print("stream: %.1f updates/s, %.0f bytes per update on average (%d full of %.0f B, %d incremental of %.0f B)"
      % (len(events) / seconds, size(events), len(full), size(full), len(delta), size(delta)))
for e in events[-1:]:
    j = json.loads(e)
    print("last update's keys:", sorted(j.keys()))
EOF
