#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace vo {

// Resolves `relative` (a path read from dataset metadata) against `root` and
// returns the absolute, symlink-resolved result. Throws InputError naming
// `origin` (file and field the path came from) when the path is absolute,
// escapes the root through "..", or resolves through a symlink to a place
// outside the root. The target need not exist.
std::filesystem::path ResolveInsideRoot(const std::filesystem::path& root, const std::string& relative,
                                        const std::string& origin);

// Where derived files of datasets go when not beside them (the nuScenes index
// of a read-only tables folder, condition tags): $XDG_CACHE_HOME/vo-bench,
// else $HOME/.cache/vo-bench; empty when neither is an absolute path.
std::filesystem::path UserCacheDir();

// 64-bit FNV-1a: a hash that is the same on every platform and run, for
// cache file names derived from paths and ids.
std::uint64_t Fnv1a64(std::string_view text);

}  // namespace vo
