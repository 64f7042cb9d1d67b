// What the kernel dropped before this process read it: the "drops" column of /proc/self/net/udp
// (and udp6; the process's own network namespace) for the UDP sockets this process holds (found
// through /proc/self/fd). A receive buffer that overflowed while the process was not scheduled
// shows here, where no LCM counter sees it. Linux only; -1 when /proc cannot be read.
#pragma once

#include <cstdint>
#include <set>
#include <string>

namespace glint::recorder {

// The socket inodes among this process's open file descriptors.
std::set<uint64_t> ownSocketInodes();
// The drops of the sockets in `inodes` from a /proc/net/udp table's text (header line first);
// malformed lines are skipped.
int64_t udpDropsFromTable(const std::string& table, const std::set<uint64_t>& inodes);
// The sum over this process's UDP sockets, IPv4 and IPv6; -1 if /proc/self/net/udp is unreadable.
int64_t ownUdpReceiveDrops();

}  // namespace glint::recorder
