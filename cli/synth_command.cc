#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cli/arguments.h"
#include "cli/commands.h"
#include "gta_capture_format/capture_io.h"
#include "gta_capture_format/synth/sample.h"
#include "util/input_error.h"
#include "util/terminal_text.h"

namespace vo::cli {
namespace {

namespace fs = std::filesystem;

// "640x384" -> (640, 384).
void ParseSize(const std::string& text, int* width, int* height) {
  const std::size_t x = text.find_first_of("xX");
  auto number = [&](const std::string& part) {
    if (part.empty() || part.size() > 5 || part.find_first_not_of("0123456789") != std::string::npos) {
      throw InputError("--size " + text + ": expected WxH in pixels, e.g. 640x384");
    }
    return std::stoi(part);
  };
  if (x == std::string::npos) throw InputError("--size " + text + ": expected WxH in pixels, e.g. 640x384");
  *width = number(text.substr(0, x));
  *height = number(text.substr(x + 1));
}

std::vector<std::string> SplitList(const std::string& text) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = text.find(',', start);
    const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (item.empty()) throw InputError("--conditions " + text + ": expected a comma-separated list without empty items");
    out.push_back(item);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

// A folder this command may write into: missing, empty, or a previous synth output.
bool IsPreviousSynthOutput(const fs::path& dir) {
  try {
    return ReadGtaDatasetManifest(dir).name == synth::kSynthDatasetName;
  } catch (const std::exception&) {
    return false;
  }
}

}  // namespace

int RunSynth(int argc, char** argv) {
  CLI::App app{"Render the built-in sample: clips of a procedural street under day, night, rain, fog, snow, low sun, "
               "lens raindrops / dirt and off-road conditions, written in the GTA capture format "
               "(docs/gta-capture-format.md, \"Built-in sample\").",
               argv[0]};
  synth::SynthOptions options;
  std::string out, size = "640x384", conditions;
  bool force = false;
  app.add_option("--out", out, "output folder (dataset.json, clips/<id>/...)")->required();
  AddCount(app, "--clips", options.clips_per_condition, "clips per condition", 1, 10000);
  AddCount(app, "--frames", options.frames, "frames per clip (10 Hz)", 2, 1000000);
  app.add_option("--size", size, "image size WxH")->capture_default_str();
  app.add_option("--seed", options.seed, "seed of routes, scenes and noise")->capture_default_str();
  std::string all;
  for (const std::string& n : synth::DefaultSampleConditions()) all += (all.empty() ? "" : ",") + n;
  app.add_option("--conditions", conditions, "comma-separated conditions (default: all: " + all + ")");
  AddCount(app, "--jobs", options.jobs, "render threads (0: all cores)", 0, MaxParallelJobs(), MaxParallelJobsReason());
  app.add_flag("--force", force, "write into a non-empty folder that is not a previous synth output");
  if (const std::optional<int> exit = ParseArguments(app, argc, argv)) return *exit;
  ParseSize(size, &options.width, &options.height);
  if (!conditions.empty()) options.conditions = SplitList(conditions);
  synth::CheckSynthOptions(options);

  const fs::path root(out);
  std::error_code ec;
  if (fs::exists(root, ec) && !fs::is_directory(root, ec)) throw InputError("--out " + out + ": exists and is not a folder");
  const bool previous = IsPreviousSynthOutput(root);
  if (fs::is_directory(root, ec) && !fs::is_empty(root, ec) && !previous && !force) {
    throw InputError("--out " + out + ": folder is not empty and not a previous `vo-bench synth` output; "
                     "pass --force to write into it anyway");
  }
  // A previous sample's clips/ and dataset.json are replaced whole once the
  // new sample is rendered (WriteSynthDataset).
  const synth::SynthSummary summary = synth::WriteSynthDataset(root, options);
  std::printf("wrote %zu clips (%zu frames, %dx%d) to %s in %.1f s on %d threads\n", summary.clip_ids.size(),
              summary.frames, options.width, options.height, EscapeControlCharacters(out).c_str(), summary.seconds, summary.threads);
  for (const std::string& id : summary.clip_ids) std::printf("  clips/%s\n", id.c_str());
  return kExitOk;
}

}  // namespace vo::cli
