"""Helpers of the Python log tests: writing records, crafting messages, mutating logs, and the
C++ side (log_dump) to compare with."""
import json
import math
import os
import random
import struct
import subprocess

from glint_log import layout, read_log

import glint

SYNC = b"\xed\xa1\xda\x01"
LOG_DUMP = os.environ.get("GLINT_LOG_DUMP", "")
BIN_DIR = os.environ.get("GLINT_BIN_DIR", "")
TEST_DATA = os.environ.get("GLINT_TEST_DATA", os.path.join(os.path.dirname(__file__), "..", "data"))


def record(event, timestamp_us, channel, data, sync=SYNC, channel_length=None, data_length=None):
    channel = channel.encode() if isinstance(channel, str) else channel
    cl = len(channel) if channel_length is None else channel_length
    dl = len(data) if data_length is None else data_length
    return sync + struct.pack(">qqII", event, timestamp_us, cl & 0xFFFFFFFF, dl & 0xFFFFFFFF) + channel + data


def write_log(path, chunks):
    with open(path, "wb") as f:
        for c in chunks:
            f.write(c)


def sign(data, scheme, tag, counter, rng):
    magic, auth = (b"GLS1", 32) if scheme == "hmac" else (b"GLE1", 64)
    tag = tag.encode()
    return data + magic + tag + bytes([len(tag)]) + struct.pack(">Q", counter) + bytes(rng.randrange(256) for _ in range(auth))


def _pose(obs, target, utime, rng):
    p = glint.relative_pose_t()
    p.utime, p.sender_id, p.target_id, p.source = utime, obs, target, rng.choice([1, 2, 4])
    p.valid, p.stale = True, rng.random() < 0.1
    p.position_m = [rng.uniform(-20, 20) for _ in range(3)]
    p.yaw_rad = rng.uniform(0, 6.28)
    p.covariance = [rng.uniform(0, 1) for _ in range(16)]
    p.cost, p.heading_margin, p.num_measurements, p.age_s, p.sources = 1.5, 0.25, 12, 0.1, 5
    return p


def sample_messages(rng, n=3):
    """[(channel, encoded message)] of every message type, n of each (valid encodings)."""
    out = []
    for k in range(n):
        t = 1_000_000 + 100_000 * k
        m = glint.truth_t()
        m.utime, m.sender_id, m.num_agents = t, -1, 3
        m.agent_id = [0, 1, 2]
        m.position_m = [[rng.uniform(-50, 50) for _ in range(3)] for _ in range(3)]
        m.vel_mps = [[rng.uniform(-5, 5) for _ in range(3)] for _ in range(3)]
        m.yaw_rad = [rng.uniform(-3, 3) for _ in range(3)]
        m.frame_yaw_rad = [float("nan") if k == 1 else 0.5, -1.0, 3.1]
        out.append(("TRUTH", m.encode()))
        m = glint.formation_t()
        m.utime, m.sender_id, m.leader_id, m.num_agents = t, -1, 0, 2
        m.agent_id, m.offset_m = [0, 1], [[0.0, 0.0, 0.0], [2.0, -1.0, 0.5]]
        out.append(("FORMATION", m.encode()))
        for i in range(2):
            m = glint.odometry_t()
            m.utime, m.sender_id, m.vel_mps = t, i, [0.1 * k, -0.2, float("inf") if k == 2 else 0.0]
            m.height_m, m.roll_rad, m.pitch_rad, m.yaw_rad, m.yaw_rate_radps = 1.5, 0.01, -0.02, 0.3, 0.05
            out.append(("ODOM_%d" % i, m.encode()))
            r = glint.uwb_range_t()
            r.utime, r.sender_id, r.initiator_id, r.responder_id, r.range_m = t, -1, i, 1 - i, rng.uniform(1, 30)
            r.initiator_tag, r.responder_tag = 0, 1
            out.append(("UWB_RANGE", r.encode()))
            a = glint.agent_state_t()
            a.utime, a.sender_id, a.vel_mps, a.height_m, a.yaw_rad, a.yaw_rate_radps = t, i, [1.0, 2.0, 3.0], 1.0, 0.1, 0.0
            cr = glint.carried_range_t()
            cr.age_us, cr.initiator_id, cr.responder_id = 1000 * k, i, 1 - i
            cr.range_mm, cr.initiator_tag, cr.responder_tag = int(r.range_m * 1000), 0, 1
            a.num_ranges, a.ranges = 2, [cr, cr]
            a.num_tags, a.tag_id, a.tag_offset_m = 2, [3, 4], [[0.1, 0.0, 0.0], [-0.1, 0.0, 0.0]]
            out.append(("AGENT_STATE_%d" % i, a.encode()))
            rp = glint.relative_poses_t()
            rp.utime, rp.sender_id = t, i
            rp.poses = [_pose(i, j, t - 5000, rng) for j in range(k + 1)]
            rp.num_poses = len(rp.poses)
            out.append(("REL_POSE_%d" % i, rp.encode()))
            ps = glint.pose_summary_t()
            ps.utime, ps.sender_id, ps.num_neighbours = t, i, k + 2
            ps.num_poses = k + 1
            ps.target_id = [j + 2 for j in range(ps.num_poses)]
            ps.flags = [(1 | (2 if j % 2 else 0)) if j != 1 else 0 for j in range(ps.num_poses)]
            ps.sources = [5, 1, -128][:ps.num_poses]
            ps.position_cm = [[rng.randint(-32768, 32767) for _ in range(3)] for _ in range(ps.num_poses)]
            ps.yaw_mrad = [rng.randint(-3142, 3142) for _ in range(ps.num_poses)]
            ps.sigma_code = [bytes([0, 255, rng.randrange(256), 16 * j]) for j in range(ps.num_poses)]
            ps.xy_correlation_pct = [-100, 37, 100][:ps.num_poses]
            out.append(("POSE_SUMMARY_%d" % i, ps.encode()))
            c = glint.velocity_cmd_t()
            c.utime, c.sender_id, c.target_id, c.mode, c.vel_mps, c.yaw_rate_radps = t, i, i, k % 2, [0.5, -0.5, 0.0], 0.1
            out.append(("CMD_VEL_%d" % i, c.encode()))
        s = glint.status_t()
        s.utime, s.sender_id, s.process, s.state, s.uptime_s = t, 1, "glint-estimator", 1, 12.5
        s.last_message_utime, s.messages_received, s.messages_published = t, 100, 50
        s.decode_errors, s.rejected_inputs, s.dropped, s.receive_rate_hz, s.publish_rate_hz = 0, 1, 2, 10.0, 5.0
        s.detail = "ok %d" % k
        if k % 2:  # the traffic table rides every fifth heartbeat
            s.traffic_period_s, s.num_channels = 5.0, 2
            s.channel, s.channel_bus, s.channel_bytes = ["REL_POSE_1", "POSE_SUMMARY_1"], [1, 0], [85000, 900 + k]
        out.append(("STATUS_ESTIMATOR_1", s.encode()))
        b = glint.blob_observation_t()
        b.utime, b.sender_id, b.camera_id, b.image_height_px, b.image_width_px, b.threshold = t, 0, 0, 480, 640, 200
        b.height_m, b.roll_rad, b.pitch_rad = 1.2, 0.0, 0.1
        blobs = []
        for q in range(k):
            bl = glint.blob_t()
            bl.row_px, bl.col_px, bl.area_px = 10.5 + q, 20.25, 30
            bl.box_row_px, bl.box_col_px, bl.box_height_px, bl.box_width_px = 5, 6, 7, 8
            bl.blob_class, bl.transmitter_id, bl.extent_v_px, bl.extent_h_px = 1, q, 0.0, 2.5
            blobs.append(bl)
        b.num_blobs, b.blobs = len(blobs), blobs
        out.append(("BLOBS_0", b.encode()))
        im = glint.image_t()
        im.utime, im.sender_id, im.camera_id, im.width_px, im.height_px, im.row_stride_bytes = t, 0, 0, 4, 2, 4
        im.pixel_format, im.data = 0, bytes(rng.randrange(256) for _ in range(8))
        im.size_bytes = len(im.data)
        out.append(("CAMERA_0" if k % 2 else "IMAGE_0", im.encode()))
    d = glint.dataset_info_t()
    d.utime, d.sender_id, d.format, d.source, d.odometry_kind = 1_000_000, -1, "tiers", "/data/x", 0
    d.odometry, d.odometry_noise_mps, d.height_kind, d.height, d.note = "wheel", 0.0, 1, "unobserved", "note"
    out.append(("DATASET", d.encode()))
    return out


def bad_messages(rng):
    """[(channel, bytes)] that the checked decoders must refuse, or accept, alike."""
    out = []
    o = glint.odometry_t()
    o.vel_mps = [0.0, 0.0, 0.0]
    odo = o.encode()
    out.append(("ODOM_0", bytes([odo[0] ^ 1]) + odo[1:]))          # wrong fingerprint
    out.append(("ODOM_0", odo[:-3]))                                 # truncated
    out.append(("ODOM_0", odo + b"extra bytes are allowed"))        # decodes
    out.append(("ODOM_0", b""))                                      # empty
    truth_fp = glint.truth_t._get_packed_fingerprint()
    out.append(("TRUTH", truth_fp + struct.pack(">qii", 1, -1, 5) + struct.pack(">2i", 0, 1) + bytes(64)))  # inflated
    out.append(("TRUTH", truth_fp + struct.pack(">qii", 1, -1, -1)))                                        # negative
    n = 1025  # over the maximum, every byte present
    out.append(("TRUTH", truth_fp + struct.pack(">qii", 1, -1, n) + bytes(n * (4 + 24 + 24 + 8 + 8))))
    out.append(("TRUTH", truth_fp + struct.pack(">qii", 1, -1, 1 << 30) + bytes(16)))   # huge, few bytes
    ps_fp = glint.pose_summary_t._get_packed_fingerprint()
    # utime, sender_id, num_neighbours, num_poses: 65 poses is over the maximum of 64, bytes present.
    out.append(("POSE_SUMMARY_1", ps_fp + struct.pack(">qihi", 1, 1, 65, 65) + bytes(65 * 17)))
    out.append(("POSE_SUMMARY_1", ps_fp + struct.pack(">qihi", 1, 1, 2, 2) + bytes(20)))  # second pose cut
    out.append(("POSE_SUMMARY_1", ps_fp + struct.pack(">qihi", 1, 1, 0, -1)))              # negative count
    rp_fp = glint.relative_poses_t._get_packed_fingerprint()
    out.append(("REL_POSE_1", rp_fp + struct.pack(">qii", 1, 1, 2) + bytes(120)))       # second pose cut
    s = glint.status_t()
    s.process, s.detail = "glint-x", "d"
    st = bytearray(s.encode())
    nul = st.index(b"glint-x") + len("glint-x")
    bad = bytearray(st)
    bad[nul] = ord("y")
    out.append(("STATUS_X", bytes(bad)))                             # string without its NUL
    s.process = "p" * 300
    out.append(("STATUS_X", s.encode()))                             # string over its maximum
    s.process = "p" * 255
    out.append(("STATUS_X", s.encode()))                             # at the maximum (256 with the NUL)
    raw = bytearray(st)
    raw[st.index(b"glint-x"):nul] = b"g\xff\xfe-\xc3xx"  # as long as "glint-x"
    out.append(("STATUS_Y", bytes(raw)))                             # not UTF-8: raw bytes kept
    zero = bytearray(st)
    struct.pack_into(">i", zero, st.index(b"glint-x") - 4, 0)
    out.append(("STATUS_X", bytes(zero)))                            # length 0
    signed = sign(odo, "hmac", "glint-sim", 7, rng)
    out.append(("ODOM_1", signed))
    out.append(("ODOM_1", signed[:-5]))                              # a cut trailer: not stripped
    out.append(("ODOM_1", sign(odo, "ed25519", "glint-agent/1", 9, rng)))
    out.append(("ODOM_1", sign(odo[:-4], "hmac", "glint-sim", 8, rng)))  # the payload short: an error
    out.append(("ODOM_1", odo + b"GLS1" + bytes([0]) + bytes(40)))  # tag length 0: no trailer
    out.append(("LCM_SELF_TEST", b"\x00\x01self test"))              # no type: not decoded
    out.append(("REL_POSE_x", b"junk"))
    return out


def base_records(seed=1, n=3, bad=True):
    rng = random.Random(seed)
    msgs = sample_messages(rng, n)
    if bad:
        msgs += bad_messages(rng)
    return [record(k, 5_000_000 + 1000 * k, ch, data) for k, (ch, data) in enumerate(msgs)]


def mutate(blob, rng):
    """One random damage of a log's bytes."""
    b = bytearray(blob)
    kind = rng.randrange(7)
    if kind == 0:
        for _ in range(rng.randint(1, 8)):
            b[rng.randrange(len(b))] ^= 1 << rng.randrange(8)
    elif kind == 1:
        at = rng.randrange(len(b))
        b[at:at] = bytes(rng.randrange(256) for _ in range(rng.randint(1, 64)))
    elif kind == 2:
        at = rng.randrange(len(b))
        del b[at:at + rng.randint(1, 64)]
    elif kind == 3:
        del b[rng.randrange(len(b)):]
    elif kind == 4:
        at = rng.randrange(len(b))
        b[at:at] = SYNC + bytes(rng.randrange(256) for _ in range(rng.randint(0, 40)))
    elif kind == 5:  # a length field overwritten
        at = blob.find(SYNC, rng.randrange(len(b)))
        if at >= 0 and at + 28 <= len(b):
            off = at + 20 + 4 * rng.randrange(2)
            b[off:off + 4] = struct.pack(">I", rng.choice([0, 1, 256, 257, 0xFFFFFFFF, 1 << 26, (1 << 26) + 1,
                                                           rng.randrange(1 << 32)]))
    else:
        at = rng.randrange(len(b))
        chunk = b[at:at + rng.randint(1, 200)]
        b[rng.randrange(len(b)):0] = chunk
    return bytes(b)


def cpp_dump(path):
    """(records, end) as log_dump prints them."""
    out = subprocess.run([LOG_DUMP, path], capture_output=True, check=True).stdout.decode()
    lines = [json.loads(line) for line in out.splitlines()]
    return lines[:-1], lines[-1]


def same_value(cpp, py, mtype, dims):
    if dims:
        if mtype == "byte" and len(dims) == 1:
            return bytes.fromhex(cpp) == bytes(py)
        return len(cpp) == len(py) and all(same_value(c, p, mtype, dims[1:]) for c, p in zip(cpp, py))
    structs = layout.load()[0].structs
    if mtype in structs:
        return all(same_value(cpp[m.name], getattr(py, m.name), m.type, m.dims) for m in structs[mtype].members)
    if mtype == "string":
        return bytes.fromhex(cpp).decode("utf-8", "replace") == py
    if mtype in ("double", "float"):
        return (not math.isfinite(py)) if cpp is None else cpp == py
    if mtype == "boolean":
        return bool(cpp) == bool(py)
    return cpp == py


def compare(test, path):
    """Asserts that the Python reader and the C++ one agree on the log at path."""
    lines, end = cpp_dump(path)
    log = read_log(path)
    test.assertEqual(len(log.records), len(lines), path)
    test.assertEqual(log.corrupt_records, end["corrupt_records"], path)
    test.assertEqual(log.truncated_tail_bytes, end["truncated_tail_bytes"], path)
    messages, errors = {}, {}
    for rec, c in zip(log.records, lines):
        where = "%s event %d" % (path, c["event"])
        test.assertEqual((rec.event_number, rec.timestamp_us, rec.channel, rec.type_name),
                         (c["event"], c["timestamp_us"], c["channel"], c["type"]), where)
        test.assertEqual(rec.signer, None if "signer" not in c else bytes.fromhex(c["signer"]).decode("utf-8", "replace"),
                         where)
        messages[c["channel"]] = messages.get(c["channel"], 0) + 1
        if c["type"] is None:
            test.assertIsNone(rec.msg, where)
            continue
        test.assertEqual(rec.msg is not None, c["ok"], "%s: %s / %s" % (where, rec.error, c.get("error")))
        if not c["ok"]:
            errors[c["channel"]] = errors.get(c["channel"], 0) + 1
            continue
        test.assertTrue(same_value(c["msg"], rec.msg, rec.type_name, []), where)
    test.assertEqual(log.messages, messages, path)
    test.assertEqual(log.decode_errors, errors, path)
    return log


def run_tool(args, **kw):
    return subprocess.run(args, capture_output=True, text=True, **kw)


def dataset_run(workdir, fmt, folder):
    """glint-import FORMAT -> glint-replay: the replayed log's path (None without the tools)."""
    tools = [os.path.join(BIN_DIR, t) for t in ("glint-import", "glint-replay")]
    if not all(os.access(t, os.X_OK) for t in tools):
        return None
    imported, replayed = os.path.join(workdir, fmt + ".lcmlog"), os.path.join(workdir, fmt + "-replayed.lcmlog")
    r = run_tool([tools[0], fmt, os.path.join(TEST_DATA, folder), "--out", imported])
    if r.returncode != 0:
        raise RuntimeError("glint-import: " + r.stdout + r.stderr)
    r = run_tool([tools[1], imported, "--out", replayed, "--quiet"])
    if r.returncode != 0:
        raise RuntimeError("glint-replay: " + r.stdout + r.stderr)
    return replayed
