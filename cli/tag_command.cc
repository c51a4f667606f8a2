// `vo-bench tag PATH`: image-derived condition tags of every frame of a
// dataset (or of a plain folder of images taken as one sequence), their
// per-sequence summaries, and where they disagree with the dataset's own
// labels (docs/conditions.md). Results are cached outside the dataset; the
// dataset's files are only read.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "cli/arguments.h"
#include "cli/commands.h"
#include "cli/table.h"
#include "loaders/conditions/image_folder.h"
#include "loaders/conditions/inferred_tags.h"
#include "loaders/conditions/sequence_tagger.h"
#include "loaders/conditions/tag_cache.h"
#include "loaders/loader.h"
#include "loaders/sequence_json.h"
#include "util/input_error.h"
#include "util/output_file.h"

namespace vo::cli {
namespace {

namespace fs = std::filesystem;
namespace cond = vo::conditions;

struct SequenceResult {
  std::string id;
  std::string load_error;  // the loader could not load the sequence
  std::vector<ConditionTag> labels;
  std::optional<cond::SequenceConditions> conditions;
  bool from_cache = false;
  std::string cache_note;  // an unreadable cache entry, replaced
  double seconds = 0;
};

std::string Percent(double share) {
  char buffer[16];
  std::snprintf(buffer, sizeof buffer, "%.0f%%", 100.0 * share);
  return buffer;
}

std::string Fixed(double v, int digits) {
  if (!std::isfinite(v)) return "n/a";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, v);
  return buffer;
}

std::string TextReport(const SequenceResult& r, bool frames) {
  std::string out = "sequence " + r.id;
  if (!r.load_error.empty()) return out + ": cannot load: " + r.load_error + "\n";
  const cond::SequenceConditions& c = *r.conditions;
  out += ": " + std::to_string(c.frames.size()) + " frames";
  if (c.failed_frames() > 0) out += ", " + std::to_string(c.failed_frames()) + " unreadable";
  out += r.from_cache ? " (from the tag cache)\n"
                      : " (tagged in " + Fixed(r.seconds, 1) + " s, " +
                            Fixed(r.seconds > 0 ? static_cast<double>(c.frames.size()) / r.seconds : 0, 0) +
                            " frames/s)\n";
  TextTable table({"tag", "inferred", "share", "frames", "all values", "dataset label"});
  for (const cond::TagShare& share : c.Shares()) {
    std::string values, label;
    for (const auto& [value, count] : share.counts) {
      if (count > 0) values += (values.empty() ? "" : " ") + value + ":" + std::to_string(count);
    }
    for (const ConditionTag& l : r.labels) {
      if (l.key == share.key) label += (label.empty() ? "" : ", ") + l.value + " (" + ToString(l.source) + ")";
    }
    if (share.frames == 0) {
      table.AddRow({share.key, "-", "", "0", "", label});
    } else {
      table.AddRow({share.key, share.majority, Percent(share.share), std::to_string(share.frames), values, label});
    }
  }
  out += table.Render();
  if (frames) {
    TextTable per_frame({"frame", "image", "time_of_day", "glare", "visibility", "lens", "motion_blur", "sky[stops]",
                         "glare_area", "contrast", "blur[px]"});
    for (const cond::FrameConditions& f : c.frames) {
      const std::string name = fs::path(f.image).filename().string();
      if (!f.error.empty()) {
        per_frame.AddRow({std::to_string(f.frame), name, "unreadable", "", "", "", "", "", "", "", ""});
        continue;
      }
      std::vector<std::string> row = {std::to_string(f.frame), name};
      const cond::FrameDecisions d = f.Decide();
      for (std::string_view key : cond::InferredTagKeys()) {
        std::string value = "-";
        for (const cond::TagDecision& t : d.tags) {
          if (t.key == key) value = std::string(t.value);
        }
        row.push_back(value);
      }
      row.push_back(Fixed(f.measures.upper_luminance_stops, 2));
      row.push_back(Fixed(f.measures.glare_area, 4));
      row.push_back(Fixed(f.measures.contrast, 3));
      row.push_back(Fixed(f.measures.edge_blur_px, 2));
      per_frame.AddRow(row);
    }
    out += per_frame.Render();
  }
  for (const cond::LabelCheck& check : cond::CompareWithLabels(r.labels, c)) out += "warning: " + check.message + "\n";
  for (const std::string& w : c.warnings) out += "warning: " + w + "\n";
  if (!r.cache_note.empty()) out += "warning: " + r.cache_note + "\n";
  for (const cond::FrameConditions& f : c.frames) {
    if (!f.error.empty()) out += "error: " + f.error + "\n";
  }
  return out;
}

nlohmann::json JsonReport(const SequenceResult& r) {
  nlohmann::json j = {{"sequence", r.id}};
  if (!r.load_error.empty()) {
    j["error"] = r.load_error;
    return j;
  }
  const cond::SequenceConditions& c = *r.conditions;
  nlohmann::json labels = nlohmann::json::array(), inferred = nlohmann::json::array(), checks = nlohmann::json::array(),
                 frames = nlohmann::json::array(), errors = nlohmann::json::array();
  for (const ConditionTag& t : r.labels) labels.push_back(ToJson(t));
  for (const ConditionTag& t : c.SequenceTags()) inferred.push_back(ToJson(t));
  for (const cond::LabelCheck& check : cond::CompareWithLabels(r.labels, c)) {
    checks.push_back({{"key", check.key}, {"message", check.message}, {"clash", check.clash}});
  }
  for (const cond::FrameConditions& f : c.frames) {
    frames.push_back(cond::FrameJson(f));
    if (!f.error.empty()) errors.push_back(f.error);
  }
  j["frame_count"] = c.frames.size();
  j["failed_frames"] = c.failed_frames();
  j["from_cache"] = r.from_cache;
  j["tagger"] = c.tagger;
  j["summary"] = cond::SharesJson(c.Shares());
  j["inferred_tags"] = inferred;
  j["dataset_tags"] = labels;
  j["label_checks"] = checks;
  j["warnings"] = c.warnings;
  if (!r.cache_note.empty()) j["warnings"].push_back(r.cache_note);
  j["errors"] = errors;
  j["frames"] = frames;
  return j;
}

}  // namespace

int RunTag(int argc, char** argv) {
  CLI::App app{"Condition tags from the images: time of day, glare, visibility, lens contamination and motion blur "
               "per frame, with per-sequence summaries (docs/conditions.md). PATH is a dataset any loader opens, or a "
               "folder of images taken as one sequence. Results are cached outside the dataset (--tag-cache); the "
               "dataset is only read. Exit 1 when an image or sequence cannot be read.",
               argv[0]};
  std::string path, kind = "auto", format = "text", out, cache_dir;
  std::vector<std::string> loader_options, sequences;
  bool frames = false, no_cache = false, recompute = false;
  int jobs = 1;
  app.add_option("path", path, "dataset root, or a folder of images")->required();
  app.add_option("--kind", kind, "loader name (`vo-bench datasets list`), or auto to detect")->capture_default_str();
  app.add_option("--loader-option", loader_options, "loader option KEY=VALUE (repeatable)");
  app.add_option("--sequence", sequences, "only this sequence id (repeatable)");
  app.add_option("--format", format, "text or json")->capture_default_str();
  app.add_option("--out", out, "write the report to FILE instead of stdout");
  app.add_flag("--frames", frames, "text output: one row per frame too");
  AddCount(app, "--jobs", jobs, "sequences tagged in parallel", 1, MaxParallelJobs(), MaxParallelJobsReason());
  app.add_option("--tag-cache", cache_dir,
                 "root of the tag cache (default $XDG_CACHE_HOME/vo-bench or ~/.cache/vo-bench)");
  app.add_flag("--no-cache", no_cache, "neither read nor write the tag cache");
  app.add_flag("--recompute", recompute, "tag again even when the cache holds the sequence (and replace the entry)");
  if (const std::optional<int> exit = ParseArguments(app, argc, argv)) return *exit;
  if (format != "text" && format != "json") throw InputError("--format " + format + ": expected text or json");
  LoaderOptions options;
  for (const std::string& o : loader_options) options.insert(SplitKeyValue(o, "--loader-option"));

  // A dataset any loader opens, else a plain folder of images.
  std::unique_ptr<DatasetLoader> loader;
  std::string dataset_name = "images";
  std::vector<std::string> ids;
  std::error_code ec;
  if (!fs::is_directory(path, ec)) throw InputError(path + ": not a directory; expected a dataset root or a folder of images");
  try {
    loader = OpenDataset(path, kind, options);
  } catch (const InputError&) {
    if (kind != "auto" || !cond::IsImageFolder(path)) throw;
  }
  if (loader) {
    dataset_name = loader->name();
    const std::vector<SequenceInfo> all = loader->ListSequences();
    SequenceSelection selection;
    selection.ids = sequences;
    for (const SequenceInfo& info : SelectRequiredSequences(all, selection, path + " (" + loader->name() + ")")) {
      ids.push_back(info.id);
    }
  } else {
    if (!options.empty()) throw InputError(path + ": a folder of images takes no --loader-option");
    ids.push_back(cond::ImageFolderSequence(path).id);
  }
  const fs::path cache = no_cache ? fs::path() : cond::TagCacheDir(cache_dir, dataset_name, path, options);

  std::vector<SequenceResult> results(ids.size());
  std::atomic<std::size_t> next{0};
  std::mutex progress;
  auto worker = [&] {
    for (std::size_t k = next++; k < ids.size(); k = next++) {
      SequenceResult& r = results[k];
      r.id = ids[k];
      try {
        const Sequence sequence = loader ? loader->LoadSequence(r.id) : cond::ImageFolderSequence(path);
        r.labels = sequence.tags;
        if (!cache.empty() && !recompute) {
          try {
            std::optional<cond::SequenceConditions> cached = cond::ReadTagCache(cache, r.id);
            if (cached && cond::SameFrames(*cached, sequence)) {
              r.conditions = std::move(cached);
              r.from_cache = true;
            }
          } catch (const InputError& e) {
            r.cache_note = std::string(e.what()) + "; tagged again and replaced";
          }
        }
        if (!r.conditions) {
          const auto t0 = std::chrono::steady_clock::now();
          r.conditions = cond::TagSequence(sequence);
          r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          if (!cache.empty()) cond::WriteTagCache(cache, *r.conditions);
        }
      } catch (const InputError& e) {
        r.load_error = e.what();
      }
      const std::lock_guard<std::mutex> lock(progress);
      if (!r.load_error.empty()) {
        std::fprintf(stderr, "vo-bench tag: %s: %s\n", r.id.c_str(), r.load_error.c_str());
      } else if (!r.from_cache) {
        std::fprintf(stderr, "vo-bench tag: %s: %zu frames in %.1f s\n", r.id.c_str(), r.conditions->frames.size(),
                     r.seconds);
      }
    }
  };
  std::vector<std::thread> threads;
  for (int t = 1; t < std::min<int>(jobs, static_cast<int>(ids.size())); ++t) threads.emplace_back(worker);
  worker();
  for (std::thread& t : threads) t.join();

  std::string report;
  std::size_t failures = 0;
  for (const SequenceResult& r : results) {
    failures += !r.load_error.empty() ? 1 : r.conditions->failed_frames();
  }
  if (format == "json") {
    nlohmann::json seqs = nlohmann::json::array();
    for (const SequenceResult& r : results) seqs.push_back(JsonReport(r));
    const nlohmann::json j = {{"dataset", dataset_name},
                              {"root", fs::absolute(path).lexically_normal().string()},
                              {"tagger", cond::kTaggerVersion},
                              {"cache", cache.empty() ? nlohmann::json(nullptr) : nlohmann::json(cache.string())},
                              {"ok", failures == 0},
                              {"sequences", seqs}};
    report = j.dump(2) + "\n";
  } else {
    for (const SequenceResult& r : results) report += TextReport(r, frames) + "\n";
    report += std::string(failures == 0 ? "OK" : "FAILED") + " " + dataset_name + ": " + std::to_string(results.size()) +
              " sequences tagged (" + cond::kTaggerVersion + "), " + std::to_string(failures) +
              " unreadable frames or sequences" + (cache.empty() ? "" : "; cache " + cache.string()) + "\n";
  }
  if (out.empty()) {
    std::fputs(report.c_str(), stdout);
  } else {
    WriteFileAtomically(out, report);  // whole or not at all, with the system's reason
  }
  return failures == 0 ? kExitOk : kExitInputError;
}

}  // namespace vo::cli
