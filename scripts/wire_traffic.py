#!/usr/bin/env python3
"""What LCM put on the wire, from a packet capture (tcpdump -w): bytes per second per bus (UDP
destination port -> the run's buses.json) and per channel, counted from the packets themselves
(IP bytes; LCM fragments are attributed to their message's channel).

  wire_traffic.py CAPTURE.pcap --buses RUN/buses.json [--seconds S] [--json OUT]

--seconds: the span to divide by (default: first to last packet). Only UDP to multicast groups
is counted. Exit 2 on a capture it cannot read.
"""
import argparse
import json
import re
import struct
import sys
from collections import defaultdict

LC02, LC03 = 0x4C433032, 0x4C433033


def packets(path):
    """(time_s, dst_port, ip_bytes, udp_payload) for every IPv4 UDP packet to a multicast group."""
    with open(path, "rb") as f:
        head = f.read(24)
        if len(head) < 24:
            raise ValueError("not a pcap file (short header)")
        magic = struct.unpack("<I", head[:4])[0]
        if magic in (0xA1B2C3D4, 0xA1B23C4D):
            endian = "<"
        elif magic in (0xD4C3B2A1, 0x4D3CB2A1):
            endian = ">"
        else:
            raise ValueError("not a pcap file (magic %08x)" % magic)
        nano = magic in (0xA1B23C4D, 0x4D3CB2A1)
        linktype = struct.unpack(endian + "I", head[20:24])[0]
        link_len = {1: 14, 113: 16, 276: 20, 0: 4}.get(linktype)
        if link_len is None:
            raise ValueError("link type %d not handled (capture on lo or an ethernet/veth interface)" % linktype)
        while True:
            rec = f.read(16)
            if len(rec) < 16:
                return
            sec, frac, incl, _orig = struct.unpack(endian + "IIII", rec)
            data = f.read(incl)
            if len(data) < incl:
                return  # a capture cut off mid-packet: the rest is not counted
            t = sec + frac * (1e-9 if nano else 1e-6)
            ip = data[link_len:]
            if len(ip) < 28 or ip[0] >> 4 != 4 or ip[9] != 17:
                continue
            ihl = (ip[0] & 0x0F) * 4
            if ip[16] < 224 or ip[16] > 239 or len(ip) < ihl + 8:
                continue
            total = struct.unpack(">H", ip[2:4])[0]
            dport = struct.unpack(">H", ip[ihl + 2:ihl + 4])[0]
            yield t, dport, total, ip[ihl + 8:], (bytes(ip[12:16]), struct.unpack(">H", ip[ihl:ihl + 2])[0])


def channel_of(payload, source, fragments):
    """The LCM channel a packet belongs to ("?" when it cannot be told)."""
    if len(payload) < 8:
        return "?"
    magic, seq = struct.unpack(">II", payload[:8])
    if magic == LC02:
        end = payload.find(b"\0", 8)
        return payload[8:end].decode("ascii", "replace") if end > 8 else "?"
    if magic == LC03 and len(payload) >= 20:
        frag_no = struct.unpack(">H", payload[16:18])[0]
        key = (source, seq)
        if frag_no == 0:
            end = payload.find(b"\0", 20)
            fragments[key] = payload[20:end].decode("ascii", "replace") if end > 20 else "?"
        return fragments.get(key, "?")
    return "?"


def base_of(channel):
    return re.sub(r"_[0-9]+$", "", channel)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("capture")
    ap.add_argument("--buses", required=True, help="the run's buses.json (glint-launch)")
    ap.add_argument("--seconds", type=float, default=0.0)
    ap.add_argument("--aircraft", type=int, default=0, help="for the per-aircraft column (default: buses.json's onboard count)")
    ap.add_argument("--json", help="write the figures here too")
    args = ap.parse_args()
    buses = json.load(open(args.buses))
    port_bus = {}

    def port(url):
        m = re.match(r"udpm://[^:/?]+(?::([0-9]+))?", url)
        return int(m.group(1) or 7667)

    port_bus[port(buses["swarm"])] = "swarm"
    if buses.get("mode") == "split":
        port_bus[port(buses["sim"])] = "sim"
        for name in ("telemetry", "command"):
            if name in buses:
                port_bus[port(buses[name])] = name
        for aid, url in buses.get("onboard", {}).items():
            port_bus[port(url)] = "onboard_" + aid
        for aid, url in buses.get("link", {}).items():
            port_bus[port(url)] = "link_" + aid
    aircraft = args.aircraft or max(len(buses.get("onboard", {})), 1)
    per_bus = defaultdict(lambda: [0, 0])  # ip bytes, packets
    per_bus_channel = defaultdict(lambda: defaultdict(int))
    fragments = {}
    first = last = None
    try:
        for t, dport, ip_bytes, payload, source in packets(args.capture):
            bus = port_bus.get(dport, "port_%d" % dport)
            first = t if first is None else first
            last = t
            per_bus[bus][0] += ip_bytes
            per_bus[bus][1] += 1
            per_bus_channel[bus][base_of(channel_of(payload, source, fragments))] += ip_bytes
    except (OSError, ValueError) as e:
        print("wire_traffic: %s: %s" % (args.capture, e), file=sys.stderr)
        return 2
    span = args.seconds or ((last - first) if first is not None and last > first else 0.0)
    if span <= 0:
        print("wire_traffic: %s: no multicast packets to measure" % args.capture, file=sys.stderr)
        return 2
    onboard = {b: v for b, v in per_bus.items() if b.startswith("onboard_")}
    out = {"span_s": span, "aircraft": aircraft, "buses": {}}
    for bus, (b, n) in sorted(per_bus.items()):
        out["buses"][bus] = {"bytes_per_s": b / span, "packets_per_s": n / span,
                             "per_channel_bytes_per_s": {c: v / span for c, v in sorted(per_bus_channel[bus].items())}}
    swarm = per_bus.get("swarm", [0, 0])[0] / span
    out["swarm_bytes_per_s"] = swarm
    out["swarm_bytes_per_s_per_aircraft"] = swarm / aircraft
    # What a real radio carries: the swarm bus, the aircraft's telemetry down and the commands up.
    radio = sum(per_bus.get(b, [0, 0])[0] for b in ("swarm", "telemetry", "command")) / span
    out["radio_bytes_per_s"] = radio
    out["radio_bytes_per_s_per_aircraft"] = radio / aircraft
    links = sum(v[0] for b, v in per_bus.items() if b.startswith("link_"))
    out["sim_bytes_per_s"] = (per_bus.get("sim", [0, 0])[0] + links) / span
    out["onboard_bytes_per_s_mean"] = sum(v[0] for v in onboard.values()) / span / max(len(onboard), 1) if onboard else 0.0
    out["onboard_bytes_per_s_max"] = max((v[0] for v in onboard.values()), default=0) / span
    print("on the wire over %.1f s (IP bytes, %d aircraft):" % (span, aircraft))
    print("  swarm bus   %9.1f kB/s in all, %6.2f kB/s per aircraft" % (swarm / 1e3, swarm / aircraft / 1e3))
    for c, v in sorted(per_bus_channel.get("swarm", {}).items(), key=lambda kv: -kv[1]):
        print("      %-20s %8.2f kB/s" % (c, v / span / 1e3))
    for name in ("telemetry", "command"):
        if name in per_bus:
            b = per_bus[name][0] / span
            print("  %-11s %9.1f kB/s in all, %6.2f kB/s per aircraft" % (name, b / 1e3, b / aircraft / 1e3))
            for c, v in sorted(per_bus_channel[name].items(), key=lambda kv: -kv[1]):
                print("      %-20s %8.2f kB/s" % (c, v / span / 1e3))
    print("  radio       %9.1f kB/s in all, %6.2f kB/s per aircraft (swarm + telemetry + command)"
          % (radio / 1e3, radio / aircraft / 1e3))
    if "sim" in per_bus:
        print("  sim bus     %9.1f kB/s with the aircraft's links to it (the simulator's world: absent on a real aircraft)"
              % (out["sim_bytes_per_s"] / 1e3))
    if onboard:
        print("  onboard bus %9.1f kB/s mean per aircraft, %.1f kB/s the largest" %
              (out["onboard_bytes_per_s_mean"] / 1e3, out["onboard_bytes_per_s_max"] / 1e3))
    for bus in sorted(b for b in per_bus if b.startswith("port_")):
        print("  %s %9.1f kB/s (not one of the run's buses)" % (bus, per_bus[bus][0] / span / 1e3))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(out, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
