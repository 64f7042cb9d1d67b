#!/usr/bin/env bash
# systemd-analyze verify on every glint unit, each template as an instance (aircraft 3), with
# ExecStart pointing at the build's binaries: no warning, no error. Skipped (77) without systemd.
# With DROPIN_DIR (NAME.d/*.conf beside no unit), each unit with its drop-ins is verified too, as
# systemd would merge them (the unit, then the drop-ins appended).
#   check_systemd_units.sh UNIT_DIR [DROPIN_DIR]
set -euo pipefail
units=$1
command -v systemd-analyze >/dev/null || { echo "systemd-analyze is missing: apt-get install systemd"; exit 77; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
n=0
for f in "$units"/*; do
  name=$(basename "$f")
  cp "$f" "$work/${name/@./@3.}"   # glint-estimator@.service -> glint-estimator@3.service
  n=$((n + 1))
done
((n >= 7)) || { echo "only $n units in $units"; exit 1; }
# The credential and environment files live on the aircraft, not here: verify checks the units'
# syntax, directives and executables.
out=$(cd "$work" && SYSTEMD_LOG_LEVEL=notice systemd-analyze verify --man=no ./*.service ./*.target 2>&1) || {
  echo "$out"; exit 1; }
if [[ -n $out ]]; then echo "$out"; exit 1; fi
echo "systemd-analyze verify: $n units clean ($(cd "$work" && ls | paste -sd ' '))"
if [[ -n ${2:-} ]]; then
  merged=$work/with-drop-ins
  mkdir -p "$merged"
  cp "$work"/*.target "$merged"
  m=0
  for d in "$2"/*.d; do
    name=$(basename "$d" .d)
    cat "$units/$name" "$d"/*.conf > "$merged/${name/@./@3.}"
    m=$((m + 1))
  done
  ((m >= 6)) || { echo "only $m drop-in folders in $2"; exit 1; }
  out=$(cd "$merged" && SYSTEMD_LOG_LEVEL=notice systemd-analyze verify --man=no ./*.service 2>&1) || { echo "$out"; exit 1; }
  if [[ -n $out ]]; then echo "$out"; exit 1; fi
  echo "systemd-analyze verify: $m units with their drop-ins clean"
fi
