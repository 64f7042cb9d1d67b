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

namespace {
// "udpm://GROUP:PORT?..." -> the positions of PORT (begin, end); no port: begin == end.
std::pair<std::size_t, std::size_t> portSpan(const std::string& url) {
  requireUdpm(url);
  const std::size_t host_end = url.find('?');
  const std::size_t end = host_end == std::string::npos ? url.size() : host_end;
  const std::size_t colon = url.find(':', 7);
  if (colon == std::string::npos || colon > end) return {end, end};  // no port: LCM's default
  if (colon + 1 == end) throw std::invalid_argument("'" + url + "' has a colon but no port after it");
  return {colon + 1, end};
}
}  // namespace

int udpmPort(const std::string& url) {
  const auto [begin, end] = portSpan(url);
  if (begin == end) return 7667;
  const std::string v = url.substr(begin, end - begin);
  if (v.empty() || v.size() > 5 || v.find_first_not_of("0123456789") != std::string::npos || std::stoi(v) < 1 ||
      std::stoi(v) > 65535)
    throw std::invalid_argument("port '" + v + "' in '" + url + "' is not a UDP port (1..65535)");
  return std::stoi(v);
}

std::string withPort(const std::string& url, int port) {
  if (port < 1 || port > 65535) throw std::invalid_argument("port " + std::to_string(port) + " is not in 1..65535");
  udpmPort(url);  // checks the one there
  const auto [begin, end] = portSpan(url);
  if (begin == end) return url.substr(0, end) + ":" + std::to_string(port) + url.substr(end);
  return url.substr(0, begin) + std::to_string(port) + url.substr(end);
}

std::string simBusUrl(const std::string& swarm_url) { return withPort(swarm_url, udpmPort(swarm_url) + 1); }

std::string onboardBusUrl(const std::string& swarm_url, int aircraft_id) {
  if (aircraft_id < 0) throw std::invalid_argument("an onboard bus belongs to an aircraft (id >= 0)");
  return withTtl(withPort(swarm_url, udpmPort(swarm_url) + 2 + aircraft_id), 0);
}

std::string linkBusUrl(const std::string& swarm_url, int aircraft_id) {
  if (aircraft_id < 0) throw std::invalid_argument("a link belongs to an aircraft (id >= 0)");
  return withPort(swarm_url, udpmPort(swarm_url) + 1026 + aircraft_id);
}

std::string telemetryBusUrl(const std::string& swarm_url) { return withPort(swarm_url, udpmPort(swarm_url) + 2050); }

std::string commandBusUrl(const std::string& swarm_url) { return withPort(swarm_url, udpmPort(swarm_url) + 2051); }

}  // namespace glint::runtime
