#pragma once

#include <filesystem>
#include <string>

namespace vo::testing {

// The shared real-data folder (../shared/fixtures next to the repository), or
// an empty path when it is absent; tests that need it call
// VO_SKIP_WITHOUT_FIXTURES() first.
std::filesystem::path FixturesDir();

// A fresh empty directory under the test's temporary root, removed with it.
std::filesystem::path MakeTempDir(const std::string& name);

// The whole of a file as bytes ("" when it cannot be read), and a file
// written with `text` (its folders created): for tests that edit datasets.
std::string ReadFileText(const std::filesystem::path& path);
void WriteFileText(const std::filesystem::path& path, const std::string& text);

}  // namespace vo::testing

#define VO_SKIP_WITHOUT_FIXTURES()                                                          \
  do {                                                                                      \
    if (::vo::testing::FixturesDir().empty()) {                                             \
      GTEST_SKIP() << "../shared/fixtures is absent: skipping the real-data check";         \
    }                                                                                       \
  } while (0)
