#include "tests/support/fixtures.h"

#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>

namespace vo::testing {

std::filesystem::path FixturesDir() {
  namespace fs = std::filesystem;
  if (const char* env = std::getenv("VO_BENCH_FIXTURES"); env != nullptr && *env != '\0') {
    std::error_code ec;
    if (fs::is_directory(env, ec)) return fs::path(env);
    return {};
  }
  std::error_code ec;
  if (fs::is_directory(VO_BENCH_DEFAULT_FIXTURES, ec)) return fs::path(VO_BENCH_DEFAULT_FIXTURES);
  return {};
}

std::filesystem::path MakeTempDir(const std::string& name) {
  namespace fs = std::filesystem;
  std::random_device device;
  const fs::path dir = fs::temp_directory_path() /
                       ("vo_bench_test_" + name + "_" + std::to_string(device()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string ReadFileText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void WriteFileText(const std::filesystem::path& path, const std::string& text) {
  std::filesystem::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << text;
}

}  // namespace vo::testing
