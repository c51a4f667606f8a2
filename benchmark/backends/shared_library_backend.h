#pragma once

// A backend in a shared library implementing the C ABI of plugin_abi.h,
// loaded with dlopen at run time.

#include <filesystem>
#include <memory>
#include <string>

#include "benchmark/backend.h"

namespace vo {

// Opens `library` (RTLD_NOW | RTLD_LOCAL), resolves vo_bench_plugin_v1, checks
// the table (ABI version, size, every function present) and creates one
// handle with `config_json` (a JSON object as text; "{}" when empty). Throws
// InputError naming the library for a missing file, a library dlopen refuses,
// a missing entry symbol or an ABI version mismatch, and BackendError(kError)
// when the plugin's create() fails (with the plugin's message).
// Each call makes an independent handle; the library stays loaded while any
// backend made from it exists.
std::unique_ptr<Backend> LoadSharedLibraryBackend(const std::filesystem::path& library,
                                                  const std::string& config_json = "{}");

}  // namespace vo
