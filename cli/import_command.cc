#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>

#include <CLI/CLI.hpp>

#include "cli/arguments.h"
#include "cli/commands.h"
#include "benchmark/results_store.h"
#include "util/input_error.h"
#include "util/output_file.h"
#include "util/terminal_text.h"
#include "benchmark/results_import.h"

namespace vo::cli {

int RunImport(int argc, char** argv) {
  CLI::App app{"Store per-sequence results computed elsewhere (a paper's published files) as an imported run, one per "
               "dataset, so that `vo-bench report` ranks them next to measured runs.",
               argv[0]};
  std::string format_name, path, db = "vo-bench.db";
  ImportOptions options;
  app.add_option("format", format_name, "csv, json or zerovo")->required();
  app.add_option("path", path, "the file (csv, json, zerovo) or folder of per-dataset files (zerovo)")->required();
  app.add_option("--method", options.method, "method name to store the results under")->required();
  app.add_option("--dataset", options.dataset, "dataset name (overrides the file's dataset column or name)");
  app.add_option("--db", db, "results store (SQLite)")->capture_default_str();
  if (const std::optional<int> exit = ParseArguments(app, argc, argv)) return *exit;
  const std::optional<ImportFormat> format = ParseImportFormat(format_name);
  if (!format) throw InputError("import format " + format_name + ": expected csv, json or zerovo");
  if (options.method.empty()) throw InputError("--method: expected a non-empty method name");
  if (!std::filesystem::exists(path)) throw InputError(path + ": no such file or folder");
  std::vector<ImportedSequence> sequences;
  switch (*format) {
    case ImportFormat::kCsv: sequences = ReadImportCsv(path, options); break;
    case ImportFormat::kJson: sequences = ReadImportJson(path, options); break;
    case ImportFormat::kZerovo: sequences = ReadImportZerovo(path, options); break;
  }
  if (sequences.empty()) throw InputError(path + ": no results found; expected at least one sequence");
  CheckImported(sequences, path);
  // Opened only once the input is known to be good. A new store is filled
  // under a temporary name and appears only when the import is complete: a
  // failure (a full disk) leaves no store file behind.
  namespace fs = std::filesystem;
  std::error_code ec;
  const bool new_store = !fs::exists(db, ec) && !fs::is_symlink(db, ec);
  const fs::path target = new_store ? TemporarySibling(db) : fs::path(db);
  const auto remove_staged = [&] {
    for (const char* suffix : {"", "-wal", "-shm", "-journal"}) fs::remove(target.string() + suffix, ec);
  };
  ImportSummary summary;
  try {
    try {
      ResultsStore store(target, new_store ? ResultsStore::OpenMode::kInPlace : ResultsStore::OpenMode::kCreate);
      summary = StoreImported(store, sequences, options, format_name, fs::absolute(path).string());
    } catch (const StoreError& e) {
      if (!new_store) throw;
      throw StoreError(db + ": cannot create the results store; nothing was written (" + e.what() + ")");
    }
    if (new_store && ::link(target.c_str(), db.c_str()) != 0) {
      throw StoreError(db + ": cannot create the results store: " + std::strerror(errno) +
                       (errno == EEXIST ? " (another process created it meanwhile; import again)" : ""));
    }
  } catch (...) {
    if (new_store) remove_staged();
    throw;
  }
  if (new_store) remove_staged();
  for (std::size_t i = 0; i < summary.run_ids.size(); ++i) {
    std::printf("run %lld: %s on %s imported\n", static_cast<long long>(summary.run_ids[i]),
                EscapeControlCharacters(options.method).c_str(), EscapeControlCharacters(summary.datasets[i]).c_str());
  }
  std::printf("%zu sequences imported into %s\n", summary.sequences, EscapeControlCharacters(db).c_str());
  return kExitOk;
}

}  // namespace vo::cli
