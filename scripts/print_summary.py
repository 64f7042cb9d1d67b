#!/usr/bin/env python3
"""Prints a run's summary.json (written by glint-eval) as a table."""
import json
import sys


def fmt(value, unit=""):
    if value is None:
        return "-"
    if isinstance(value, float):
        return f"{value:.3f}{unit}"
    return f"{value}{unit}"


def main(path):
    with open(path) as f:
        s = json.load(f)
    rows = [
        ("scenario", s.get("scenario")),
        ("agents", s.get("agents")),
        ("duration", fmt(s.get("duration_s"), " s")),
        ("convergence time", fmt(s.get("convergence_time_s"), " s")),
    ]
    for key, unit in (("relative_error_m", " m"), ("heading_error_deg", " deg"), ("formation_error_m", " m")):
        v = s.get(key) or {}
        rows.append((f"{key} mean / after convergence", f"{fmt(v.get('mean'), unit)} / {fmt(v.get('after_convergence'), unit)}"))
    for source, axes in (s.get("mae_m") or {}).items():
        rows.append((f"MAE {source} x, y, z", ", ".join(fmt(a, " m") for a in axes)))
    for source, n in (s.get("nees") or {}).items():
        run = (n or {}).get("run") or {}
        rows.append((f"NEES {source} mean / inside 95%", f"{fmt(run.get('mean'))} / {fmt(run.get('inside_95'))}"))
    p = s.get("processes") or {}
    rows.append(("processes started / crashed", f"{p.get('started')} / {p.get('crashed')}"))
    width = max(len(r[0]) for r in rows)
    for name, value in rows:
        print(f"  {name:<{width}}  {value}")


if __name__ == "__main__":
    main(sys.argv[1])
