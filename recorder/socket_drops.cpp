#include "recorder/socket_drops.hpp"

#include <dirent.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <vector>

namespace glint::recorder {

std::set<uint64_t> ownSocketInodes() {
  std::set<uint64_t> out;
  DIR* dir = ::opendir("/proc/self/fd");
  if (dir == nullptr) return out;
  while (const dirent* e = ::readdir(dir)) {
    const std::string path = std::string("/proc/self/fd/") + e->d_name;
    char target[128];
    const ssize_t n = ::readlink(path.c_str(), target, sizeof(target) - 1);
    if (n <= 0) continue;
    target[n] = '\0';
    unsigned long long inode = 0;
    if (std::sscanf(target, "socket:[%llu]", &inode) == 1) out.insert(inode);
  }
  ::closedir(dir);
  return out;
}

int64_t udpDropsFromTable(const std::string& table, const std::set<uint64_t>& inodes) {
  std::istringstream lines(table);
  std::string line;
  std::getline(lines, line);  // the header
  int64_t drops = 0;
  while (std::getline(lines, line)) {
    // sl local rem st tx:rx tr:when retrnsmt uid timeout inode ref pointer drops
    std::istringstream fields(line);
    std::vector<std::string> f;
    for (std::string w; fields >> w && f.size() < 16;) f.push_back(w);
    if (f.size() < 13) continue;
    char* end = nullptr;
    const unsigned long long inode = std::strtoull(f[9].c_str(), &end, 10);
    if (end == f[9].c_str() || *end != '\0' || inodes.count(inode) == 0) continue;
    const long long d = std::strtoll(f[12].c_str(), &end, 10);
    if (end == f[12].c_str() || *end != '\0' || d < 0) continue;
    drops += d;
  }
  return drops;
}

int64_t ownUdpReceiveDrops() {
  const std::set<uint64_t> inodes = ownSocketInodes();
  int64_t total = 0;
  bool read_any = false;
  for (const char* path : {"/proc/self/net/udp", "/proc/self/net/udp6"}) {
    std::ifstream in(path);
    if (!in) continue;
    std::stringstream text;
    text << in.rdbuf();
    total += udpDropsFromTable(text.str(), inodes);
    read_any = true;
  }
  return read_any ? total : -1;
}

}  // namespace glint::recorder
