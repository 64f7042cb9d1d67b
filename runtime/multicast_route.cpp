#include "runtime/multicast_route.hpp"

#include <cstdint>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace glint::runtime {

std::string multicastRouteInterface(const std::string& proc_net_route) {
  std::ifstream in(proc_net_route);
  if (!in) return {};
  // LCM's default group; /proc/net/route stores addresses as little-endian hex.
  const uint32_t group = (239u) | (255u << 8) | (76u << 16) | (67u << 24);
  std::string line, best;
  int best_bits = -1;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::string iface, dest_hex, gateway_hex, flags_hex, refcnt, use, metric, mask_hex;
    if (!(fields >> iface >> dest_hex >> gateway_hex >> flags_hex >> refcnt >> use >> metric >> mask_hex)) continue;
    try {
      const auto dest = static_cast<uint32_t>(std::stoul(dest_hex, nullptr, 16));
      const auto mask = static_cast<uint32_t>(std::stoul(mask_hex, nullptr, 16));
      const auto flags = static_cast<uint32_t>(std::stoul(flags_hex, nullptr, 16));
      if ((flags & 0x1u) == 0 || (group & mask) != dest) continue;  // not up, or does not cover it
      const int bits = __builtin_popcount(mask);
      if (bits > best_bits) best_bits = bits, best = iface;
    } catch (const std::exception&) {
      continue;  // a line we cannot read is no route
    }
  }
  return best;
}

bool hasMulticastRoute(const std::string& proc_net_route) {
  if (!std::ifstream(proc_net_route)) return true;  // cannot tell: let LCM decide
  return !multicastRouteInterface(proc_net_route).empty();
}

}  // namespace glint::runtime
