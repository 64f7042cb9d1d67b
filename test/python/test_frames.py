"""to_dataframes: one table per channel, fixed arrays as columns, one row per element of the one
variable count (poses of relative_poses_t with their message's utime and sender_id)."""
import os
import random
import tempfile
import unittest

import logtools as lt
from glint_log import read_log, to_dataframes

try:
    import pandas  # noqa: F401
    HAVE_PANDAS = True
except ImportError:
    HAVE_PANDAS = False


@unittest.skipUnless(HAVE_PANDAS, "no pandas (apt-get install python3-pandas)")
class DataFrames(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory(prefix="glint_py_frames_")
        path = os.path.join(cls.tmp.name, "f.lcmlog")
        lt.write_log(path, lt.base_records(seed=3, n=3))
        cls.log = read_log(path)
        cls.frames = to_dataframes(cls.log)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_fixed_arrays_become_columns(self):
        odom = self.frames["ODOM_0"]
        for c in ("log_event", "log_timestamp_us", "utime", "sender_id", "vel_mps_0", "vel_mps_1", "vel_mps_2",
                  "height_m", "yaw_rate_radps"):
            self.assertIn(c, odom.columns)
        decoded = [r.msg for r in self.log["ODOM_0"] if r.msg is not None]
        self.assertEqual(len(odom), len(decoded))
        self.assertEqual(list(odom["vel_mps_0"]), [m.vel_mps[0] for m in decoded])

    def test_one_row_per_pose_with_the_message_fields(self):
        rel = self.frames["REL_POSE_1"]
        msgs = [r.msg for r in self.log["REL_POSE_1"] if r.msg is not None]
        self.assertEqual(len(rel), sum(m.num_poses for m in msgs))
        for c in ("msg_utime", "msg_sender_id", "utime", "target_id", "position_m_2", "covariance_15", "sources"):
            self.assertIn(c, rel.columns)
        first = msgs[0]
        row = rel.iloc[0]
        self.assertEqual(row["msg_utime"], first.utime)
        self.assertEqual(row["utime"], first.poses[0].utime)
        self.assertEqual(row["position_m_1"], first.poses[0].position_m[1])

    def test_parallel_arrays_and_other_types(self):
        truth = self.frames["TRUTH"]
        self.assertEqual(len(truth), 3 * sum(1 for r in self.log["TRUTH"] if r.msg is not None))
        self.assertIn("position_m_2", truth.columns)
        self.assertIn("frame_yaw_rad", truth.columns)
        self.assertEqual(len(self.frames["FORMATION"]), 2 * len(self.log["FORMATION"]))
        self.assertIn("offset_m_1", self.frames["FORMATION"].columns)
        img = self.frames["CAMERA_0"]
        self.assertIsInstance(img["data"].iloc[0], bytes)
        state = self.frames["AGENT_STATE_0"]  # two counts: list cells
        self.assertEqual(len(state), len(self.log["AGENT_STATE_0"]))
        self.assertEqual(len(state["ranges"].iloc[0]), 2)
        self.assertIn("process", self.frames["STATUS_ESTIMATOR_1"].columns)

    def test_undecodable_records_have_no_row(self):
        truth = self.frames["TRUTH"]
        ok = [r for r in self.log["TRUTH"] if r.msg is not None]
        self.assertEqual(set(truth["log_event"]), {r.event_number for r in ok if r.msg.num_agents > 0})


if __name__ == "__main__":
    unittest.main()
