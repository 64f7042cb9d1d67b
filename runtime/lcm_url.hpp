// The multicast TTL of an LCM udpm:// URL: 0 (LCM's default when absent) keeps traffic on this
// host, 1 crosses one LAN (docs/lcm.md).
#pragma once

#include <string>

namespace glint::runtime {

// The URL's ttl (0 when absent). Throws std::invalid_argument for a URL that is not udpm:// or a
// ttl that is not 0..255.
int udpmTtl(const std::string& url);
// The URL with its ttl set (replaced or added). Throws std::invalid_argument for a URL that is
// not udpm:// (memq:// and file:// have no network to cross).
std::string withTtl(const std::string& url, int ttl);

// The URL's port (LCM's 7667 when absent) and the URL on another port; throws
// std::invalid_argument for a URL that is not udpm:// or a port outside 1..65535.
int udpmPort(const std::string& url);
std::string withPort(const std::string& url, int port);

// The buses beside a swarm bus on one group (docs/buses.md): the simulator's on the next port,
// aircraft i's onboard bus on port + 2 + i, always ttl=0 (it never leaves the aircraft).
std::string simBusUrl(const std::string& swarm_url);
std::string onboardBusUrl(const std::string& swarm_url, int aircraft_id);
// Aircraft i's link to the simulator on port + 1026 + i, the swarm's TTL (the simulator may be
// on another host).
std::string linkBusUrl(const std::string& swarm_url, int aircraft_id);
// Telemetry (aircraft to ground: heartbeats, pose summaries) on port + 2050 and command (ground to
// aircraft: the formation) on port + 2051, the swarm's TTL: past every aircraft's link.
std::string telemetryBusUrl(const std::string& swarm_url);
std::string commandBusUrl(const std::string& swarm_url);

}  // namespace glint::runtime
