// Does this host route multicast? LCM's udpm backend needs a route for 224.0.0.0/4 (docs/lcm.md);
// a host whose only interface is lo usually has none.
#pragma once
#include <string>

namespace glint::runtime {

// True when /proc/net/route has a route covering 239.255.76.67 (a multicast route or default), or
// cannot be read (then LCM decides).
bool hasMulticastRoute(const std::string& proc_net_route = "/proc/net/route");
// The interface of the most specific route that is up and covers 239.255.76.67 ("": none, or the
// table cannot be read); a line that cannot be parsed is no route.
std::string multicastRouteInterface(const std::string& proc_net_route = "/proc/net/route");
// The one command that fixes it, to quote in error messages.
inline constexpr const char* kMulticastRouteFix = "sudo ip route add 224.0.0.0/4 dev lo";

}  // namespace glint::runtime
