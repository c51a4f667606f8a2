#pragma once

#include <filesystem>

#include "benchmark/method_manifest.h"
#include "benchmark/runner.h"

namespace vo {

// The factory for a manifest's backend. Checks everything the method needs
// (environment variables, library and command paths) before any work and
// throws InputError saying exactly what is missing and how to provide it.
// Predictions methods get an empty factory.
// `log`: where external processes' stderr goes (appended; empty: nowhere).
BackendFactory MakeBackendFactory(const MethodManifest& method, const std::filesystem::path& log = {});

}  // namespace vo
