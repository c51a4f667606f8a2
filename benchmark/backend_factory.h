#pragma once

#include <filesystem>

#include "benchmark/method_manifest.h"
#include "benchmark/runner.h"

namespace vo {

// The factory for a manifest's backend. Checks everything the method needs
// (environment variables, library and command paths) before any work and
// throws InputError saying exactly what is missing and how to provide it.
// A shared library is loaded and an external process started once here
// (its handshake done), so a method that cannot start stops the run before
// any work with its own message. Predictions methods get an empty factory.
// `log`: where external processes' stderr goes (appended; empty: nowhere).
BackendFactory MakeBackendFactory(const MethodManifest& method, const std::filesystem::path& log = {});

}  // namespace vo
