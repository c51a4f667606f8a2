#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cli/arguments.h"
#include "cli/commands.h"
#include "benchmark/results_store.h"
#include "util/did_you_mean.h"
#include "util/input_error.h"
#include "util/output_file.h"
#include "util/terminal_text.h"
#include "reports/report.h"

namespace vo::cli {
namespace {

namespace fs = std::filesystem;

// "a,b" and repeated options alike.
std::vector<std::string> SplitCommas(const std::vector<std::string>& values) {
  std::vector<std::string> out;
  for (const std::string& v : values) {
    std::size_t start = 0;
    while (start <= v.size()) {
      const std::size_t comma = v.find(',', start);
      const std::string item = v.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
      if (!item.empty()) out.push_back(item);
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
  }
  return out;
}

void CheckKnown(const std::vector<std::string>& wanted, const std::vector<std::string>& known, const char* option) {
  for (const std::string& w : wanted) {
    if (std::find(known.begin(), known.end(), w) != known.end()) continue;
    throw OptionError(option, w, "no run of that name in the store; " +
                                     (known.empty() ? std::string("the store has no runs") : ExpectedNames(w, known)));
  }
}

}  // namespace

int RunReport(int argc, char** argv) {
  CLI::App app{"Leaderboard (the paper's Table 1 layout), condition breakdown, per-sequence tables and plots from a "
               "results store.",
               argv[0]};
  std::string db = "vo-bench.db", protocol_name = "zerovo", format_name, out, metric = "ate";
  std::vector<std::string> datasets, methods, by, by_frames;
  bool sequences = false;
  std::size_t max_plots = 12;
  app.add_option("--db", db, "results store to read: a SQLite file or a PostgreSQL URL")->capture_default_str();
  app.add_option("--protocol", protocol_name, "aggregation: zerovo (per-sequence means) or kitti (pooled segments)")
      ->capture_default_str();
  app.add_option("--format", format_name, "md, tex, html, csv or json (default: from the --out extension, else md)");
  app.add_option("--datasets", datasets, "only these datasets, in this order (comma-separated or repeated)");
  app.add_option("--methods", methods, "only these methods, in this order (comma-separated or repeated)");
  app.add_option("--out", out, "write here instead of standard output");
  app.add_option("--by", by,
                 "condition breakdown over these sequence tags (TAG[,TAG]: one column per value combination); "
                 "repeat --by for separate breakdowns");
  app.add_option("--by-frames", by_frames,
                 "frame-level breakdown over this tag (a frame tag such as glare or time_of_day, a sequence tag, or "
                 "condition): ATE within spans of frames carrying each value and t_err by the share of a segment's "
                 "frames carrying it; repeat for several tags");
  app.add_option("--metric", metric, "metric of the condition breakdown: ate, t_err, r_err or s_err")->capture_default_str();
  app.add_flag("--sequences", sequences, "per-sequence tables too (always in html)");
  AddCount(app, "--max-plots", max_plots, "html: sequences per dataset with a trajectory plot", 0, 100000,
           "each plot embeds a trajectory in the page");
  if (const std::optional<int> exit = ParseArguments(app, argc, argv)) return *exit;
  reports::ReportOptions options;
  options.leaderboard.protocol = FindProtocol(protocol_name);
  if (options.leaderboard.protocol == nullptr) {
    throw OptionError("--protocol", protocol_name, "unknown protocol; " + ExpectedNames(protocol_name, ProtocolNames()));
  }
  // The --out extension names the format; one that names none (x.pdf, x.docx)
  // is refused rather than filled with Markdown.
  const std::vector<std::string> formats = {"md", "tex", "html", "csv", "json"};
  std::optional<reports::Format> from_extension;
  if (!out.empty()) {
    const std::string ext = CanonicalName(fs::path(out).extension().string());
    from_extension = ext == ".md" || ext == ".markdown" ? std::optional(reports::Format::kMarkdown)
                                                        : reports::ParseFormat(ext.empty() ? "" : ext.substr(1));
    if (!from_extension && format_name.empty()) {
      throw OptionError("--out", out,
                        "vo-bench writes md, tex, html, csv or json reports, chosen by the extension (.md, .tex, "
                        ".html, .csv, .json) or --format" +
                            std::string(ext == ".pdf" ? "; for a PDF, write .tex and run pdflatex, or print the .html" : ""));
    }
  }
  if (format_name.empty()) format_name = from_extension ? "" : "md";
  const std::optional<reports::Format> format =
      format_name.empty() ? from_extension : reports::ParseFormat(format_name);
  if (!format) throw OptionError("--format", format_name, ExpectedNames(format_name, formats));
  if (from_extension && *from_extension != *format) {
    throw OptionError("--out", out, "the extension says one format and --format " + format_name +
                                        " another; expected them to agree");
  }
  if (!out.empty() && !from_extension && fs::path(out).has_extension()) {
    throw OptionError("--out", out, "the extension names no report format; expected ." + format_name +
                                        " (or no extension) with --format " + format_name);
  }
  options.metric = reports::MetricOption(metric);
  options.by_tags = SplitCommas(by);
  for (const std::string& group : by) options.breakdowns.push_back(SplitCommas({group}));
  options.by_frames = SplitCommas(by_frames);
  options.sequences = sequences || *format == reports::Format::kHtml;
  options.max_plotted_sequences = max_plots;
  options.leaderboard.datasets = SplitCommas(datasets);
  options.leaderboard.methods = SplitCommas(methods);
  // A report never creates a store: a missing one is named as missing, a
  // directory or a FIFO as what it is (ResultsStore).
  std::error_code ec;
  if (!IsStoreUrl(db) && !fs::exists(db, ec)) {
    throw InputError("--db " + DescribeStoreLocation(db) + ": no such results store");
  }

  ResultsStore store(db);
  std::vector<std::string> known_methods, known_datasets;
  for (const RunRecord& r : store.Runs()) {
    if (std::find(known_methods.begin(), known_methods.end(), r.method) == known_methods.end()) known_methods.push_back(r.method);
    if (std::find(known_datasets.begin(), known_datasets.end(), r.dataset) == known_datasets.end()) known_datasets.push_back(r.dataset);
  }
  CheckKnown(options.leaderboard.methods, known_methods, "--methods");
  CheckKnown(options.leaderboard.datasets, known_datasets, "--datasets");

  const reports::ReportDocument document = reports::BuildReport(store, options, *format == reports::Format::kHtml);
  const std::string text = reports::Render(document, *format);
  if (out.empty()) {
    std::fwrite(text.data(), 1, text.size(), stdout);
    return kExitOk;
  }
  WriteFileAtomically(out, text);  // whole or not at all, with the system's reason
  std::fprintf(stderr, "vo-bench report: %zu methods x %zu datasets (%zu runs) under %s written to %s\n",
               document.leaderboard.methods.size(), document.leaderboard.datasets.size(),
               document.leaderboard.runs.size(), document.leaderboard.protocol->Id().c_str(),
               EscapeControlCharacters(out).c_str());
  return kExitOk;
}

}  // namespace vo::cli
