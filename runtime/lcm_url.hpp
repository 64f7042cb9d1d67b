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

}  // namespace glint::runtime
