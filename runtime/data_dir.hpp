// Where glint's data (scenarios, camera calibrations, plot scripts) is found at run time, so that
// an installed tree works wherever its prefix lies (/usr from the .deb, /opt/glint, a folder a
// .deb was unpacked into): PREFIX/bin/glint-x finds PREFIX/share/glint/<what>. Order:
//   1. the environment variable, when set (GLINT_CONFIG_DIR, GLINT_SCRIPTS_DIR);
//   2. <folder of the running executable>/../share/glint/<what>, when that folder exists;
//   3. the build tree's fallback, compiled in (the source folder), so build/bin/* keep working.
// Header-only, no LCM: the simulator's library and the tools share it.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>

namespace glint::runtime {

// PREFIX/share/glint for the running executable PREFIX/bin/x ("" when it cannot be read).
inline std::string installShareDir() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec || exe.empty()) return {};
  return (exe.parent_path().parent_path() / "share" / "glint").string();
}

// The data folder `what` (e.g. "config"), per the order above.
inline std::string dataDir(const char* env_var, const std::string& what, const std::string& build_tree_dir) {
  if (const char* env = std::getenv(env_var); env != nullptr && *env != '\0') return env;
  const std::string share = installShareDir();
  std::error_code ec;
  if (!share.empty() && std::filesystem::is_directory(share + "/" + what, ec)) return share + "/" + what;
  return build_tree_dir;
}

}  // namespace glint::runtime
