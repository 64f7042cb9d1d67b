"""Reads a glint LCM log (the lcm-logger format) with the checks of runtime/log_file.cpp.

Record layout, big-endian: u32 sync 0xEDA1DA01, i64 event number, i64 timestamp (us), i32
channel length, i32 data length, channel bytes, data bytes. Nothing in the file is trusted:

  - a header whose sync word is wrong, whose channel length is not in [1, 256] or whose data
    length is not in [0, 64 MiB] is corrupt; so is a record whose channel name is not printable
    ASCII (0x21..0x7E). A corrupt record is counted and skipped by resynchronising on the next
    sync word after its first byte;
  - a plausible header whose record runs past the end of the file, or a last piece shorter than
    a header that starts with (a prefix of) the sync word, is a truncated tail (a logger stopped
    mid-write) when no sync word follows it: its bytes are reported, it is not corruption.
    Anything else shorter than a header at the end is one corrupt record.

Lengths are checked against the bytes left before anything is read, so a damaged length never
makes the reader allocate. Then glint's signature trailers (runtime/signing.hpp) are parsed from
the end and stripped, unverified, and each message is checked (checks.py, as lcmtypes/check.hpp)
and decoded with the generated class of its channel. A message that fails either is counted per
channel in decode_errors and kept with msg None.
"""
import mmap
import os
import re
import struct

from . import checks, layout

SYNC = 0xEDA1DA01
SYNC_BYTES = SYNC.to_bytes(4, "big")
HEADER_BYTES = 4 + 8 + 8 + 4 + 4
MAX_CHANNEL_LENGTH = 256        # runtime::LogReader::kMaxChannelLength
MAX_DATA_BYTES = 64 << 20       # runtime::LogReader::kMaxDataBytes
_HEADER = struct.Struct(">Iqqii")

# Channel -> message type, as the processes subscribe (full matches, first wins).
CHANNEL_TYPES = [
    (r"TRUTH", "truth_t"),
    (r"FORMATION", "formation_t"),
    (r"DATASET", "dataset_info_t"),
    (r"UWB_RANGE", "uwb_range_t"),
    (r"ODOM_[0-9]+", "odometry_t"),
    (r"AGENT_STATE_[0-9]+", "agent_state_t"),
    (r"REL_POSE_[0-9]+", "relative_poses_t"),
    (r"POSE_SUMMARY_[0-9]+", "pose_summary_t"),
    (r"CMD_VEL_[0-9]+", "velocity_cmd_t"),
    (r"STATUS_.*", "status_t"),
    (r"BLOBS_[0-9]+", "blob_observation_t"),
    (r"(CAMERA|IMAGE)_[0-9]+", "image_t"),
]
_CHANNEL_RES = [(re.compile(p), t) for p, t in CHANNEL_TYPES]

# Signature trailers (runtime/signing.hpp): [payload][magic][tag 1..255 B][tag length u8]
# [counter u64][auth]; the Ed25519 scheme is tried first, as parseTrailer does.
_TRAILER_HEAD_BYTES = 4 + 1 + 8
_SCHEMES = ((b"GLE1", 64, "ed25519"), (b"GLS1", 32, "hmac"))


def type_of_channel(channel):
    """The message type name of a channel, or None for a channel glint does not decode."""
    for pattern, type_name in _CHANNEL_RES:
        if pattern.fullmatch(channel):
            return type_name
    return None


def parse_trailer(data):
    """(payload size, scheme, sender tag, counter) of a signed message, None without a complete
    trailer (unsigned, or a cut one: then nothing is stripped, as on the C++ side)."""
    size = len(data)
    for magic, auth_bytes, scheme in _SCHEMES:
        if size < _TRAILER_HEAD_BYTES + auth_bytes + 1:
            continue
        counter_at = size - auth_bytes - 8
        tag_size = data[counter_at - 1]
        if tag_size == 0 or tag_size + _TRAILER_HEAD_BYTES + auth_bytes > size:
            continue
        tag_at = counter_at - 1 - tag_size
        if data[tag_at - 4:tag_at] != magic:
            continue
        counter = int.from_bytes(data[counter_at:counter_at + 8], "big")
        return tag_at - 4, scheme, data[tag_at:tag_at + tag_size].decode("utf-8", "replace"), counter
    return None


class RawRecord:
    __slots__ = ("event_number", "timestamp_us", "channel", "data")

    def __init__(self, event_number, timestamp_us, channel, data):
        self.event_number, self.timestamp_us, self.channel, self.data = event_number, timestamp_us, channel, data


class LogFile:
    """The intact records of a log, in file order (runtime::LogReader). Iterate it; the counts
    are final once the iteration has ended."""

    def __init__(self, path):
        self.path = path
        self.corrupt_records = 0
        self.truncated_tail_bytes = 0
        self._file = open(path, "rb")
        self.size_bytes = os.fstat(self._file.fileno()).st_size
        self._buf = mmap.mmap(self._file.fileno(), 0, access=mmap.ACCESS_READ) if self.size_bytes > 0 else b""
        self.position = 0

    def close(self):
        if isinstance(self._buf, mmap.mmap):
            self._buf.close()
        self._file.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __iter__(self):
        while True:
            r = self.next()
            if r is None:
                return
            yield r

    def _header(self, at):
        """(ok, cut_short, event, timestamp, channel length, data length)."""
        sync, event, stamp, channel_length, data_length = _HEADER.unpack_from(self._buf, at)
        if sync != SYNC:
            return False, False, 0, 0, 0, 0
        left = self.size_bytes - at - HEADER_BYTES
        plausible = (0 < channel_length <= MAX_CHANNEL_LENGTH and 0 <= data_length <= MAX_DATA_BYTES)
        cut_short = plausible and channel_length + data_length > left
        return plausible and not cut_short, cut_short, event, stamp, channel_length, data_length

    def _resync(self, start):
        at = self._buf.find(SYNC_BYTES, start)
        if at < 0:
            return False
        self.position = at
        return True

    def _end_with_partial_header(self):
        left = self.size_bytes - self.position
        if left <= 0:
            return
        head = bytes(self._buf[self.position:self.position + min(left, 4)])
        if SYNC_BYTES.startswith(head):
            self.truncated_tail_bytes = left
        else:
            self.corrupt_records += 1

    def next(self):
        """The next intact RawRecord, None at the end of the file."""
        buf, size = self._buf, self.size_bytes
        while self.position + HEADER_BYTES <= size:
            ok, cut_short, event, stamp, cl, dl = self._header(self.position)
            if not ok:
                at = self.position
                if self._resync(self.position + 1):
                    self.corrupt_records += 1
                    continue
                # Nothing after it: a record cut off at the end, or damage.
                if cut_short:
                    self.truncated_tail_bytes = size - at
                else:
                    self.corrupt_records += 1
                break
            start = self.position + HEADER_BYTES
            channel = bytes(buf[start:start + cl])
            # A channel is printable ASCII; anything else is a damaged header.
            if not all(0x20 < c < 0x7F for c in channel):
                self.corrupt_records += 1
                if not self._resync(self.position + 1):
                    break
                continue
            data = bytes(buf[start + cl:start + cl + dl])
            self.position = start + cl + dl
            return RawRecord(event, stamp, channel.decode("ascii"), data)
        if self.position + HEADER_BYTES > size:
            self._end_with_partial_header()
        self.position = size
        return None


class Record:
    """One intact record: the log's event number and timestamp (us), the channel, the decoded
    message (None: an unknown channel or a decode error), the signer's tag and scheme if it was
    signed, and (with keep_data) the message bytes without the trailer."""
    __slots__ = ("index", "event_number", "timestamp_us", "channel", "type_name", "msg", "error",
                 "signer", "scheme", "data")

    def __repr__(self):
        return "Record(%d, %s, %s)" % (self.event_number, self.channel, self.type_name)


class Log:
    """What read_log found: records (log order), per channel, the counts of the C++ reader."""

    def __init__(self, path):
        self.path = path
        self.records = []          # every intact record read, in log order
        self.channels = {}         # channel -> [Record], log order
        self.messages = {}         # channel -> intact records (as LogBus's events_per_channel)
        self.decode_errors = {}    # channel -> records refused by the check or the decoder
        self.corrupt_records = 0
        self.truncated_tail_bytes = 0
        self.size_bytes = 0

    @property
    def events(self):
        return sum(self.messages.values())

    def __getitem__(self, channel):
        return self.channels.get(channel, [])


def decode_message(type_name, data):
    """(message, None) or (None, reason): the pre-decode check, then the generated decode."""
    layouts, classes = layout.load()
    cls = classes.get(type_name)
    if cls is None:
        return None, "no generated class " + type_name
    try:
        checks.check_encoded(layouts, layouts.structs[type_name], cls._get_packed_fingerprint(), data)
        return cls.decode(data), None
    except checks.CheckError as e:
        return None, str(e)
    except Exception as e:  # not expected after the check; a bad log must never stop the reader
        return None, "%s: the decoder refused it (%s)" % (type_name, e)


def read_log(path, channels=None, keep_data=False, decode=True):
    """Reads the whole log. channels: a regex (full match) or an iterable of names: only those are
    decoded and kept (every record is still counted in messages). Raises OSError when the file
    cannot be opened; never on what is inside it."""
    if channels is None or isinstance(channels, str):
        wanted_re = re.compile(channels) if channels is not None else None
        wanted = (lambda c: True) if wanted_re is None else (lambda c: wanted_re.fullmatch(c) is not None)
    else:
        names = set(channels)
        wanted = names.__contains__
    log = Log(path)
    type_cache = {}
    with LogFile(path) as f:
        log.size_bytes = f.size_bytes
        for raw in f:
            ch = raw.channel
            log.messages[ch] = log.messages.get(ch, 0) + 1
            if not wanted(ch):
                continue
            if ch not in type_cache:
                type_cache[ch] = type_of_channel(ch)
            rec = Record()
            rec.index, rec.event_number, rec.timestamp_us, rec.channel = len(log.records), raw.event_number, \
                raw.timestamp_us, ch
            rec.type_name, rec.msg, rec.error, rec.signer, rec.scheme = type_cache[ch], None, None, None, None
            payload = raw.data
            trailer = parse_trailer(payload)
            if trailer is not None:
                payload = payload[:trailer[0]]
                rec.scheme, rec.signer = trailer[1], trailer[2]
            rec.data = payload if keep_data else None
            if decode and rec.type_name is not None:
                rec.msg, rec.error = decode_message(rec.type_name, payload)
                if rec.msg is None:
                    log.decode_errors[ch] = log.decode_errors.get(ch, 0) + 1
            log.records.append(rec)
            log.channels.setdefault(ch, []).append(rec)
        log.corrupt_records = f.corrupt_records
        log.truncated_tail_bytes = f.truncated_tail_bytes
    return log
