#include <cstdio>
#include <cstring>
#include <exception>
#include <new>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "util/did_you_mean.h"
#include "util/memory_tuning.h"
#include "util/input_error.h"
#include "util/terminal_text.h"
#include "vo_bench/version.h"

namespace {

const std::vector<vo::cli::Command>& Commands() {
  static const std::vector<vo::cli::Command> commands = {
      {"run", "run a VO method over a dataset, score it, store the results", &vo::cli::RunRun},
      {"methods", "list the method manifests", &vo::cli::RunMethods},
      {"merge", "merge result stores (shards) into one", &vo::cli::RunMerge},
      {"submit", "run on a cluster: a Slurm job array of shard tasks and a merge job after them", &vo::cli::RunSubmit},
      {"status", "a store's runs and its cluster submissions: per shard pending, running, done or failed",
       &vo::cli::RunStatus},
      {"datasets", "list the dataset loaders; summarise a dataset (datasets info PATH)", &vo::cli::RunDatasets},
      {"convert", "write a dataset in the plain layout (manifest, KITTI poses, times, intrinsics, image links)",
       &vo::cli::RunConvert},
      {"validate", "check a dataset: files, timestamps, poses, motion, intrinsics, tags (exit 1 on errors)",
       &vo::cli::RunValidate},
      {"tag", "condition tags from the images (time of day, glare, fog, lens, motion blur) per frame and sequence",
       &vo::cli::RunTag},
      {"synth", "render the built-in sample: procedural street clips under 9 conditions, GTA capture format",
       &vo::cli::RunSynth},
      {"eval", "score trajectory files against ground truth (KITTI, TUM, EuRoC)", &vo::cli::RunEval},
      {"traj", "convert, re-axis, transform, crop, associate and describe trajectory files", &vo::cli::RunTraj},
      {"plot", "figures of estimates against GT as SVG, PDF or PNG: trajectories, APE, RPE, boxes per length",
       &vo::cli::RunPlot},
      {"report", "leaderboard, condition breakdown, per-sequence tables and plots from a results store (md, tex, html, csv, json)",
       &vo::cli::RunReport},
      {"import", "store published per-sequence results (csv, json, zerovo) as an imported run", &vo::cli::RunImport},
      {"protocols", "list the evaluation protocols and their definitions", &vo::cli::RunProtocols},
      {"simulate-trajectories", "write a generated GT/estimate trajectory set (the built-in demo)",
       &vo::cli::RunSimulateTrajectories},
  };
  return commands;
}

void PrintUsage(std::FILE* out) {
  std::fprintf(out, "vo-bench %s: datasets, runs and metrics for monocular visual odometry\n\n", vo::kToolVersion);
  std::fprintf(out, "usage: vo-bench <command> [options]   (vo-bench <command> --help for its options)\n\ncommands:\n");
  for (const vo::cli::Command& c : Commands()) std::fprintf(out, "  %-24s %s\n", c.name.c_str(), c.summary.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  vo::KeepFreedMemoryInProcess();
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0) {
    PrintUsage(argc < 2 ? stderr : stdout);
    return argc < 2 ? vo::cli::kExitUsage : vo::cli::kExitOk;
  }
  if (std::strcmp(argv[1], "--version") == 0) {
    std::printf("vo-bench %s\n", vo::kToolVersion);
    return vo::cli::kExitOk;
  }
  for (const vo::cli::Command& command : Commands()) {
    if (command.name != argv[1]) continue;
    std::string program = std::string("vo-bench ") + argv[1];
    std::vector<char*> args;
    args.push_back(program.data());
    for (int i = 2; i < argc; ++i) args.push_back(argv[i]);
    try {
      return command.run(static_cast<int>(args.size()), args.data());
    } catch (const vo::OptionError& e) {
      // An option value the input cannot be scored with: a usage error.
      std::fprintf(stderr, "vo-bench %s: error: %s\n", argv[1], e.what());
      return vo::cli::kExitUsage;
    } catch (const vo::InputError& e) {
      // Messages quote dataset strings and file names: escaped for the terminal.
      std::fprintf(stderr, "vo-bench %s: error: %s\n", argv[1], vo::EscapeControlCharacters(e.what()).c_str());
      return vo::cli::kExitInputError;
    } catch (const std::bad_alloc&) {
      // Readers turn their own allocation failures into InputErrors naming the
      // file; this is what is left (a table or report too large to build).
      std::fprintf(stderr, "vo-bench %s: error: out of memory; expected input this machine can hold\n", argv[1]);
      return vo::cli::kExitInputError;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "vo-bench %s: internal error: %s\n", argv[1], vo::EscapeControlCharacters(e.what()).c_str());
      return vo::cli::kExitInputError;
    }
  }
  std::vector<std::string> names;
  for (const vo::cli::Command& command : Commands()) names.push_back(command.name);
  const std::string hint = vo::DidYouMean(argv[1], names);
  std::fprintf(stderr, "vo-bench: unknown command '%s'%s\n\n", argv[1], hint.empty() ? "" : ("; " + hint).c_str());
  PrintUsage(stderr);
  return vo::cli::kExitUsage;
}
