#!/usr/bin/env python3
"""CPU per process kind of a glint-launch run, from each process's last log line
("stopped: ... cpu X s in Y s (Z % of a core)"): count, median CPU share of one core, total cores.
Usage: docs/evidence/cpu-per-process.py RUN_FOLDER"""
import collections
import pathlib
import re
import statistics
import sys

line = re.compile(r"(glint-[a-z-]+)(?:\[\d+\])?: stopped: .*cpu ([0-9.]+) s in ([0-9.]+) s")
share = collections.defaultdict(list)
cpu_total, wall = 0.0, 0.0
for log in sorted(pathlib.Path(sys.argv[1], "logs").glob("*.log")):
    for m in line.finditer(log.read_text(errors="replace")):
        name, cpu_s, up_s = m.group(1), float(m.group(2)), float(m.group(3))
        share[name].append(100.0 * cpu_s / max(up_s, 1e-3))
        cpu_total += cpu_s
        wall = max(wall, up_s)
for name, values in sorted(share.items()):
    print(f"{name:18s} {len(values):3d}  median {statistics.median(values):5.1f} % of a core (max {max(values):5.1f} %)")
print(f"together {cpu_total / max(wall, 1e-3):.2f} cores over {wall:.1f} s")
