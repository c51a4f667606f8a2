#include "benchmark/results_store.h"

#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sqlite3.h>

#include "tests/support/fixtures.h"
#include "util/input_error.h"

namespace vo {
namespace {

namespace fs = std::filesystem;

TEST(ResultsStore, RejectsAFileThatIsNotAStoreAndANewerSchema) {
  const fs::path dir = testing::MakeTempDir("store_bad");
  std::ofstream(dir / "junk.db") << "this is not sqlite, just text that is long enough to have a header........";
  EXPECT_THROW(ResultsStore(dir / "junk.db"), InputError);
  {
    ResultsStore store(dir / "new.db");
  }
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open((dir / "new.db").c_str(), &raw), SQLITE_OK);
  sqlite3_exec(raw, "PRAGMA user_version = 99", nullptr, nullptr, nullptr);
  sqlite3_close(raw);
  try {
    ResultsStore store(dir / "new.db");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("schema version 99 is newer"));
  }
}

}  // namespace
}  // namespace vo
