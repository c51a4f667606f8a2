#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "metrics/axes.h"
#include "metrics/protocol.h"
#include "metrics/trajectory_io.h"
#include "metrics/trajectory_pairing.h"
#include "util/input_error.h"

namespace vo::cli {

// The command-line options that decide how trajectories are read, paired and
// scored, registered and checked in one place for every command that scores
// (eval, plot; run takes the RPE ones). Unknown names and impossible values
// are OptionErrors (exit 2) naming the option and the value as typed.

// --rpe-delta, --rpe-unit, --rpe-pairs, --rpe-pairs-from, --rpe-delta-tol.
struct RpeArguments {
  double delta = 1.0;
  std::string unit, pairs, pairs_from;
  double tolerance = 0.1;
};
void AddRpeOptions(CLI::App& app, RpeArguments& rpe);
// The protocol's RPE changed by the options given; nullopt when none was
// given (the protocol's RPE applies). Validated (ValidateRpeOptions).
std::optional<RpeOptions> MakeRpeOptions(const RpeArguments& rpe, const CLI::App& app, const Protocol& protocol);

// --protocol, --align, --align-frames, --align-origin, --yaw-axis and the RPE.
struct ScoringArguments {
  std::string protocol = "zerovo";
  std::string alignment = "none";
  std::size_t align_frames = 0;
  bool align_origin = false;
  std::string yaw_axis = "z";
  RpeArguments rpe;
};
void AddScoringOptions(CLI::App& app, ScoringArguments& scoring);
struct ScoringSettings {
  const Protocol* protocol = nullptr;
  EvaluationOptions evaluation;
};
ScoringSettings MakeScoringSettings(const ScoringArguments& scoring, const CLI::App& app);

// Formats, axes, stamps, association, crop and interpolation.
struct PairingArguments {
  std::string gt_format = "auto";
  std::string est_format = "auto";
  std::string gt_axes = "rdf";
  std::string est_axes = "rdf";
  std::string gt_times;
  double max_time_diff_s = 0.01;
  double time_offset_s = 0.0;
  bool strict_stamps = false;
  double t_start_s = 0.0, t_end_s = 0.0;
  bool interpolate_gt = false;
  double max_interpolation_gap_s = 0.0;
};
void AddPairingOptions(CLI::App& app, PairingArguments& pairing);
PairingOptions MakePairingOptions(const PairingArguments& pairing, const CLI::App& app);

// --gt-axes / --est-axes as typed, checked (OptionError naming the option).
Axes AxesOption(const std::string& name, const char* option);
// --gt-format / --est-format as typed, checked.
TrajectoryFormat FormatOption(const std::string& name, const char* option);

// One GT file and one estimate file, read, changed to camera axes (rdf) from
// --gt-axes / --est-axes, and paired.
struct PairedFiles {
  std::string name;  // the estimate's stem, or the sequence name
  std::string gt_path;
  std::string est_path;
  TrajectoryPair pairing;
  // Lines dropped because they repeat the previous stamp (published TUM and
  // EuRoC files have a few); reported, never silent.
  std::vector<std::size_t> gt_dropped_lines;
  std::vector<std::size_t> est_dropped_lines;
};
PairedFiles ReadAndPair(const std::string& name, const std::string& gt_path, const std::string& est_path,
                        const PairingArguments& arguments, const PairingOptions& options);

// The message of an OptionError without its "--option value: " prefix, to
// re-throw it with the file it concerns.
std::string StripOption(const OptionError& e);

// Runs `score` (scoring the estimate file `path`), naming the file in any
// OptionError or InputError it throws.
template <typename Score>
auto NamingFile(const std::string& path, Score&& score) -> decltype(score()) {
  try {
    return score();
  } catch (const OptionError& e) {
    throw OptionError(e.option(), e.value(), path + ": " + StripOption(e));
  } catch (const InputError& e) {
    throw InputError(path + ": " + e.what());
  }
}

// Seconds as integer nanoseconds (rounded), for the time options.
std::int64_t SecondsToNs(double seconds);

// "%g" of a number, for messages.
std::string Number(double value);

}  // namespace vo::cli
