// libFuzzer target for the importers of published results (csv, json, the
// ZeroVO per-dataset files): the first byte picks the format, the rest is the
// file. Any input must give sequences whose every value keeps its metric's
// range, or an InputError naming the file and what it refused.
#include <cstdint>
#include <string>

#include "benchmark/results_import.h"
#include "tests/fuzz/scratch_file.h"
#include "util/input_error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  namespace fs = std::filesystem;
  static const fs::path csv = vo::fuzz::ScratchDir() / "results.csv";
  static const fs::path json = vo::fuzz::ScratchDir() / "results.json";
  static const fs::path zerovo = vo::fuzz::ScratchDir() / "KITTI.json";
  const int chosen = data[0] % 3;
  const fs::path& file = chosen == 0 ? csv : chosen == 1 ? json : zerovo;
  if (!vo::fuzz::WriteScratch(file, vo::fuzz::AsText(data + 1, size - 1))) return 0;
  vo::ImportOptions options;
  options.method = "fuzz";
  options.dataset = chosen == 2 ? "" : "kitti";
  try {
    const std::vector<vo::ImportedSequence> sequences = chosen == 0   ? vo::ReadImportCsv(file, options)
                                                        : chosen == 1 ? vo::ReadImportJson(file, options)
                                                                      : vo::ReadImportZerovo(file, options);
    for (const vo::ImportedSequence& s : sequences) {
      for (const vo::MetricDefinition* m : vo::HeadlineMetrics()) {
        const std::optional<double>& value = s.scores.*(m->field);
        if (value && !vo::MetricRangeViolation(*m, *value).empty()) __builtin_trap();
      }
    }
    vo::CheckImported(sequences, file.string());
  } catch (const vo::InputError&) {
  }
  return 0;
}
