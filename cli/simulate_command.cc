#include <cstdio>
#include <filesystem>
#include <string>

#include <CLI/CLI.hpp>

#include "cli/arguments.h"
#include "cli/commands.h"
#include "util/input_error.h"
#include "metrics/synthetic_drive.h"
#include "metrics/trajectory_io.h"

namespace vo::cli {

// The built-in demo data: generated drives and estimates with a known
// scale bias, yaw drift and noise, in the KITTI layout of one file per
// sequence, so `vo-bench eval OUT/gt OUT/est` runs with no dataset.
int RunSimulateTrajectories(int argc, char** argv) {
  namespace fs = std::filesystem;
  CLI::App app{"Write generated GT and estimated trajectories (KITTI format) to OUT/gt and OUT/est.", argv[0]};
  std::string out;
  std::size_t sequences = 4;
  std::size_t frames = 2000;
  std::uint32_t seed = 1;
  app.add_option("--out", out, "output directory")->required();
  AddCount(app, "--sequences", sequences, "number of sequences (the last one is shorter than 100 m)", 1, 10000);
  AddCount(app, "--frames", frames, "frames per sequence", 2, 10'000'000);
  app.add_option("--seed", seed, "random seed")->capture_default_str();
  if (const std::optional<int> exit = ParseArguments(app, argc, argv)) return *exit;
  std::error_code ec;
  fs::create_directories(fs::path(out) / "gt", ec);
  fs::create_directories(fs::path(out) / "est", ec);
  if (ec) throw InputError(out + ": cannot create (" + ec.message() + ")");
  for (std::size_t s = 0; s < sequences; ++s) {
    char name[32];  // room for any size_t: GCC -O2 checks -Wformat-truncation
    std::snprintf(name, sizeof name, "%02zu.txt", s);
    const bool short_clip = sequences > 1 && s + 1 == sequences;
    const Trajectory gt = RandomDrive(short_clip ? std::min<std::size_t>(frames, 60) : frames, seed + static_cast<std::uint32_t>(s));
    EstimateNoise noise;
    noise.scale = 1.0 - 0.01 * static_cast<double>(s + 1);
    noise.yaw_drift_rad = 2e-5 * static_cast<double>(s + 1);
    const Trajectory est = NoisyEstimate(gt, seed + 100 + static_cast<std::uint32_t>(s), noise);
    WriteTrajectory(fs::path(out) / "gt" / name, gt, TrajectoryFormat::kKitti);
    WriteTrajectory(fs::path(out) / "est" / name, est, TrajectoryFormat::kKitti);
  }
  std::printf("wrote %zu sequences to %s/gt and %s/est\n", sequences, out.c_str(), out.c_str());
  return kExitOk;
}

}  // namespace vo::cli
