"""python/glint_log's reader against the C++ reader (log_dump: runtime::LogReader, parseTrailer,
lcmtypes::decodeChecked): the same records, counts and decoded values on crafted, damaged, cut-off
and fuzzed logs, and on a real dataset run (glint-import -> glint-replay)."""
import os
import random
import struct
import tempfile
import unittest

import logtools as lt
from glint_log import read_log


@unittest.skipUnless(lt.LOG_DUMP and os.access(lt.LOG_DUMP, os.X_OK), "log_dump not built (GLINT_LOG_DUMP)")
class ReaderMatchesCpp(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory(prefix="glint_py_reader_")
        self.n = 0

    def tearDown(self):
        self.tmp.cleanup()

    def check(self, blob):
        self.n += 1
        path = os.path.join(self.tmp.name, "log%d.lcmlog" % self.n)
        with open(path, "wb") as f:
            f.write(blob)
        return lt.compare(self, path)

    def test_intact_log_every_type_and_bad_messages(self):
        log = self.check(b"".join(lt.base_records()))
        self.assertEqual(log.corrupt_records, 0)
        self.assertEqual(log.truncated_tail_bytes, 0)
        self.assertGreater(sum(log.decode_errors.values()), 10)  # the bad messages, refused alike
        self.assertEqual({r.scheme for r in log.records if r.signer}, {"hmac", "ed25519"})
        for t in ("truth_t", "formation_t", "odometry_t", "uwb_range_t", "agent_state_t", "relative_poses_t",
                  "pose_summary_t", "velocity_cmd_t", "status_t", "blob_observation_t", "image_t", "dataset_info_t"):
            self.assertTrue(any(r.type_name == t and r.msg is not None for r in log.records), t)

    def test_damaged_headers(self):
        recs = lt.base_records(n=2, bad=False)
        good = recs[0]
        cases = {
            "garbage between records": recs[:3] + [b"\x00garbage\xff" * 5] + recs[3:],
            "wrong sync": recs[:2] + [b"\xed\xa1\xda\x02" + good[4:]] + recs[2:],
            "channel length 0": recs[:2] + [lt.record(99, 1, "ODOM_0", b"x" * 20, channel_length=0)] + recs[2:],
            "channel length 257": recs[:2] + [lt.record(99, 1, "A" * 257, b"")] + recs[2:],
            "channel length 256": recs[:2] + [lt.record(99, 1, "A" * 256, b"")] + recs[2:],
            "channel length negative": recs[:2] + [lt.record(99, 1, "ODOM_0", b"", channel_length=-1)] + recs[2:],
            "data length over 64 MiB": recs[:2] + [lt.record(99, 1, "ODOM_0", b"", data_length=(64 << 20) + 1)]
            + recs[2:],
            "data length negative": recs[:2] + [lt.record(99, 1, "ODOM_0", b"", data_length=-5)] + recs[2:],
            "non-printable channel": recs[:2] + [lt.record(99, 1, "ODOM 0", b"xx"), lt.record(99, 1, "O\x7f", b""),
                                                 lt.record(99, 1, b"\xc3\xa9", b""), lt.record(9, 1, "A\x00", b"")]
            + recs[2:],
            "runs past the end, more records after": recs[:2] + [lt.record(99, 1, "ODOM_0", b"", data_length=1 << 20)]
            + recs[2:],
            "sync inside a payload": recs[:2] + [lt.record(99, 1, "ODOM_0", b"ab" + lt.SYNC + b"cd" * 20)] + recs[2:],
        }
        for name, chunks in cases.items():
            with self.subTest(name):
                log = self.check(b"".join(chunks))
                if name not in ("channel length 256", "sync inside a payload"):
                    self.assertGreater(log.corrupt_records, 0, name)

    def test_every_cut_of_the_last_records(self):
        recs = lt.base_records(n=1, bad=False)
        blob = b"".join(recs)
        start = len(blob) - len(recs[-1]) - len(recs[-2]) - 3
        for cut in range(start, len(blob) + 1):
            with self.subTest(cut=cut):
                log = self.check(blob[:cut])
                self.assertEqual(log.corrupt_records, 0)

    def test_tails_and_tiny_files(self):
        blob = b"".join(lt.base_records(n=1, bad=False))
        for tail in (b"", b"\xed", b"\xed\xa1", b"\xed\xa1\xda", lt.SYNC, lt.SYNC + b"\x00" * 10, b"\x00",
                     b"junk", b"\xed\xa1\xdb", lt.SYNC + b"\x00" * 23 + b"x" * 20):
            with self.subTest(tail=tail):
                self.check(blob + tail)
        for whole in (b"", b"\xed", lt.SYNC, b"\x00" * 27, b"\x00" * 28, b"\x00" * 1000, lt.SYNC * 20,
                      lt.record(0, 0, "ODOM_0", b"", data_length=100)):
            with self.subTest(whole=whole[:8]):
                self.check(whole)

    def test_fuzzed_logs(self):
        rng = random.Random(20240601)
        blob = b"".join(lt.base_records(n=2))
        for k in range(300):
            damaged = blob
            for _ in range(rng.randint(1, 3)):
                damaged = lt.mutate(damaged, rng) or b"\x00"
            with self.subTest(k=k):
                self.check(damaged)

    def test_dataset_run_and_damaged_copies(self):
        replayed = lt.dataset_run(self.tmp.name, "tiers", "tiers-uwb")
        if replayed is None:
            self.skipTest("glint-import/glint-replay not built (GLINT_BIN_DIR)")
        log = lt.compare(self, replayed)
        self.assertGreater(len(log["TRUTH"]), 100)
        self.assertTrue(any(k.startswith("REL_POSE_") for k in log.messages))
        with open(replayed, "rb") as f:
            blob = f.read()
        rng = random.Random(7)
        for k in range(12):
            with self.subTest(k=k):
                self.check(lt.mutate(lt.mutate(blob, rng), rng))
        self.check(blob[:len(blob) - 1000])  # a logger stopped mid-write
        bad = bytearray(blob)
        struct.pack_into(">I", bad, len(blob) // 2 - len(blob) // 2 % 4, 0xDEADBEEF)
        self.check(bytes(bad))

    def test_channels_filter_counts_everything(self):
        path = os.path.join(self.tmp.name, "f.lcmlog")
        lt.write_log(path, lt.base_records())
        full, only = read_log(path), read_log(path, channels=r"TRUTH|ODOM_[0-9]+")
        self.assertEqual(full.messages, only.messages)
        self.assertEqual({r.channel for r in only.records} - {"TRUTH", "ODOM_0", "ODOM_1"}, set())
        self.assertEqual(len(only["TRUTH"]), len(full["TRUTH"]))


if __name__ == "__main__":
    unittest.main()
