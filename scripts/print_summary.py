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
    for ph in s.get("phases") or []:  # a scenario with faults (glint-eval --phases)
        f = ph.get("formation_error_m") or {}
        extra = ""
        if ph.get("all_followers_hovering_after_s") is not None:
            extra += f", all hovering after {ph['all_followers_hovering_after_s']:.1f} s"
        if ph.get("followers_following_after_end_s") is not None:
            extra += f", following {ph['followers_following_after_end_s']:.1f} s after"
        if ph.get("formation_resumed_after_end_s") is not None:
            extra += f", formation back {ph['formation_resumed_after_end_s']:.1f} s after"
        rows.append((f"phase {ph.get('name')} {ph.get('from_s'):.0f}-{ph.get('to_s'):.0f} s",
                     f"relative {fmt(ph.get('relative_error_m'), ' m')}, formation {fmt(f.get('mean'), ' m')}{extra}"))
    b = s.get("mavlink_bridges")
    if b:  # aircraft behind autopilots (glint-mavlink)
        states = sorted({v.get("state") for v in (b.get("bridges") or {}).values()})
        rows.append(("autopilot bridges", f"{b.get('count')}: setpoints >= {fmt(b.get('setpoint_hz_min'), ' Hz')}, "
                     f"CRC errors {b.get('crc_errors')}, sequence lost {b.get('seq_lost')}, "
                     f"out of bounds {b.get('out_of_bounds')}; last state {', '.join(states)}"))
    u = s.get("uwb_radios")
    if u:  # ranges through UWB drivers (glint-uwb)
        reached = ("every range reached UWB_RANGE" if u.get("every_range_reached")
                   else f"{u.get('lost')} module frames not published")
        rows.append(("UWB radios", f"{u.get('count')}: {u.get('exchanges')} exchanges drawn, {u.get('ranges_published')} "
                     f"ranges published ({reached}), checksum failures {u.get('checksum_failures')}; "
                     f"{u.get('ranges_in_log')} in the log ({u.get('not_recorded')} not recorded)"))
    rec = s.get("recorder")
    if rec:  # glint-record's own count of what it could not record
        why = f"; stopped: {rec.get('stopped_why')}" if rec.get("stopped_why") else ""
        rows.append(("recording", f"{rec.get('recorded')} messages, not recorded {rec.get('not_recorded')} "
                     f"(queue full {rec.get('dropped_queue_full')}, after a stop {rec.get('dropped_stopped')}, "
                     f"kernel {rec.get('socket_drops')}){why}"))
    t = s.get("traffic") or {}
    if t.get("bytes_per_s"):  # what the bus carried, by the recorder's clock
        kinds = sorted((t.get("per_kind") or {}).items(), key=lambda kv: -(kv[1].get("bytes_per_s") or 0))[:3]
        top = ", ".join(f"{k} {v['bytes_per_s'] / 1e3:.1f}" for k, v in kinds if v.get("bytes_per_s"))
        rows.append(("bus traffic", f"{t['bytes_per_s'] / 1e3:.1f} kB/s, {t['bytes_per_s_per_aircraft'] / 1e3:.1f} "
                     f"kB/s per aircraft (most: {top} kB/s)"))
    r = s.get("restarts") or {}
    if r.get("total"):
        hangs = r.get("hangs_per_process") or {}
        rows.append(("restarts", ", ".join(f"{k} {v}" + (f" ({hangs[k]} hung)" if hangs.get(k) else "")
                                          for k, v in (r.get("per_process") or {}).items() if v)))
        rows.append(("  of them after a hang", f"{r.get('hangs', 0)} (the watchdog: no ping from the process's loop)"))
        for k in r.get("recovery") or []:
            rows.append((f"  {k.get('process')} killed at {fmt(k.get('killed_at_s'), ' s')}",
                         f"output back {fmt(k.get('output_back_after_s'), ' s')}, error within 10 % of the others' "
                         f"{fmt(k.get('error_back_after_s'), ' s')}, of its own level {fmt(k.get('error_back_vs_before_after_s'), ' s')}"))
    width = max(len(r[0]) for r in rows)
    for name, value in rows:
        print(f"  {name:<{width}}  {value}")


if __name__ == "__main__":
    main(sys.argv[1])
