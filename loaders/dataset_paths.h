#pragma once

// Where derived files of datasets go, and the hash that names them. The
// containment rule for paths inside a dataset is util/input_file.h.

#include <cstdint>
#include <filesystem>
#include <string_view>

namespace vo {

// Where derived files of datasets go when not beside them (the nuScenes index
// of a read-only tables folder, condition tags): $XDG_CACHE_HOME/vo-bench,
// else $HOME/.cache/vo-bench; empty when neither is an absolute path.
std::filesystem::path UserCacheDir();

// 64-bit FNV-1a: a hash that is the same on every platform and run, for
// cache file names derived from paths and ids.
std::uint64_t Fnv1a64(std::string_view text);

}  // namespace vo
