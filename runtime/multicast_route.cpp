#include "runtime/multicast_route.hpp"

#include <cstdint>
#include <fstream>
#include <sstream>

namespace glint::runtime {

bool hasMulticastRoute(const std::string& proc_net_route) {
  std::ifstream in(proc_net_route);
  if (!in) return true;  // cannot tell: let LCM decide
  // LCM's default group; /proc/net/route stores addresses as little-endian hex.
  const uint32_t group = (239u) | (255u << 8) | (76u << 16) | (67u << 24);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::string iface, dest_hex, gateway_hex, flags_hex, refcnt, use, metric, mask_hex;
    if (!(fields >> iface >> dest_hex >> gateway_hex >> flags_hex >> refcnt >> use >> metric >> mask_hex)) continue;
    const uint32_t dest = static_cast<uint32_t>(std::stoul(dest_hex, nullptr, 16));
    const uint32_t mask = static_cast<uint32_t>(std::stoul(mask_hex, nullptr, 16));
    const uint32_t flags = static_cast<uint32_t>(std::stoul(flags_hex, nullptr, 16));
    if ((flags & 0x1u) == 0) continue;  // RTF_UP
    if ((group & mask) == dest) return true;
  }
  return false;
}

}  // namespace glint::runtime
