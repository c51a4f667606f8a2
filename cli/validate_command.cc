// `vo-bench validate PATH`: every check a dataset builder needs before anyone
// trains or evaluates on a dataset. Exit 0 when there is no error (warnings
// allowed), 1 when there is one.

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "cli/arguments.h"
#include "cli/commands.h"
#include "gta_capture_format/capture_io.h"
#include "gta_capture_format/validator.h"
#include "loaders/conditions/inferred_tags.h"
#include "loaders/conditions/tag_cache.h"
#include "loaders/loader.h"
#include "loaders/sequence_validation.h"
#include "metrics/evaluation_json.h"
#include "util/did_you_mean.h"
#include "util/input_error.h"
#include "util/terminal_text.h"

namespace vo::cli {
namespace {

namespace fs = std::filesystem;

struct Finding {
  std::string sequence;  // "" for dataset-level issues
  ValidationIssue issue;
};

ValidationIssue IssueFromError(const InputError& e) {
  // The message already starts with "FILE:LINE:" when the error names them.
  return {IssueSeverity::kError, e.file(), e.line(), -1, e.what()};
}

// One printed line; dataset strings in it (ids, paths, tag values) may hold
// control characters, escaped here (util/terminal_text.h).
std::string IssueLine(const Finding& f) {
  const ValidationIssue& i = f.issue;
  std::string line = i.severity == IssueSeverity::kError ? "error" : "warning";
  if (!f.sequence.empty()) line += " [" + f.sequence + "]";
  return EscapeControlCharacters(line + " " + IssueText(i));
}

// Where the dataset's labels and the tags measured on its frames disagree
// (warnings), and frames the tagger could not read (errors).
std::vector<ValidationIssue> InferredTagIssues(const Sequence& sequence, conditions::InferredTagsMode mode,
                                               const fs::path& cache_dir) {
  std::vector<ValidationIssue> issues;
  std::optional<conditions::SequenceConditions> c;
  try {
    c = conditions::ConditionsFor(sequence, mode, cache_dir);
  } catch (const InputError& e) {
    issues.push_back({IssueSeverity::kWarning, "", 0, -1,
                      std::string("inferred tags not compared: ") + e.what() + " (vo-bench tag --recompute rewrites it)"});
    return issues;
  }
  if (!c) return issues;
  for (const conditions::LabelCheck& check : conditions::CompareWithLabels(sequence.tags, *c)) {
    issues.push_back({IssueSeverity::kWarning, "", 0, -1, "tags: " + check.message});
  }
  for (const conditions::FrameConditions& f : c->frames) {
    if (!f.error.empty()) issues.push_back({IssueSeverity::kError, "", 0, f.frame, f.error});
  }
  return issues;
}

}  // namespace

int RunValidate(int argc, char** argv) {
  std::string path, kind = "auto", format = "table";
  std::vector<std::string> loader_options, sequences;
  SequenceValidationOptions options;
  std::size_t max_print = 200;
  CLI::App app{"Check a dataset: files present and decodable, timestamps, poses, motion, intrinsics, tags.\n"
               "Exit 0 when there is no error, 1 when there is one. Thresholds: docs/datasets.md.",
               argv[0]};
  app.add_option("path", path, "dataset root folder")->required();
  app.add_option("--kind", kind, "loader name (`vo-bench datasets list`), or auto to detect")->capture_default_str();
  app.add_option("--loader-option", loader_options, "loader option KEY=VALUE (repeatable)");
  app.add_option("--sequence", sequences, "only this sequence id (repeatable)");
  app.add_flag("--decode-all", options.decode_all, "decode every image (default: first, last and every N-th)");
  AddCount(app, "--decode-every", options.decode_every, "N for the decoded sample (0: first and last only)", 0,
           std::size_t{1} << 40);
  AddCount(app, "--max-print", max_print, "table output: print at most this many issues", 0, std::size_t{1} << 40);
  app.add_option("--format", format, "output: table or json")->capture_default_str();
  std::string inferred_tags = "cached", tag_cache;
  app.add_option("--inferred-tags", inferred_tags,
                 "compare the dataset's labels with the image-derived tags: cached (those `vo-bench tag` cached), "
                 "compute (tag what the cache lacks: a pass over the images), off")
      ->capture_default_str();
  app.add_option("--tag-cache", tag_cache, "root of the tag cache (default $XDG_CACHE_HOME/vo-bench or ~/.cache/vo-bench)");
  if (const std::optional<int> exit = ParseArguments(app, argc, argv)) return *exit;
  const conditions::InferredTagsMode tags_mode = conditions::ParseInferredTagsMode(inferred_tags);
  if (format != "table" && format != "json") throw OptionError("--format", format, ExpectedNames(format, {"table", "json"}));
  LoaderOptions loader_opts;
  for (const std::string& o : loader_options) {
    const auto [key, value] = SplitKeyValue(o, "--loader-option");
    loader_opts[key] = value;
  }

  std::vector<Finding> findings;
  std::size_t checked = 0, failed_to_load = 0;
  std::string dataset_name = kind;
  try {
    const std::unique_ptr<DatasetLoader> loader = OpenDataset(path, kind, loader_opts);
    dataset_name = loader->name();
    SequenceSelection selection;
    selection.ids = sequences;
    const std::vector<SequenceInfo> all = loader->ListSequences();
    const std::vector<SequenceInfo> selected =
        sequences.empty() ? all : SelectRequiredSequences(all, selection, path + " (" + loader->name() + ")");
    const fs::path tag_cache_dir = conditions::TagCacheDir(tag_cache, loader->name(), path, loader_opts);
    if (all.empty()) findings.push_back({"", {IssueSeverity::kError, path, 0, -1, "no sequences found"}});

    // The GTA capture format has its own, deeper checks of the files: dataset.json
    // here, each clip's clip.json, frames.csv rows and images with its sequence.
    const bool gta = loader->name() == "gta";
    if (gta) {
      for (const ValidationIssue& issue : ValidateGtaDatasetManifest(loader->root()).issues) {
        findings.push_back({"", issue});
      }
    }
    for (const SequenceInfo& info : selected) {
      ++checked;
      Sequence sequence;
      try {
        sequence = loader->LoadSequence(info.id);
      } catch (const InputError& e) {
        ++failed_to_load;
        findings.push_back({info.id, IssueFromError(e)});
        // The clip's own checks say more than the loader's first error (which
        // they repeat: that one is not listed twice).
        if (gta) {
          const std::string load_error = e.what();
          for (const ValidationIssue& issue : ValidateGtaClip(GtaClipDir(loader->root(), info.id)).issues) {
            const bool repeated = load_error.size() >= issue.message.size() &&
                                  load_error.compare(load_error.size() - issue.message.size(), std::string::npos,
                                                     issue.message) == 0;
            if (!repeated) findings.push_back({info.id, issue});
          }
        }
        continue;
      }
      // The same checks `run` refuses a sequence on.
      for (const ValidationIssue& issue : ValidateLoadedSequence(*loader, sequence, options).issues) {
        findings.push_back({info.id, issue});
      }
      for (const ValidationIssue& issue : InferredTagIssues(sequence, tags_mode, tag_cache_dir)) {
        findings.push_back({info.id, issue});
      }
    }
  } catch (const OptionError&) {
    throw;  // a selection typo is a usage error, not a finding
  } catch (const InputError& e) {
    findings.push_back({"", IssueFromError(e)});
  }

  std::size_t errors = 0, warnings = 0;
  for (const Finding& f : findings) (f.issue.severity == IssueSeverity::kError ? errors : warnings) += 1;

  if (format == "json") {
    nlohmann::json issues = nlohmann::json::array();
    for (const Finding& f : findings) {
      issues.push_back({{"severity", f.issue.severity == IssueSeverity::kError ? "error" : "warning"},
                        {"sequence", f.sequence},
                        {"file", f.issue.file},
                        {"line", f.issue.line},
                        {"frame", f.issue.frame},
                        {"message", f.issue.message}});
    }
    const nlohmann::json j = {{"dataset", dataset_name},
                              {"root", path},
                              {"sequences_checked", checked},
                              {"sequences_failed_to_load", failed_to_load},
                              {"errors", errors},
                              {"warnings", warnings},
                              {"ok", errors == 0},
                              {"issues", issues}};
    std::printf("%s\n", DumpFiniteJson(j, 2).c_str());
  } else {
    std::size_t printed = 0;
    for (const Finding& f : findings) {
      if (printed++ >= max_print) break;
      std::printf("%s\n", IssueLine(f).c_str());
    }
    if (findings.size() > max_print) std::printf("... %zu more issues (--max-print)\n", findings.size() - max_print);
    std::printf("%s %s: %zu sequences checked, %zu errors, %zu warnings%s\n", errors == 0 ? "OK" : "FAILED",
                EscapeControlCharacters(dataset_name).c_str(), checked, errors, warnings,
                failed_to_load > 0 ? (" (" + std::to_string(failed_to_load) + " failed to load)").c_str() : "");
  }
  return errors == 0 ? kExitOk : kExitInputError;
}

}  // namespace vo::cli
