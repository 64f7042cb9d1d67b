#!/usr/bin/env python3
"""Plots of one evaluated run, like paper 001's Figs. 3-5.

    plot_run.py DIR

Reads what glint-eval wrote into DIR (summary.json, trajectories.csv, relative_error.csv,
errors_over_time.csv, formation_error.csv) and writes into DIR:
  trajectories.png      truth trajectories from above (x-y, world frame W), start o, end x, the
                        target shape (best-fitting yaw about the leader) at the end   (Fig. 3)
  relative_error.png    relative position error (Eq. 33) per pair, their mean and its 2 s moving
                        average, and the relative heading error                       (Fig. 4)
  formation_error.png   formation error (Eq. 34) per follower and the mean             (Fig. 5)
  errors_over_time.png  the three means stacked
The convergence time is marked on every time plot. Exit code 3: matplotlib/numpy missing.
"""
import csv
import json
import os
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
except ImportError as exc:  # glint-eval checks first; this is for direct use
    print(f"plot_run.py: {exc}: apt-get install python3-matplotlib python3-numpy", file=sys.stderr)
    sys.exit(3)


def read_csv(path):
    """Rows of a CSV as dicts; [] if the file is missing."""
    if not os.path.exists(path):
        return []
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def col(rows, key):
    """A float column; empty cells become NaN."""
    return np.array([float(r[key]) if r.get(key, "") != "" else np.nan for r in rows], dtype=float)


def plot_finite(ax, t, y, *args, **kwargs):
    """Plots y(t) over its finite samples only, so gaps in a series do not break its line."""
    t, y = np.asarray(t, dtype=float), np.asarray(y, dtype=float)
    ok = np.isfinite(t) & np.isfinite(y)
    return ax.plot(t[ok], y[ok], *args, **kwargs)


def mark_convergence(ax, t_conv, threshold=None):
    if t_conv is not None:
        ax.axvline(t_conv, color="tab:green", linestyle="--", linewidth=1.2, label=f"convergence {t_conv:.1f} s")
    if threshold is not None:
        ax.axhline(threshold, color="grey", linestyle=":", linewidth=1.0, label=f"threshold {threshold:g} m")


def title_of(summary):
    return f"{summary.get('scenario', 'run')} ({summary.get('agents', '?')} agents)"


def plot_trajectories(out_dir, summary, traj):
    fig, ax = plt.subplots(figsize=(6.5, 6.0))
    if traj:
        ids = np.array([int(r["id"]) for r in traj])
        x, y = col(traj, "x"), col(traj, "y")
        leader = (summary.get("formation") or {}).get("leader_id")
        for k, agent in enumerate(sorted(set(ids))):
            sel = ids == agent
            color = f"C{k % 10}"
            label = f"UAV {agent}" + (" (leader)" if agent == leader else "")
            ax.plot(x[sel], y[sel], color=color, linewidth=1.2, label=label)
            ax.plot(x[sel][0], y[sel][0], "o", color=color, markersize=7, markerfacecolor="none")
            ax.plot(x[sel][-1], y[sel][-1], "x", color=color, markersize=8, markeredgewidth=2)
    targets = (summary.get("formation") or {}).get("final_targets_world_m") or {}
    if targets:
        pts = np.array([targets[k] for k in sorted(targets, key=int)], dtype=float)
        ax.plot(pts[:, 0], pts[:, 1], "s", color="black", markersize=11, markerfacecolor="none",
                markeredgewidth=1.0, label="target shape (end)")
    ax.plot([], [], "o", color="grey", markerfacecolor="none", label="start")
    ax.plot([], [], "x", color="grey", markeredgewidth=2, label="end")
    ax.set_xlabel("x [m] (world)")
    ax.set_ylabel("y [m] (world)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    ax.set_title(f"Trajectories from above: {title_of(summary)}")
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "trajectories.png"), dpi=120)
    plt.close(fig)


def plot_relative(out_dir, summary, rel, over_time, t_conv, threshold):
    source = (summary.get("convergence") or {}).get("source")
    rows = [r for r in rel if r["source"] == source] if source else []
    fig, (ax_p, ax_h) = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True)
    if rows:
        t = col(rows, "t_s")
        err, head = col(rows, "err_norm_m"), col(rows, "heading_err_deg")
        pairs = np.array([(int(r["observer"]), int(r["target"])) for r in rows])
        for obs, tgt in sorted(set(map(tuple, pairs))):
            sel = (pairs[:, 0] == obs) & (pairs[:, 1] == tgt)
            ax_p.plot(t[sel], err[sel], color="grey", linewidth=0.5, alpha=0.45)
            ax_h.plot(t[sel], head[sel], color="grey", linewidth=0.5, alpha=0.45)
        ax_p.plot([], [], color="grey", linewidth=0.5, label="per pair")
    if over_time:
        t = col(over_time, "t_s")
        plot_finite(ax_p, t, col(over_time, "rel_err_mean_m"), color="tab:blue", linewidth=1.2, label="mean over pairs")
        plot_finite(ax_p, t, col(over_time, "rel_err_ma2s_m"), color="tab:red", linewidth=1.6, label="2 s moving average")
        plot_finite(ax_h, t, col(over_time, "heading_err_mean_deg"), color="tab:blue", linewidth=1.2, label="mean over pairs")
    mark_convergence(ax_p, t_conv, threshold)
    mark_convergence(ax_h, t_conv)
    ax_p.set_ylabel("relative position error [m]")
    ax_h.set_ylabel("relative heading error [deg]")
    ax_h.set_xlabel("time [s]")
    for ax in (ax_p, ax_h):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8, loc="upper right")
        ax.set_ylim(bottom=0)
    ax_p.set_title(f"Relative pose error (Eq. 33), source {source or '-'}: {title_of(summary)}")
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "relative_error.png"), dpi=120)
    plt.close(fig)


def plot_formation(out_dir, summary, form, over_time, t_conv):
    fig, ax = plt.subplots(figsize=(9, 4.5))
    if form:
        t, err = col(form, "t_s"), col(form, "err_m")
        ids = np.array([int(r["id"]) for r in form])
        for k, agent in enumerate(sorted(set(ids))):
            sel = ids == agent
            ax.plot(t[sel], err[sel], color=f"C{(k + 1) % 10}", linewidth=1.0, label=f"UAV {agent}")
    if over_time:
        plot_finite(ax, col(over_time, "t_s"), col(over_time, "formation_err_m"), color="black", linewidth=1.6,
                label="mean over followers")
    mark_convergence(ax, t_conv)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("formation error [m]")
    ax.set_ylim(bottom=0)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="upper right")
    ax.set_title(f"Formation control error (Eq. 34): {title_of(summary)}")
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "formation_error.png"), dpi=120)
    plt.close(fig)


def plot_overview(out_dir, summary, over_time, t_conv, threshold):
    fig, axes = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
    if over_time:
        t = col(over_time, "t_s")
        plot_finite(axes[0], t, col(over_time, "rel_err_mean_m"), color="tab:blue", linewidth=1.0, label="mean")
        plot_finite(axes[0], t, col(over_time, "rel_err_ma2s_m"), color="tab:red", linewidth=1.6, label="2 s moving average")
        plot_finite(axes[1], t, col(over_time, "heading_err_mean_deg"), color="tab:blue", linewidth=1.0, label="mean")
        plot_finite(axes[2], t, col(over_time, "formation_err_m"), color="black", linewidth=1.2, label="mean")
    mark_convergence(axes[0], t_conv, threshold)
    mark_convergence(axes[1], t_conv)
    mark_convergence(axes[2], t_conv)
    for ax, label in zip(axes, ["relative error [m]", "heading error [deg]", "formation error [m]"]):
        ax.set_ylabel(label)
        ax.set_ylim(bottom=0)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8, loc="upper right")
    axes[2].set_xlabel("time [s]")
    axes[0].set_title(f"Errors over time: {title_of(summary)}")
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "errors_over_time.png"), dpi=120)
    plt.close(fig)


def main(argv):
    if len(argv) != 2 or argv[1] in ("-h", "--help"):
        print(__doc__, file=sys.stderr)
        return 2
    out_dir = argv[1]
    with open(os.path.join(out_dir, "summary.json")) as f:
        summary = json.load(f)
    t_conv = summary.get("convergence_time_s")
    threshold = (summary.get("convergence") or {}).get("threshold_m")
    traj = read_csv(os.path.join(out_dir, "trajectories.csv"))
    rel = read_csv(os.path.join(out_dir, "relative_error.csv"))
    over_time = read_csv(os.path.join(out_dir, "errors_over_time.csv"))
    form = read_csv(os.path.join(out_dir, "formation_error.csv"))
    plot_trajectories(out_dir, summary, traj)
    plot_relative(out_dir, summary, rel, over_time, t_conv, threshold)
    plot_formation(out_dir, summary, form, over_time, t_conv)
    plot_overview(out_dir, summary, over_time, t_conv, threshold)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
