#include <cstdio>
#include <filesystem>
#include <string>

#include <CLI/CLI.hpp>

#include "cli/arguments.h"
#include "cli/commands.h"
#include "benchmark/results_store.h"
#include "util/input_error.h"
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
  app.add_option("--db", db, "results store: a SQLite file or a PostgreSQL URL")->capture_default_str();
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
  // Opened only once the input is known to be good. A new store file is
  // filled under a temporary name and appears only when the import is
  // complete: a failure (a full disk) leaves no store file behind.
  ImportSummary summary;
  ResultsStore::Write(db, [&](ResultsStore& store) {
    summary = StoreImported(store, sequences, options, format_name, std::filesystem::absolute(path).string());
  });
  for (std::size_t i = 0; i < summary.run_ids.size(); ++i) {
    std::printf("run %lld: %s on %s imported\n", static_cast<long long>(summary.run_ids[i]),
                EscapeControlCharacters(options.method).c_str(), EscapeControlCharacters(summary.datasets[i]).c_str());
  }
  std::printf("%zu sequences imported into %s\n", summary.sequences,
              EscapeControlCharacters(DescribeStoreLocation(db)).c_str());
  return kExitOk;
}

}  // namespace vo::cli
