#include "runtime/buses_file.hpp"

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "runtime/lcm_url.hpp"

namespace glint::runtime {

namespace {

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw std::runtime_error("--buses-file " + path + ": " + what);
}

std::string url(const YAML::Node& node, const std::string& where, const std::string& path) {
  if (!node.IsScalar()) fail(path, where + " is not a URL");
  const std::string text = node.as<std::string>();
  try {
    udpmPort(text);  // both throw for what is not udpm:// or out of range
    udpmTtl(text);
  } catch (const std::invalid_argument& e) {
    fail(path, where + ": " + e.what());
  }
  return text;
}

std::map<int, std::string> perAircraft(const YAML::Node& node, const std::string& key, int max_id,
                                       const std::string& path) {
  std::map<int, std::string> out;
  if (!node) return out;
  if (!node.IsMap()) fail(path, key + " is not an object of aircraft id to URL");
  for (const auto& item : node) {
    const std::string id_text = item.first.IsScalar() ? item.first.as<std::string>() : "";
    const std::optional<int> id = parseAircraftId(id_text, max_id);
    if (!id) fail(path, key + ": '" + id_text + "' is not an aircraft id 0.." + std::to_string(max_id));
    out[*id] = url(item.second, key + "." + id_text, path);
  }
  return out;
}

}  // namespace

std::optional<int> parseAircraftId(const std::string& text, int max_id) {
  if (text.empty() || text.size() > 4 || text.find_first_not_of("0123456789") != std::string::npos) return std::nullopt;
  const int id = std::stoi(text);
  return id <= max_id ? std::optional<int>(id) : std::nullopt;
}

BusesFile readBusesFile(const std::string& path, int max_id) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) fail(path, "cannot be read (" + ec.message() + ")");
  if (size > static_cast<std::uintmax_t>(kMaxBusesFileBytes))
    fail(path, std::to_string(size) + " bytes, more than a buses file's " + std::to_string(kMaxBusesFileBytes));
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in && !in.eof()) fail(path, "cannot be read");
  YAML::Node root;
  try {
    root = YAML::Load(text.str());  // JSON is YAML; yaml-cpp is already the runtime's parser
  } catch (const YAML::Exception& e) {
    fail(path, std::string("not JSON (") + e.what() + ")");
  }
  if (!root.IsMap()) fail(path, "not a JSON object");
  BusesFile f;
  if (!root["swarm"]) fail(path, "has no swarm bus");
  f.swarm = url(root["swarm"], "swarm", path);
  for (auto [key, field] : {std::pair<const char*, std::string*>{"sim", &f.sim}, {"telemetry", &f.telemetry},
                            {"command", &f.command}})
    if (root[key]) *field = url(root[key], key, path);
  if (const auto p = root["placement"]) {
    if (!p.IsScalar()) fail(path, "placement is not text");
    f.placement = p.as<std::string>();
  }
  f.onboard = perAircraft(root["onboard"], "onboard", max_id, path);
  f.link = perAircraft(root["link"], "link", max_id, path);
  return f;
}

}  // namespace glint::runtime
