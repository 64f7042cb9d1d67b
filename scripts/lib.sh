# Shared by scripts/*: the one set-up step (install what is missing), the build, and the
# network set-up for LCM. Source it; do not run it.
GLINT_ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
GLINT_BUILD=${GLINT_BUILD:-$GLINT_ROOT/build}
GLINT_BIN=$GLINT_BUILD/bin

# Debian bookworm packages glint needs to build, test and run its demo and tools.
GLINT_PACKAGES=(
  cmake g++ make pkg-config
  liblcm-dev liblcm-bin liblcm-java
  libeigen3-dev libopencv-dev libspdlog-dev libcli11-dev libyaml-cpp-dev nlohmann-json3-dev libssl-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  openjdk-17-jdk-headless libjchart2d-java
  iproute2 util-linux procps
  dpkg-dev
  python3 python3-matplotlib python3-numpy
  xvfb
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
  ((${#missing[@]} == 0)) && return 0
  if [[ $(id -u) -ne 0 ]]; then
    glint_log "missing packages: ${missing[*]}"
    glint_log "install them with: sudo apt-get install -y ${missing[*]}"
    return 1
  fi
  glint_log "installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq >/dev/null
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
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
