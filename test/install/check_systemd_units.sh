#!/usr/bin/env bash
# systemd-analyze verify on every glint unit, each template as an instance (aircraft 3), with
# ExecStart pointing at the build's binaries: no warning, no error. Skipped (77) without systemd.
#   check_systemd_units.sh UNIT_DIR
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
