#!/usr/bin/env bash
# ctest install.DebRootRunsInstalled (label deb): the root that scripts/deb-hosts installed the .deb
# into with apt (host A's, over the cached bare bookworm) still runs: every binary the package put in
# /usr/bin finds its libraries (ldd in the root), and the installed glint-launch runs a short
# formation-converge there (chroot; its own data from /usr/share/glint, lcm-logger from Debian's
# liblcm-bin) that converges, and the installed glint-eval says so. It checks the package that was
# installed last, not this build: run `sudo ./scripts/deb-hosts --no-lan` to reinstall. Skips (77)
# without root, namespaces, the cached base or the installed root: it never downloads anything.
# Everything runs in a private mount and network namespace, so no mount outlives it and nothing
# leaves loopback; the overlay is read-only (a tmpfs takes the run), so the root is not changed.
set -euo pipefail
base=${GLINT_BOOKWORM_BASE:-/var/tmp/glint-bookworm}
roots=${GLINT_DEB_ROOTS:-/var/tmp/glint-deb-hosts}
skip() { echo "SKIPPED: $*"; exit 77; }
make_it="make it with: sudo ./scripts/deb-hosts --no-lan"
[[ $(id -u) -eq 0 ]] || skip "needs root (chroot, mounts)"
[[ -f $base/.glint-bookworm-base ]] || skip "no cached bookworm base in $base ($make_it)"
[[ -x $roots/a/upper/usr/bin/glint-launch ]] || skip "no installed root in $roots/a ($make_it)"
unshare --mount --propagation private --net true 2>/dev/null || skip "mount and network namespaces are not allowed here"

r=$(mktemp -d)
trap 'rmdir "$r" 2>/dev/null || true' EXIT
unshare --mount --propagation private --net bash -s "$base" "$roots/a/upper" "$r" <<'EOF'
set -euo pipefail
base=$1 upper=$2 r=$3
mount -t overlay overlay -o "lowerdir=$upper:$base" "$r"
mount -t proc proc "$r/proc"
mount --rbind /dev "$r/dev"
mount -t tmpfs tmpfs "$r/tmp"
fail() { echo "FAILED: $*"; exit 1; }

n=0
for f in $(chroot "$r" dpkg -L glint | grep '^/usr/bin/'); do
  missing=$(chroot "$r" ldd "$f" | grep 'not found' || true)
  [[ -z $missing ]] || fail "$f: $missing"
  n=$((n + 1))
done
((n >= 15)) || fail "only $n binaries in the installed package"
echo "ldd: every library of the $n installed binaries found"

ip link set lo up
ip route add 224.0.0.0/4 dev lo
chroot "$r" env -u GLINT_CONFIG_DIR -u GLINT_SCRIPTS_DIR /usr/bin/glint-launch --scenario formation-converge --seed 7 \
  --duration 12 --speed 2 --lcm-url 'udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304' --out /tmp/run \
  >"$r/tmp/launch.log" 2>&1 || { tail -n 20 "$r/tmp/launch.log"; fail "the installed glint-launch failed"; }
grep -q 'binaries /usr/bin, scenario /usr/share/glint/config/scenarios/formation-converge.yaml' "$r/tmp/launch.log" ||
  { head -n 5 "$r/tmp/launch.log"; fail "the launcher did not run from /usr"; }
chroot "$r" /usr/bin/glint-eval /tmp/run/swarm.lcmlog --out /tmp/run/eval --no-plots >/dev/null ||
  fail "the installed glint-eval failed"
python3 - "$r/tmp/run/eval/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
c, rel = s["convergence_time_s"], s["relative_error_m"]["after_convergence"]
print(f"installed run: convergence {c} s, relative error after convergence {rel} m")
# formation-converge converges in about 4 s with about 0.3 m; a broken install gives no estimate.
sys.exit(0 if c is not None and c < 8 and rel is not None and rel < 0.6 else 1)
PY
EOF
