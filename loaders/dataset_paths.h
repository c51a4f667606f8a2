#pragma once

#include <filesystem>
#include <string>

namespace vo {

// Resolves `relative` (a path read from dataset metadata) against `root` and
// returns the absolute, symlink-resolved result. Throws InputError naming
// `origin` (file and field the path came from) when the path is absolute,
// escapes the root through "..", or resolves through a symlink to a place
// outside the root. The target need not exist.
std::filesystem::path ResolveInsideRoot(const std::filesystem::path& root, const std::string& relative,
                                        const std::string& origin);

}  // namespace vo
