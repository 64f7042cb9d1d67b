#!/usr/bin/env python3
"""relative_error.py LOG [--json]: glint-eval's headline relative-localization figures from a log.

The computation of swarm/eval.cpp and swarm/eval_main.cpp, step by step, in the same floating
point order, so the printed figures equal glint-eval's to the digits it prints (and, measured,
summary.json's to the last bit):

  - truth: every decodable TRUTH message (agent_id -> position, yaw, frame_yaw), sorted by utime
    (stable; a repeated utime keeps the first), non-finite entries dropped, angles unwrapped
    along each agent's track, linear interpolation, none across a gap > 0.5 s or outside it;
  - estimates: every decodable REL_POSE_<observer> message's poses that are valid, not stale,
    finite and not the observer itself, at pose.utime (msg.utime when pose.utime <= 0);
  - error (Eq. 33): |Rz(fy_obs) p_hat - (p_tgt - p_obs)| against truth at the estimate's time;
    heading error |wrap(yaw_hat - (fy_tgt - fy_obs))| in degrees;
  - per source: 0.1 s bins (pairs averaged first, then the pairs), a trailing 2 s moving average,
    convergence = the earliest bin time after which that average stays below 0.75 m; means of the
    bins over the run and from convergence on; per-axis MAE in the observer frame from the bin
    of convergence on (summary.json mae_after_convergence_m);
  - the headline source: fused if present, else uwb, else the one with the most estimates.

glint-eval's --swarm-key/--permissions (counting only verified messages) are not reproduced:
this reads every record, as glint-eval does without them.
"""
import argparse
import json
import math
import os
import re
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from glint_log import read_log  # noqa: E402

K_PI = 3.14159265358979323846
RAD_TO_DEG = 180.0 / K_PI
BIN_S, WINDOW_S, THRESHOLD_M = 0.1, 2.0, 0.75
MAX_GAP_US = 500000  # llround(0.5 s * 1e6)
SOURCE_NAMES = {1: "uwb", 2: "reflection", 3: "marker_baseline", 4: "fused"}


def llround(x):
    """C's llround: halves away from zero (Python's round() goes to even)."""
    a = abs(x)
    r = math.floor(a)
    if a - r >= 0.5:
        r += 1
    return int(-r if x < 0 else r)


def c_round(x):
    return float(llround(x))


def wrap_angle(a):
    if not math.isfinite(a):
        return a
    a = math.fmod(a + K_PI, 2.0 * K_PI)
    if a <= 0.0:
        a += 2.0 * K_PI
    return a - K_PI


def rot_z(yaw, v):
    c, s = math.cos(yaw), math.sin(yaw)
    return (c * v[0] - s * v[1], s * v[0] + c * v[1], v[2])


def norm3(v):
    # Eigen's squaredNorm of a Vector3d with SSE2: the first two elements as one packet, then the third.
    return math.sqrt((v[0] * v[0] + v[1] * v[1]) + v[2] * v[2])


class TruthTrack:
    def __init__(self, samples):
        samples = sorted(samples, key=lambda s: s[0])  # stable, as std::stable_sort
        kept, last = [], None
        for s in samples:
            if s[0] != last:
                kept.append(s)
                last = s[0]
        self.first_utime = kept[0][0] if kept else 0
        self.tracks = {}
        for utime, agents in kept:
            for aid in sorted(agents):
                pos, yaw, fyaw = agents[aid]
                if not (all(math.isfinite(x) for x in pos) and math.isfinite(yaw) and math.isfinite(fyaw)):
                    continue
                t = self.tracks.setdefault(aid, ([], []))
                if t[1]:
                    _, pyaw, pfyaw = t[1][-1]
                    yaw = pyaw + wrap_angle(yaw - pyaw)
                    fyaw = pfyaw + wrap_angle(fyaw - pfyaw)
                t[0].append(utime)
                t[1].append((pos, yaw, fyaw))

    def at(self, aid, utime):
        import bisect
        t = self.tracks.get(aid)
        if t is None:
            return None
        times, truth = t
        k1 = bisect.bisect_left(times, utime)
        if k1 == len(times):
            return None
        if times[k1] == utime:
            return truth[k1]
        if k1 == 0:
            return None
        k0 = k1 - 1
        gap = times[k1] - times[k0]
        if gap > MAX_GAP_US:
            return None
        alpha = float(utime - times[k0]) / float(gap)
        (pa, ya, fa), (pb, yb, fb) = truth[k0], truth[k1]
        pos = tuple(pa[i] + alpha * (pb[i] - pa[i]) for i in range(3))
        return pos, ya + alpha * (yb - ya), fa + alpha * (fb - fa)


def read_inputs(path):
    log = read_log(path, channels=r"TRUTH|REL_POSE_[0-9]+")
    samples, estimates = [], []
    for rec in log.records:
        m = rec.msg
        if m is None:
            continue
        if rec.channel == "TRUTH":
            agents = {}
            for k in range(m.num_agents):
                agents[m.agent_id[k]] = (tuple(m.position_m[k]), m.yaw_rad[k], m.frame_yaw_rad[k])
            samples.append((m.utime, agents))
            continue
        digits = rec.channel[len("REL_POSE_"):]
        if len(digits) > 9:  # relPoseObserver: at most 9 digits
            continue
        observer = int(digits)
        for p in m.poses:
            if not p.valid or p.stale:
                continue
            if not (all(math.isfinite(x) for x in p.position_m) and math.isfinite(p.yaw_rad)):
                continue
            if p.target_id == observer:
                continue
            utime = p.utime if p.utime > 0 else m.utime
            estimates.append((utime, observer, p.target_id, SOURCE_NAMES.get(p.source, "other"),
                              tuple(p.position_m), p.yaw_rad))
    return log, samples, estimates


def estimate_error(est, truth, t0):
    utime, obs, tgt, source, p_hat, yaw_hat = est
    ti, tj = truth.at(obs, utime), truth.at(tgt, utime)
    if ti is None or tj is None:
        return None
    d_world = tuple(tj[0][i] - ti[0][i] for i in range(3))
    rw = rot_z(ti[2], p_hat)
    err_world = tuple(rw[i] - d_world[i] for i in range(3))
    true_local = rot_z(-ti[2], d_world)
    err_local = tuple(p_hat[i] - true_local[i] for i in range(3))
    heading = abs(wrap_angle(yaw_hat - (tj[2] - ti[2]))) * RAD_TO_DEG
    return {"t_s": float(utime - t0) / 1e6, "pair": (obs, tgt), "source": source, "err_m": norm3(err_world),
            "err_local_m": err_local, "heading_deg": heading}


def bin_by_time(errors):
    bins = {}
    for e in errors:
        if not (math.isfinite(e["t_s"]) and math.isfinite(e["err_m"])):
            continue
        acc = bins.setdefault(llround(e["t_s"] / BIN_S), {}).setdefault(e["pair"], [0.0, 0.0, 0])
        acc[0] += e["err_m"]
        acc[1] += e["heading_deg"]
        acc[2] += 1
    out = []
    for key in sorted(bins):
        err = heading = 0.0
        pairs = bins[key]
        for pair in sorted(pairs):
            a = pairs[pair]
            err += a[0] / a[2]
            heading += a[1] / a[2]
        t_s = c_round(float(key) * BIN_S * 1e9) * 1e-9
        out.append((t_s, err / len(pairs), heading / len(pairs)))
    return out


def moving_average(t, v, window):
    prefix = [0.0]
    for x in v:
        prefix.append(prefix[-1] + x)
    out, lo = [], 0
    eps = 1e-9 * max(1.0, abs(window))
    for k in range(len(t)):
        while lo < k and t[lo] <= t[k] - window + eps:
            lo += 1
        out.append((prefix[k + 1] - prefix[lo]) / float(k + 1 - lo))
    return out


def convergence_time(t, v, threshold):
    k = len(t)
    while k > 0 and v[k - 1] < threshold:
        k -= 1
    return None if k == len(t) else t[k]


def mean_from(t, v, from_s=None):
    total, n = 0.0, 0
    for tk, vk in zip(t, v):
        if from_s is not None and tk < from_s:
            continue
        if not math.isfinite(vk):
            continue
        total += vk
        n += 1
    return total / n if n else None


def report_source(errors):
    bins = bin_by_time(errors)
    t = [b[0] for b in bins]
    err = [b[1] for b in bins]
    heading = [b[2] for b in bins]
    conv = convergence_time(t, moving_average(t, err, WINDOW_S), THRESHOLD_M)
    r = {"num_estimates": len(errors), "convergence_time_s": conv,
         "rel_mean_m": mean_from(t, err), "heading_mean_deg": mean_from(t, heading),
         "rel_after_m": None, "heading_after_deg": None, "mae_after_m": None}
    if conv is not None:
        r["rel_after_m"] = mean_from(t, err, conv)
        r["heading_after_deg"] = mean_from(t, heading, conv)
        total, n = [0.0, 0.0, 0.0], 0
        for e in errors:
            if float(llround(e["t_s"] / BIN_S)) * BIN_S >= conv - 1e-9:
                total = [total[i] + abs(e["err_local_m"][i]) for i in range(3)]
                n += 1
        if n:
            r["mae_after_m"] = [x / float(n) for x in total]
    return r


def evaluate(path):
    log, samples, estimates = read_inputs(path)
    if not samples:
        return log, None
    truth = TruthTrack(samples)
    t0 = truth.first_utime
    by_source, without_truth = {}, 0
    for est in estimates:
        e = estimate_error(est, truth, t0)
        if e is None:
            without_truth += 1
            continue
        by_source.setdefault(e["source"], []).append(e)
    sources = {name: report_source(errs) for name, errs in by_source.items()}
    if "fused" in sources:
        primary = "fused"
    elif "uwb" in sources:
        primary = "uwb"
    else:  # the most estimates; ties to the first in glint-eval's Source order
        order = ["other", "uwb", "reflection", "marker_baseline", "fused"]
        primary = max(sorted(sources, key=order.index), key=lambda s: sources[s]["num_estimates"], default=None)
    return log, {"primary": primary, "sources": sources, "without_truth": without_truth,
                 "evaluated": sum(len(v) for v in by_source.values())}


def show(v, unit, decimals=3):
    return "-" if v is None or not math.isfinite(v) else "%.*f %s" % (decimals, v, unit)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("log")
    ap.add_argument("--json", action="store_true", help="all figures at full precision, as JSON")
    args = ap.parse_args()
    try:
        log, result = evaluate(args.log)
    except OSError as e:
        print("relative_error.py: %s" % e, file=sys.stderr)
        return 1
    if result is None:
        print("relative_error.py: %s holds no decodable TRUTH message" % args.log, file=sys.stderr)
        return 1
    head = result["sources"].get(result["primary"], {})
    if args.json:
        json.dump({"primary": result["primary"], "num_estimates": result["evaluated"],
                   "without_truth": result["without_truth"], "sources": result["sources"],
                   "corrupt_records": log.corrupt_records, "truncated_tail_bytes": log.truncated_tail_bytes,
                   "decode_errors": log.decode_errors}, sys.stdout, indent=2)
        print()
        return 0
    print("relative_error.py: %d estimates (%s)" % (result["evaluated"], result["primary"] or "no estimates"))
    print("  convergence time   %s" % show(head.get("convergence_time_s"), "s", 1))
    print("  relative error     mean %s, after convergence %s" % (show(head.get("rel_mean_m"), "m"),
                                                                 show(head.get("rel_after_m"), "m")))
    print("  heading error      mean %s, after convergence %s" % (show(head.get("heading_mean_deg"), "deg", 1),
                                                                 show(head.get("heading_after_deg"), "deg", 1)))
    mae = head.get("mae_after_m")
    print("  mae after conv.    %s" % ("-" if mae is None else "[%s] m" % ", ".join("%.3f" % x for x in mae)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
