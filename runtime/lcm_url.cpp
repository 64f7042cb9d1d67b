#include "runtime/lcm_url.hpp"

#include <regex>
#include <stdexcept>

namespace glint::runtime {

namespace {
const std::regex& ttlParam() {
  static const std::regex re("([?&])ttl=([^&]*)");
  return re;
}
void requireUdpm(const std::string& url) {
  if (url.rfind("udpm://", 0) != 0)
    throw std::invalid_argument("'" + url + "' is not a udpm:// URL: only UDP multicast crosses hosts");
}
}  // namespace

int udpmTtl(const std::string& url) {
  requireUdpm(url);
  std::smatch m;
  if (!std::regex_search(url, m, ttlParam())) return 0;
  const std::string v = m[2];
  if (v.empty() || v.size() > 3 || v.find_first_not_of("0123456789") != std::string::npos || std::stoi(v) > 255)
    throw std::invalid_argument("ttl=" + v + " in '" + url + "' is not a TTL (0..255)");
  return std::stoi(v);
}

std::string withTtl(const std::string& url, int ttl) {
  requireUdpm(url);
  if (ttl < 0 || ttl > 255) throw std::invalid_argument("ttl " + std::to_string(ttl) + " is not in 0..255");
  const std::string param = "ttl=" + std::to_string(ttl);
  std::smatch m;
  if (std::regex_search(url, m, ttlParam()))
    return url.substr(0, m.position(0)) + m[1].str() + param + url.substr(m.position(0) + m.length(0));
  return url + (url.find('?') == std::string::npos ? "?" : "&") + param;
}

}  // namespace glint::runtime
