#include "loaders/dataset_paths.h"

#include <cstdlib>

#include "util/input_error.h"

namespace vo {
namespace {

bool IsInside(const std::filesystem::path& root, const std::filesystem::path& path) {
  auto r = root.begin();
  auto p = path.begin();
  for (; r != root.end(); ++r, ++p) {
    if (r->empty()) continue;  // trailing separator
    if (p == path.end() || *r != *p) return false;
  }
  return true;
}

}  // namespace

std::filesystem::path ResolveInsideRoot(const std::filesystem::path& root, const std::string& relative,
                                        const std::string& origin) {
  namespace fs = std::filesystem;
  if (relative.empty()) throw InputError(origin + ": empty path; expected a path relative to the dataset root");
  if (relative.find('\0') != std::string::npos) throw InputError(origin + ": path contains a NUL byte");
  const fs::path rel(relative);
  if (rel.is_absolute()) {
    throw InputError(origin + ": path '" + relative + "' is absolute; expected a path relative to the dataset root");
  }
  std::error_code ec;
  const fs::path canonical_root = fs::weakly_canonical(root, ec);
  if (ec) throw InputError(root.string() + ": cannot resolve the dataset root (" + ec.message() + ")");
  // weakly_canonical follows every symlink that exists and normalises "..".
  const fs::path resolved = fs::weakly_canonical(canonical_root / rel, ec);
  if (ec) throw InputError(origin + ": cannot resolve '" + relative + "' (" + ec.message() + ")");
  if (!IsInside(canonical_root, resolved)) {
    throw InputError(origin + ": path '" + relative + "' resolves to " + resolved.string() +
                     ", outside the dataset root " + canonical_root.string());
  }
  return resolved;
}

std::filesystem::path UserCacheDir() {
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg != nullptr && *xdg == '/') {
    return std::filesystem::path(xdg) / "vo-bench";
  }
  if (const char* home = std::getenv("HOME"); home != nullptr && *home == '/') {
    return std::filesystem::path(home) / ".cache" / "vo-bench";
  }
  return {};
}

std::uint64_t Fnv1a64(std::string_view text) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (char c : text) h = (h ^ static_cast<unsigned char>(c)) * 0x100000001b3ull;
  return h;
}

}  // namespace vo
