"""python/examples/relative_error.py against glint-eval on the same logs: the printed headline
lines equal (convergence time, relative error mean and after convergence, heading error), and the
figures in summary.json equal to the last bit (measured so; the printed digits are the contract)."""
import json
import math
import os
import random
import subprocess
import sys
import tempfile
import unittest

import logtools as lt

import glint

EXAMPLE = os.environ.get("GLINT_EXAMPLE", os.path.join(os.path.dirname(__file__), "..", "..", "python", "examples",
                                                       "relative_error.py"))
GLINT_EVAL = os.path.join(lt.BIN_DIR, "glint-eval")
HEADLINES = ("  convergence time", "  relative error", "  heading error")


def synthetic_run(path, seed, damage=False):
    """Three aircraft (ids 0, 2, 5) for 20 s: truth at 50 Hz (frame yaws crossing +-pi, a 0.7 s gap of
    aircraft 5, a repeated and an out-of-order sample), estimates at 10 Hz per observer whose error
    decays (fused, uwb, reflection and an unknown source; invalid, stale, self, non-finite ones, a
    target without truth, pose.utime 0)."""
    rng = random.Random(seed)
    ids, t0 = [0, 2, 5], 1_700_000_000_000_000
    chunks, event = [], 0

    def put(channel, msg):
        nonlocal event
        chunks.append(lt.record(event, t0 + event, channel, msg.encode()))
        event += 1

    def truth_at(k, t_s):
        a = 0.3 * t_s + 2.0 * k
        return ([10 * math.cos(a) + 3 * k, 10 * math.sin(a), 1.0 + k], a + 1.5, 3.1 + 0.05 * t_s * (1 if k % 2 else -1))

    def truth_msg(utime, t_s, skip5=False, offset=0.0):
        m = glint.truth_t()
        agents = [i for i in ids if not (skip5 and i == 5)]
        m.utime, m.sender_id, m.num_agents, m.agent_id = utime, -1, len(agents), agents
        states = [truth_at(ids.index(i), t_s) for i in agents]
        m.position_m = [[x + offset for x in s[0]] for s in states]
        m.vel_mps = [[0.0, 0.0, 0.0] for _ in agents]
        m.yaw_rad, m.frame_yaw_rad = [s[1] for s in states], [s[2] for s in states]
        return m

    for step in range(0, 1000):
        t_s = step * 0.02
        utime = t0 + step * 20_000
        put("TRUTH", truth_msg(utime, t_s, skip5=8.0 < t_s < 8.7))
        if step == 300:
            put("TRUTH", truth_msg(utime, t_s, offset=5.0))      # repeated utime: the first counts
            put("TRUTH", truth_msg(utime - 30_000, t_s - 0.03))  # late: sorted in
        if step % 5 != 0:
            continue
        for obs in ids:
            m = glint.relative_poses_t()
            m.utime, m.sender_id = utime, obs
            so, fo = truth_at(ids.index(obs), t_s)[0], truth_at(ids.index(obs), t_s)[2]
            for tgt in ids + [9]:
                for source in (4, 1, 2, 7):
                    if source == 2 and rng.random() < 0.5:
                        continue
                    p = glint.relative_pose_t()
                    p.utime = 0 if rng.random() < 0.2 else utime - rng.randrange(0, 50_000)
                    p.sender_id, p.target_id, p.source = obs, tgt, source
                    p.valid, p.stale = rng.random() > 0.05, rng.random() < 0.05
                    st = truth_at(ids.index(tgt), t_s) if tgt in ids else ([0.0, 0.0, 0.0], 0.0, 0.0)
                    d = [st[0][i] - so[i] for i in range(3)]
                    c, s = math.cos(-fo), math.sin(-fo)
                    err = 3.0 * math.exp(-t_s / 2.0) + 0.1
                    p.position_m = [c * d[0] - s * d[1] + rng.gauss(0, err), s * d[0] + c * d[1] + rng.gauss(0, err),
                                    d[2] + rng.gauss(0, 0.1)]
                    if rng.random() < 0.01:
                        p.position_m[1] = float("nan")
                    p.yaw_rad = (st[2] - fo + rng.gauss(0, 0.2)) % (2 * math.pi)
                    p.covariance = [0.0] * 16
                    p.cost = p.heading_margin = p.age_s = 0.0
                    p.num_measurements, p.sources = 10, 1
                    m.poses.append(p)
            m.num_poses = len(m.poses)
            put("REL_POSE_%d" % obs if obs != 2 else "REL_POSE_02", m)
    if damage:  # a corrupt stretch, an undecodable message, a cut-off last record
        mid = len(chunks) // 2
        chunks[mid] = b"\x01\x02" + chunks[mid][2:]
        chunks[mid + 7] = lt.record(0, 0, "REL_POSE_0", chunks[mid + 7][40:60])
        chunks[-1] = chunks[-1][:-10]
    lt.write_log(path, chunks)


def run_example(log, *extra):
    return subprocess.run([sys.executable, EXAMPLE, log] + list(extra), capture_output=True, text=True)


@unittest.skipUnless(os.access(GLINT_EVAL, os.X_OK), "glint-eval not built (GLINT_BIN_DIR)")
class RelativeErrorMatchesGlintEval(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory(prefix="glint_py_eval_")

    def tearDown(self):
        self.tmp.cleanup()

    def compare(self, log, expect_convergence=None):
        out = os.path.join(self.tmp.name, os.path.basename(log) + ".eval")
        ev = lt.run_tool([GLINT_EVAL, log, "--out", out, "--no-plots", "--tolerate-corrupt"])
        self.assertEqual(ev.returncode, 0, ev.stdout + ev.stderr)
        ex = run_example(log)
        self.assertEqual(ex.returncode, 0, ex.stderr)
        eval_lines = [line for line in ev.stdout.splitlines() if line.startswith(HEADLINES)]
        ex_lines = [line for line in ex.stdout.splitlines() if line.startswith(HEADLINES)]
        self.assertEqual(len(eval_lines), 3, ev.stdout)
        self.assertEqual(ex_lines, eval_lines)
        print("\n".join([log] + ex.stdout.splitlines()[1:]))
        with open(os.path.join(out, "summary.json"), encoding="utf-8") as f:
            summary = json.load(f)
        js = run_example(log, "--json")
        self.assertEqual(js.returncode, 0, js.stderr)
        mine = json.loads(js.stdout)
        self.assertEqual(mine["primary"], summary["convergence"]["source"])
        self.assertEqual(mine["num_estimates"], summary["num_estimates"])
        self.assertEqual(mine["without_truth"], summary["estimates"]["without_truth"])
        self.assertEqual(mine["corrupt_records"], summary["corrupt_log_records"])
        self.assertEqual(mine["truncated_tail_bytes"], summary["truncated_tail_bytes"])
        for name, src in mine["sources"].items():
            theirs = summary["sources"][name]
            self.assertEqual(src["num_estimates"], theirs["num_estimates"], name)
            self.assertEqual(src["convergence_time_s"], theirs["convergence_time_s"], name)
            self.assertEqual(src["rel_mean_m"], theirs["relative_error_m"]["mean"], name)
            self.assertEqual(src["rel_after_m"], theirs["relative_error_m"]["after_convergence"], name)
            self.assertEqual(src["heading_mean_deg"], theirs["heading_error_deg"]["mean"], name)
            self.assertEqual(src["heading_after_deg"], theirs["heading_error_deg"]["after_convergence"], name)
            self.assertEqual(src["mae_after_m"], summary["mae_after_convergence_m"][name], name)
        self.assertEqual(set(mine["sources"]), set(summary["sources"]))
        if expect_convergence is not None:
            self.assertEqual(summary["convergence_time_s"] is not None, expect_convergence)
        return summary

    def test_synthetic_converging_run(self):
        log = os.path.join(self.tmp.name, "synthetic.lcmlog")
        synthetic_run(log, seed=11)
        summary = self.compare(log, expect_convergence=True)
        self.assertGreater(summary["estimates"]["without_truth"], 0)
        self.assertGreaterEqual(len(summary["sources"]), 3)

    def test_synthetic_damaged_run(self):
        log = os.path.join(self.tmp.name, "damaged.lcmlog")
        synthetic_run(log, seed=12, damage=True)
        summary = self.compare(log, expect_convergence=True)
        self.assertGreater(summary["corrupt_log_records"], 0)
        self.assertGreater(summary["truncated_tail_bytes"], 0)

    def test_recorded_datasets(self):
        for fmt, folder in (("tiers", "tiers-uwb"), ("miluv", "miluv-excerpt")):
            with self.subTest(fmt):
                replayed = lt.dataset_run(self.tmp.name, fmt, folder)
                if replayed is None:
                    self.skipTest("glint-import/glint-replay not built")
                self.compare(replayed)

    def test_more_logs_from_the_environment(self):
        # GLINT_EVAL_LOGS=a.lcmlog:b.lcmlog (e.g. runs/*/swarm.lcmlog of glint-launch) to check real swarm runs.
        logs = [p for p in os.environ.get("GLINT_EVAL_LOGS", "").split(":") if p]
        if not logs:
            self.skipTest("GLINT_EVAL_LOGS not set")
        for log in logs:
            with self.subTest(log):
                self.compare(log)


if __name__ == "__main__":
    unittest.main()
