#include "benchmark/backend_factory.h"

#include <filesystem>
#include <memory>
#include <mutex>

#include "benchmark/backends/classical_backend.h"
#include "benchmark/backends/oracle_backend.h"
#include "benchmark/backends/process_backend.h"
#include "benchmark/backends/shared_library_backend.h"
#include "util/input_error.h"

namespace vo {
namespace {

namespace fs = std::filesystem;

// Manifest options (JSON scalars) as the key=value map the backends parse.
std::map<std::string, std::string> OptionMap(const MethodManifest& m) {
  std::map<std::string, std::string> out;
  for (const auto& [key, value] : m.options.items()) {
    if (value.is_string()) {
      out[key] = value.get<std::string>();
    } else if (value.is_number() || value.is_boolean()) {
      out[key] = value.dump();
    } else {
      throw InputError(m.file.string() + ": option '" + key + "' must be a string, number or boolean");
    }
  }
  return out;
}

fs::path RelativeToManifest(const MethodManifest& m, const std::string& path) {
  const fs::path p(ExpandEnvironment(path, m));
  return p.is_absolute() ? p : m.file.parent_path() / p;
}

}  // namespace

BackendFactory MakeBackendFactory(const MethodManifest& m, const fs::path& log) {
  if (m.kind == MethodKind::kPredictions) return {};  // files produced elsewhere: the method's own needs do not apply
  for (const auto& [var, what] : m.requires_env) ExpandEnvironment("${" + var + "}", m);
  if (m.kind == MethodKind::kBuiltin) {
    if (m.builtin == "oracle") {
      const OracleOptions options = ParseOracleOptions(OptionMap(m), m.file.string());
      return [options] { return MakeOracleBackend(options); };
    }
    if (m.builtin == "classical" || m.builtin == "classical-metric") {
      const bool metric = m.builtin == "classical-metric";
      // The manifest decides the scoring (alignment); it must say what the backend delivers.
      const TranslationScale delivers = metric ? TranslationScale::kMetric : TranslationScale::kUpToScale;
      if (m.translation != delivers) {
        throw InputError(m.file.string() + ": translation '" + ToString(m.translation) + "' for builtin '" +
                         m.builtin + "'; expected " + ToString(delivers));
      }
      const ClassicalOptions options = ParseClassicalOptions(OptionMap(m), m.file.string(), metric);
      return [options]() -> std::unique_ptr<Backend> { return MakeClassicalBackend(options); };
    }
    throw InputError(m.file.string() + ": builtin '" + m.builtin + "'; expected oracle, classical or classical-metric");
  }
  if (m.kind == MethodKind::kSharedLibrary) {
    const fs::path library = RelativeToManifest(m, m.library);
    std::error_code ec;
    if (!fs::is_regular_file(library, ec)) {
      throw InputError(m.file.string() + ": library " + library.string() + " does not exist");
    }
    const std::string config = m.options.dump();
    LoadSharedLibraryBackend(library, config);  // fail now (symbols, ABI version) rather than per sequence
    return [library, config] { return LoadSharedLibraryBackend(library, config); };
  }
  if (m.kind == MethodKind::kProcess) {
    std::vector<std::string> argv;
    for (const std::string& arg : m.command) argv.push_back(ExpandEnvironment(arg, m));
    for (std::size_t i = 1; i < argv.size(); ++i) {
      // Scripts and checkpoints the manifest names must exist before any work.
      const fs::path p(argv[i]);
      std::error_code ec;
      if (p.is_absolute() && !fs::exists(p, ec) && argv[i - 1].rfind("--", 0) == 0) {
        throw InputError("method " + m.name + ": " + argv[i - 1] + " " + argv[i] + " does not exist");
      }
    }
    ProcessOptions options;
    options.name = m.name;
    options.expected_scale = m.translation;
    options.frame_timeout = std::chrono::milliseconds(static_cast<std::int64_t>(m.frame_timeout_s * 1000));
    options.sequence_timeout = std::chrono::milliseconds(static_cast<std::int64_t>(m.sequence_timeout_s * 1000));
    options.working_directory = m.file.parent_path();
    options.stderr_log = log.empty() ? log : fs::absolute(log);
    // Start the method once now: a child that cannot start (its own checks
    // fail, an import is missing, the handshake is wrong) stops the run
    // before any work with the child's message. The first sequence then uses
    // this child, so a model is not loaded twice.
    auto first = std::make_shared<std::unique_ptr<Backend>>();
    try {
      *first = StartProcessBackend(argv, options);
    } catch (const BackendError& e) {
      throw InputError("method " + m.name + " did not start (" + ToString(e.kind()) + "): " + e.what());
    }
    auto mutex = std::make_shared<std::mutex>();
    return [argv, options, first, mutex]() -> std::unique_ptr<Backend> {
      {
        std::lock_guard<std::mutex> lock(*mutex);
        if (*first) return std::move(*first);
      }
      return StartProcessBackend(argv, options);
    };
  }
  throw InputError(m.file.string() + ": kind '" + ToString(m.kind) + "' has no backend");
}

}  // namespace vo
