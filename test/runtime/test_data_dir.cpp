// runtime/data_dir.hpp: the data folder found in order -- the environment variable when set and
// not empty, then PREFIX/share/glint/<what> beside the running executable when that folder
// exists, else the build tree's fallback.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "runtime/data_dir.hpp"

namespace fs = std::filesystem;
using glint::runtime::dataDir;
using glint::runtime::installShareDir;

namespace {
constexpr const char* kVar = "GLINT_TEST_DATA_DIR_ENV_UNDER_TEST";
struct EnvGuard {
  ~EnvGuard() { ::unsetenv(kVar); }
};
}  // namespace

TEST(DataDir, InstallShareDirIsBesideTheExecutablesFolder) {
  // The test runs from the build's bin folder: PREFIX is its parent.
  const fs::path bin = fs::canonical(GLINT_BIN_DIR);
  EXPECT_EQ(fs::path(installShareDir()), bin.parent_path() / "share" / "glint");
}

TEST(DataDir, EnvironmentVariableWins) {
  EnvGuard g;
  ::setenv(kVar, "/somewhere/else", 1);
  EXPECT_EQ(dataDir(kVar, "config", "/build/tree/config"), "/somewhere/else");
}

TEST(DataDir, EmptyEnvironmentVariableIsIgnored) {
  EnvGuard g;
  ::setenv(kVar, "", 1);
  EXPECT_EQ(dataDir(kVar, "no-such-data-folder", "/build/tree/x"), "/build/tree/x");
}

TEST(DataDir, FallbackWhenNoInstalledFolder) {
  ::unsetenv(kVar);
  EXPECT_EQ(dataDir(kVar, "no-such-data-folder-" + std::to_string(::getpid()), "/build/tree/y"), "/build/tree/y");
}

TEST(DataDir, InstalledFolderBeatsTheFallbackButNotTheEnvironment) {
  ::unsetenv(kVar);
  const std::string what = "data-dir-test-" + std::to_string(::getpid());
  const fs::path share = fs::path(installShareDir()) / what;
  std::error_code ec;
  const bool share_existed = fs::exists(installShareDir());
  ASSERT_TRUE(fs::create_directories(share, ec)) << share << ": " << ec.message();
  EXPECT_EQ(dataDir(kVar, what, "/build/tree/z"), share.string());
  {
    EnvGuard g;
    ::setenv(kVar, "/from/env", 1);
    EXPECT_EQ(dataDir(kVar, what, "/build/tree/z"), "/from/env");
  }
  // A file of that name is not a folder: the fallback.
  fs::remove(share);
  { std::FILE* f = std::fopen(share.c_str(), "w"); ASSERT_NE(f, nullptr); std::fclose(f); }
  EXPECT_EQ(dataDir(kVar, what, "/build/tree/z"), "/build/tree/z");
  fs::remove(share);
  if (!share_existed) {
    fs::remove(installShareDir(), ec);                        // share/glint, if now empty
    fs::remove(fs::path(installShareDir()).parent_path(), ec);  // share/, if now empty
  }
}
