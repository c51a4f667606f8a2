#pragma once

#include <memory>
#include <string>

#include "benchmark/store/sql_connection.h"

namespace vo::store {

// A PostgreSQL database named by a postgresql:// URL (libpq's syntax; a
// password may also come from PGPASSWORD or ~/.pgpass, as for psql). Throws
// StoreError with one line, the URL's password masked, when the server is
// unreachable, refuses the connection or the credentials.
std::unique_ptr<Connection> OpenPostgres(const std::string& url);

}  // namespace vo::store
