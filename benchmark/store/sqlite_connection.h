#pragma once

#include <memory>
#include <string>

#include "benchmark/store/sql_connection.h"

namespace vo::store {

// A SQLite file: WAL journal (readers never wait for the writer, one writer
// at a time), a busy timeout so that concurrent writers queue instead of
// failing, foreign keys on. Throws StoreError naming the file when it cannot
// be opened or is not a SQLite database.
std::unique_ptr<Connection> OpenSqlite(const std::string& path);

}  // namespace vo::store
