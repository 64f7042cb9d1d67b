# Shared by scripts/*: the one set-up step (install what is missing), the build, and the
# network set-up for LCM. Source it; do not run it.
GLINT_ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
GLINT_BUILD=${GLINT_BUILD:-$GLINT_ROOT/build}
GLINT_BIN=$GLINT_BUILD/bin

# Debian bookworm packages glint needs to build, test and run its demo and tools.
GLINT_PACKAGES=(
  cmake g++ make pkg-config
  liblcm-dev liblcm-bin liblcm-java
  libeigen3-dev libopencv-dev libspdlog-dev libcli11-dev libyaml-cpp-dev nlohmann-json3-dev libssl-dev zlib1g-dev libzstd-dev libcpp-httplib-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  openjdk-17-jdk-headless libjchart2d-java
  iproute2 util-linux procps tcpdump
  dpkg-dev
  python3 python3-matplotlib python3-numpy python3-pandas
  xvfb
  nodejs
  chromium
  systemd
)

# What scripts/deb-hosts needs besides (a bare bookworm root; the real interfaces watched).
GLINT_DEB_HOSTS_PACKAGES=(debootstrap tcpdump)

glint_log() { printf '[glint] %s\n' "$*" >&2; }

# Installs the packages that are missing; quiet when everything is there.
glint_setup() {
  local missing=() pkg
  for pkg in "${GLINT_PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q 'install ok installed' || missing+=("$pkg")
  done
  if ((${#missing[@]} == 0)); then
    glint_setup_node
    return 0
  fi
  if [[ $(id -u) -ne 0 ]]; then
    glint_log "missing packages: ${missing[*]}"
    glint_log "install them with: sudo apt-get install -y ${missing[*]}"
    return 1
  fi
  glint_log "installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq >/dev/null
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
  glint_setup_node
}

# The test tools from the npm registry (test tools only, never vendored), each folder installed
# from its committed lock file when node_modules is missing or older than it: node-mavlink, the
# MAVLink conformance tests' peer (test/autopilot/node), and @mcap/core, the MCAP export's reader
# (test/export/node). Debian's nodejs comes without npm (a package of its own; some nodejs builds
# bundle it, and then conflict with that package): npm is installed only when missing. Quiet when
# all is there; without npm or the registry it warns and goes on (those tests then skip, saying
# why), and leaves no half-installed node_modules behind.
glint_setup_node() {
  local dir
  for dir in "$GLINT_ROOT/test/autopilot/node" "$GLINT_ROOT/test/export/node"; do
    glint_setup_node_dir "$dir"
  done
}

glint_setup_node_dir() {
  local dir=$1 log
  [[ -f $dir/package-lock.json ]] || return 0
  [[ -d $dir/node_modules && ! $dir/package-lock.json -nt $dir/node_modules ]] && return 0
  if ! command -v npm >/dev/null 2>&1 && [[ $(id -u) -eq 0 ]]; then
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends npm >/dev/null 2>&1 || true
  fi
  if ! command -v npm >/dev/null 2>&1; then
    glint_log "warning: npm not found: the tests using ${dir#"$GLINT_ROOT"/} will skip (install nodejs and npm)"
    return 0
  fi
  if log=$(cd "$dir" && npm ci --no-audit --no-fund --loglevel=error 2>&1); then
    touch "$dir/node_modules"  # newer than the lock file from now on
    return 0
  fi
  rm -rf "$dir/node_modules"
  glint_log "warning: npm ci in ${dir#"$GLINT_ROOT"/} failed (registry unreachable?): the tests using it will skip"
  printf '%s\n' "$log" | grep -m 2 -E 'npm (error|ERR!) code |reason: ' | sed 's/^/[glint]   /' >&2 || true
  return 0
}

glint_build() {
  local jobs
  jobs=$(nproc 2>/dev/null || echo 2)
  cmake -S "$GLINT_ROOT" -B "$GLINT_BUILD" -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$GLINT_BUILD" -j"$jobs" -- --no-print-directory | grep -Ev '^\[ *[0-9]+%\] (Building|Linking|Built)' || true
  [[ ${PIPESTATUS[0]} -eq 0 ]]
}

glint_has_multicast_route() {
  ip route show table all 2>/dev/null | grep -Eq '^(multicast )?(224\.0\.0\.0/4|default)|^multicast' && return 0
  ip route get 239.255.76.67 >/dev/null 2>&1
}

# LCM's udpm needs a multicast route (docs/lcm.md): add it to lo as root, else name the fix.
glint_ensure_multicast_route() {
  glint_has_multicast_route && return 0
  if [[ $(id -u) -eq 0 ]]; then
    ip link set lo up
    ip route add 224.0.0.0/4 dev lo
    glint_log "added the multicast route: ip route add 224.0.0.0/4 dev lo"
    return 0
  fi
  glint_log "this host has no multicast route, which LCM needs. Run: sudo ip route add 224.0.0.0/4 dev lo"
  return 1
}

# True when this shell may create a private network namespace (root with unshare).
glint_can_unshare() {
  [[ $(id -u) -eq 0 ]] && command -v unshare >/dev/null && unshare --net true 2>/dev/null
}
