#!/usr/bin/env python3
"""The simulator's real-time factor in a recorded run: the message time its TRUTH records span over
the receive time (the recorder's clock) they span. 1.0: the world kept pace with the wall clock.

  python3 scripts/real_time_factor.py RUN/swarm.lcmlog
"""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
from glint_log import reader  # noqa: E402


def main():
    if len(sys.argv) != 2:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    first = last = None
    for r in reader.LogFile(sys.argv[1]):
        if r.channel != "TRUTH":
            continue
        msg, _ = reader.decode_message("truth_t", bytes(r.data))
        if msg is None:
            continue  # counted by the reader; a bad record says nothing about the clock
        if first is None:
            first = (msg.utime, r.timestamp_us)
        last = (msg.utime, r.timestamp_us)
    if first is None or last[1] <= first[1]:
        print("real_time_factor: %s: fewer than two TRUTH records" % sys.argv[1], file=sys.stderr)
        return 2
    sim_s, wall_s = (last[0] - first[0]) * 1e-6, (last[1] - first[1]) * 1e-6
    print("simulated %.2f s in %.2f s of the recorder's clock: real-time factor %.3f" % (sim_s, wall_s, sim_s / wall_s))
    return 0


if __name__ == "__main__":
    sys.exit(main())
