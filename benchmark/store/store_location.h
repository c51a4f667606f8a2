#pragma once

// Where a results store lives: a SQLite file path, or a PostgreSQL URL
// (postgresql://[user[:password]@][host][:port][/database][?key=value...],
// as libpq reads it). The password never leaves this process in clear:
// every message, every printed line and everything stored about the store
// goes through MaskPassword.

#include <string>

namespace vo::store {

// postgresql:// or postgres://
bool IsPostgresUrl(const std::string& location);

// The location with any password replaced by "***": the user-info password
// of a URL (user:secret@host, whatever the scheme, so that a mistyped one is
// masked too) and a password=... query parameter. Text without "://" is
// returned as it is.
std::string MaskPassword(const std::string& location);

// Whether the URL carries a password (in its user info or as ?password=).
bool HasPassword(const std::string& location);

// `text` with every occurrence of the URL's password (as written and
// percent-decoded) replaced by "***", for engine messages that might echo it.
std::string RedactPassword(const std::string& text, const std::string& location);

}  // namespace vo::store
