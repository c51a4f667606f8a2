#pragma once

// Fresh results stores on either engine for the store's tests. PostgreSQL
// stores are databases on the throwaway server that
// tests/cluster/with_postgres.sh starts (CTest label `postgres`); without
// it the PostgreSQL cases skip, saying so.

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "tests/support/fixtures.h"

namespace vo::testing {

inline std::string PostgresTestUrl() {
  const char* url = std::getenv("VO_BENCH_TEST_POSTGRES_URL");
  return url != nullptr ? url : "";
}

// A new empty database on the test server, as a URL (no password in it:
// PGPASSFILE holds it); "" when there is no server or the database cannot
// be created.
inline std::string FreshPostgresDatabase(const std::string& name) {
  const char* admin = std::getenv("VO_BENCH_TEST_POSTGRES_ADMIN_URL");
  const std::string base = PostgresTestUrl();
  if (admin == nullptr || base.empty()) return "";
  static int counter = 0;
  const std::string db = name + "_" + std::to_string(::getpid()) + "_" + std::to_string(++counter);
  const std::string command = "psql -q '" + std::string(admin) + "' -c 'CREATE DATABASE " + db + "' > /dev/null";
  if (std::system(command.c_str()) != 0) return "";
  return base.substr(0, base.rfind('/') + 1) + db;
}

// Runs SQL on a test database through psql; true on success.
inline bool PsqlExecute(const std::string& url, const std::string& sql) {
  const std::string command = "psql -q '" + url + "' -c \"" + sql + "\" > /dev/null";
  return std::system(command.c_str()) == 0;
}

}  // namespace vo::testing

#define VO_SKIP_WITHOUT_POSTGRES()                                                                        \
  do {                                                                                                    \
    if (::vo::testing::PostgresTestUrl().empty()) {                                                       \
      GTEST_SKIP() << "VO_BENCH_TEST_POSTGRES_URL is not set: the CTest label `postgres` runs this case " \
                      "against a throwaway server (tests/cluster/with_postgres.sh)";                     \
    }                                                                                                     \
  } while (0)
