#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "cli/arguments.h"
#include "cli/commands.h"
#include "metrics/axes.h"
#include "metrics/evaluation_json.h"
#include "metrics/trajectory_edit.h"
#include "metrics/trajectory_io.h"
#include "metrics/trajectory_pairing.h"
#include "util/did_you_mean.h"
#include "util/finite_number.h"
#include "util/input_error.h"
#include "util/input_file.h"
#include "util/number_format.h"
#include "util/terminal_text.h"

namespace vo::cli {
namespace {

namespace fs = std::filesystem;

struct TrajOptions {
  std::vector<std::string> paths;
  std::string format = "auto";
  std::string times;
  std::string axes_from, axes_to;
  std::string transform_left, transform_right;
  double t_start_s = 0, t_end_s = 0;
  bool associate = false;
  double max_time_diff_s = 0.01;
  double time_offset_s = 0;
  std::vector<std::string> out;
  std::vector<std::string> out_times;
  std::string out_format = "auto";
  std::string info_format = "table";
  double gap_factor = 2.0;
};

// One input file as it goes through the command.
struct Loaded {
  std::string path;
  TrajectoryReadInfo info;
  Trajectory trajectory;
};

// The text of --transform-left/right: a file holding the numbers, or the
// numbers themselves.
Rigid3d TransformOption(const std::string& value, const char* option) {
  std::string text = value;
  std::string where = "the value";
  std::error_code ec;
  if (fs::exists(value, ec)) {
    // A transform is 12 or 16 numbers: a few hundred bytes (the file rule:
    // a regular file, its size known before reading).
    text = ReadWholeFile(value, 64 * 1024, std::string("a transform file (") + option + ")");
    where = value;
  }
  std::string error;
  const std::optional<Rigid3d> pose = ParseRigidTransform(text, &error);
  if (!pose) throw OptionError(option, value, where + ": " + error);
  return *pose;
}

std::string Seconds(std::int64_t t_ns) { return FormatNanosecondsAsSeconds(t_ns); }

nlohmann::json SummaryJson(const Loaded& l, const TrajectorySummary& s) {
  nlohmann::json gaps = nlohmann::json::array();
  for (const TimeGap& g : s.gaps) {
    gaps.push_back({{"after_pose", g.after}, {"t_s", static_cast<double>(g.t_ns) * 1e-9},
                    {"length_s", static_cast<double>(g.length_ns) * 1e-9}});
  }
  const auto stamped = [&](double v) { return s.stamped ? nlohmann::json(v) : nlohmann::json(nullptr); };
  return {{"file", l.path},
          {"format", ToString(l.info.format)},
          {"columns", l.info.columns},
          {"poses", s.poses},
          {"path_length_m", s.path_length_m},
          {"stamped", s.stamped},
          {"first_t_s", stamped(static_cast<double>(s.first_ns) * 1e-9)},
          {"last_t_s", stamped(static_cast<double>(s.last_ns) * 1e-9)},
          {"duration_s", stamped(s.duration_s)},
          {"median_step_s", stamped(s.median_step_s)},
          {"rate_hz", stamped(s.rate_hz)},
          {"shortest_step_s", stamped(static_cast<double>(s.shortest_step_ns) * 1e-9)},
          {"longest_step_s", stamped(static_cast<double>(s.longest_step_ns) * 1e-9)},
          {"gap_threshold_s", stamped(s.gap_threshold_s)},
          {"gaps", gaps},
          {"first_frame_id", s.first_frame_id ? nlohmann::json(*s.first_frame_id) : nlohmann::json(nullptr)},
          {"last_frame_id", s.last_frame_id ? nlohmann::json(*s.last_frame_id) : nlohmann::json(nullptr)},
          {"skipped_frame_ids", s.skipped_frame_ids}};
}

void PrintSummary(std::FILE* out, const Loaded& l, const TrajectorySummary& s) {
  std::fprintf(out, "%s: %zu poses (%s, %d columns), path %s m", EscapeControlCharacters(l.path).c_str(), s.poses,
               ToString(l.info.format).c_str(), l.info.columns, FormatFixed(s.path_length_m, 3).c_str());
  if (s.first_frame_id) {
    std::fprintf(out, ", frame ids %lld..%lld (%zu skipped)", static_cast<long long>(*s.first_frame_id),
                 static_cast<long long>(*s.last_frame_id), s.skipped_frame_ids);
  }
  if (!s.stamped) {
    std::fprintf(out, ", no timestamps\n");
    return;
  }
  std::fprintf(out, "\n  time %s .. %s s (%s s), %s Hz (median step %s s), steps %s .. %s s\n", Seconds(s.first_ns).c_str(),
               Seconds(s.last_ns).c_str(), FormatFixed(s.duration_s, 3).c_str(), FormatFixed(s.rate_hz, 3).c_str(),
               FormatFixed(s.median_step_s, 6).c_str(), FormatFixed(static_cast<double>(s.shortest_step_ns) * 1e-9, 6).c_str(),
               FormatFixed(static_cast<double>(s.longest_step_ns) * 1e-9, 6).c_str());
  std::fprintf(out, "  %zu gap(s) longer than %s s (%s x the median step)", s.gaps.size(),
               FormatFixed(s.gap_threshold_s, 6).c_str(), FormatFixed(s.gap_threshold_s / s.median_step_s, 1).c_str());
  // The longest gaps first: one long dropout matters more than many short ones.
  constexpr std::size_t kListed = 10;
  std::vector<TimeGap> longest = s.gaps;
  const std::size_t listed = std::min(kListed, longest.size());
  std::partial_sort(longest.begin(), longest.begin() + static_cast<std::ptrdiff_t>(listed), longest.end(),
                    [](const TimeGap& a, const TimeGap& b) { return a.length_ns > b.length_ns; });
  for (std::size_t i = 0; i < listed; ++i) {
    std::fprintf(out, "%s%s s after pose %zu at %s s", i == 0 ? ", longest first: " : "; ",
                 FormatFixed(static_cast<double>(longest[i].length_ns) * 1e-9, 6).c_str(), longest[i].after,
                 Seconds(longest[i].t_ns).c_str());
  }
  if (s.gaps.size() > kListed) std::fprintf(out, "; ... (%zu more; --info-format json lists all)", s.gaps.size() - kListed);
  std::fprintf(out, "\n");
}

}  // namespace

int RunTraj(int argc, char** argv) {
  TrajOptions o;
  CLI::App app{"Convert, edit, associate and describe trajectory files (KITTI, TUM, EuRoC).\n"
               "  vo-bench traj FILE...                          length, duration, rate and gaps of each\n"
               "  vo-bench traj IN --out OUT.tum                 convert (format by --out-format or extension)\n"
               "  vo-bench traj IN --axes-from ned --axes-to rdf --transform-right T.txt --out OUT.txt\n"
               "  vo-bench traj REF EST --associate --out REF_SYNC EST_SYNC   the matched poses of both\n"
               "Steps in this order: read (--times), crop, axes, left/right transforms, associate, write.",
               argv[0]};
  app.add_option("files", o.paths, "trajectory files (two with --associate)")->required();
  app.add_option("--format", o.format, "input format: auto, kitti, tum, euroc")->capture_default_str();
  app.add_option("--times", o.times, "KITTI times.txt giving the (first) file's stamps");
  app.add_option("--axes-from", o.axes_from, "the files' axis convention: rdf (camera, KITTI), ned, flu, enu");
  app.add_option("--axes-to", o.axes_to, "write the poses in this axis convention (with --axes-from)");
  app.add_option("--transform-left", o.transform_left,
                 "P := L P: 12 or 16 numbers (3x4 [R|t] or 4x4, row-major), inline or in a file");
  app.add_option("--transform-right", o.transform_right, "P := P R, as --transform-left");
  app.add_option("--t-start", o.t_start_s, "keep poses stamped at or after this time (s)");
  app.add_option("--t-end", o.t_end_s, "keep poses stamped at or before this time (s)");
  app.add_flag("--associate", o.associate,
               "two files: keep the poses that pair (timestamps, frame ids or rows, as eval pairs them)");
  app.add_option("--max-time-diff", o.max_time_diff_s, "--associate: timestamp tolerance in seconds")
      ->capture_default_str();
  app.add_option("--time-offset", o.time_offset_s, "--associate: seconds added to the second file's stamps")
      ->capture_default_str();
  app.add_option("--out", o.out, "output file per input, in order");
  app.add_option("--out-times", o.out_times,
                 "KITTI times.txt of each output, in order (the stamps a KITTI file cannot hold; read back with "
                 "--times)");
  app.add_option("--out-format", o.out_format,
                 "output format: auto (EuRoC for .csv, else TUM when stamped, else KITTI), kitti, tum, euroc")
      ->capture_default_str();
  app.add_option("--info-format", o.info_format, "the description: table or json")->capture_default_str();
  app.add_option("--gap-factor", o.gap_factor, "a step longer than this times the median step is a gap")
      ->capture_default_str();
  if (const std::optional<int> exit = ParseArguments(app, argc, argv)) return *exit;

  const std::optional<TrajectoryFormat> format = TrajectoryFormatOption(o.format, "--format");
  const std::optional<TrajectoryFormat> out_format = TrajectoryFormatOption(o.out_format, "--out-format");
  if (o.info_format != "table" && o.info_format != "json") {
    throw OptionError("--info-format", o.info_format, ExpectedNames(o.info_format, {"table", "json"}));
  }
  if (!(o.gap_factor > 1) || !std::isfinite(o.gap_factor)) {
    throw OptionError("--gap-factor", NumberText(o.gap_factor), "expected a finite number above 1");
  }
  std::optional<Axes> axes_from, axes_to;
  if (!o.axes_from.empty() || !o.axes_to.empty()) {
    if (o.axes_from.empty() || o.axes_to.empty()) {
      throw OptionError(o.axes_from.empty() ? "--axes-to" : "--axes-from",
                        o.axes_from.empty() ? o.axes_to : o.axes_from, "expected both --axes-from and --axes-to");
    }
    axes_from = AxesOption(o.axes_from, "--axes-from");
    axes_to = AxesOption(o.axes_to, "--axes-to");
  }
  const Rigid3d left = o.transform_left.empty() ? Rigid3d() : TransformOption(o.transform_left, "--transform-left");
  const Rigid3d right = o.transform_right.empty() ? Rigid3d() : TransformOption(o.transform_right, "--transform-right");
  std::optional<std::int64_t> t_start, t_end;
  if (app.count("--t-start") > 0) t_start = SecondsToNs(CheckedSeconds("--t-start", o.t_start_s, false));
  if (app.count("--t-end") > 0) t_end = SecondsToNs(CheckedSeconds("--t-end", o.t_end_s, false));
  if (t_start && t_end && *t_start > *t_end) {
    throw OptionError("--t-start/--t-end", Seconds(*t_start) + "/" + Seconds(*t_end),
                      "the range is empty; expected --t-start <= --t-end");
  }
  if (o.associate && o.paths.size() != 2) {
    throw OptionError("--associate", "", "expected exactly two files (reference and estimate), got " +
                                             std::to_string(o.paths.size()));
  }
  if (!o.out.empty() && o.out.size() != o.paths.size()) {
    throw OptionError("--out", "", "got " + std::to_string(o.out.size()) + " output file(s) for " +
                                       std::to_string(o.paths.size()) + " input(s); expected one per input");
  }
  if (!o.out_times.empty() && o.out_times.size() != o.paths.size()) {
    throw OptionError("--out-times", "", "got " + std::to_string(o.out_times.size()) + " times file(s) for " +
                                             std::to_string(o.paths.size()) + " input(s); expected one per input");
  }
  const std::int64_t max_time_diff_ns = SecondsToNs(CheckedSeconds("--max-time-diff", o.max_time_diff_s, true));
  const std::int64_t time_offset_ns = SecondsToNs(CheckedSeconds("--time-offset", o.time_offset_s, false));

  std::vector<Loaded> loaded;
  for (std::size_t i = 0; i < o.paths.size(); ++i) {
    Loaded l;
    l.path = o.paths[i];
    TrajectoryReadOptions read;
    read.format = *format;
    read.duplicate_stamps = DuplicateStamps::kKeepFirst;
    l.trajectory = ReadTrajectory(l.path, read, &l.info);
    for (std::size_t line : l.info.dropped_duplicate_lines) {
      std::fprintf(stderr, "%s:%zu: repeats the previous timestamp; pose skipped\n", EscapeControlCharacters(l.path).c_str(),
                   line);
    }
    if (i == 0 && !o.times.empty()) {
      l.trajectory.t_ns = ReadKittiTimes(o.times);
      if (l.trajectory.t_ns.size() != l.trajectory.size()) {
        throw InputError(o.times + ": " + std::to_string(l.trajectory.t_ns.size()) + " stamps; expected one per pose of " +
                         l.path + " (" + std::to_string(l.trajectory.size()) + ")");
      }
    }
    if (t_start || t_end) {
      if (!l.trajectory.has_stamps()) {
        throw OptionError(t_start ? "--t-start" : "--t-end", Seconds(t_start ? *t_start : *t_end),
                          l.path + " has no timestamps; expected a TUM or EuRoC file, or --times");
      }
      const std::vector<std::size_t> keep = IndicesInTimeRange(l.trajectory.t_ns, t_start, t_end);
      if (keep.empty()) {
        throw OptionError(t_start && t_end ? "--t-start/--t-end" : (t_start ? "--t-start" : "--t-end"),
                          t_start && t_end ? Seconds(*t_start) + "/" + Seconds(*t_end) : Seconds(t_start ? *t_start : *t_end),
                          "keeps no pose of " + l.path + " (its stamps span " + Seconds(l.trajectory.t_ns.front()) +
                              " .. " + Seconds(l.trajectory.t_ns.back()) + " s)");
      }
      l.trajectory = SelectPoses(l.trajectory, keep);
    }
    if (axes_from) l.trajectory = ChangeAxes(l.trajectory, *axes_from, *axes_to);
    if (!o.transform_left.empty() || !o.transform_right.empty()) {
      l.trajectory = TransformPoses(std::move(l.trajectory), left, right);
    }
    loaded.push_back(std::move(l));
  }

  std::string association;
  if (o.associate) {
    PairingOptions pairing;
    pairing.max_time_difference_ns = max_time_diff_ns;
    pairing.estimate_time_offset_ns = time_offset_ns;
    TrajectoryPair pair = PairTrajectories(std::move(loaded[0].trajectory), std::move(loaded[1].trajectory), pairing,
                                           loaded[0].path, loaded[1].path);
    association = "associated by " + ToString(pair.method) + ": " + std::to_string(pair.matched()) + " pairs of " +
                  std::to_string(pair.gt_poses) + " and " + std::to_string(pair.est_poses) + " poses";
    if (pair.method == PairingMethod::kTimestamps) {
      association += ", largest stamp difference " + FormatFixed(static_cast<double>(pair.largest_gap_ns) * 1e-9, 6) + " s";
    }
    loaded[0].trajectory = std::move(pair.gt);
    loaded[1].trajectory = std::move(pair.est);
  }

  for (std::size_t i = 0; i < o.out_times.size(); ++i) {
    if (!loaded[i].trajectory.has_stamps()) {
      throw OptionError("--out-times", o.out_times[i],
                        loaded[i].path + " has no timestamps; expected a TUM or EuRoC file, or --times");
    }
  }
  for (std::size_t i = 0; i < o.out.size(); ++i) WriteTrajectory(o.out[i], loaded[i].trajectory, *out_format);
  for (std::size_t i = 0; i < o.out_times.size(); ++i) WriteKittiTimes(o.out_times[i], loaded[i].trajectory.t_ns);

  if (o.info_format == "json") {
    nlohmann::json files = nlohmann::json::array();
    for (const Loaded& l : loaded) {
      nlohmann::json j = SummaryJson(l, SummarizeTrajectory(l.trajectory, o.gap_factor));
      if (!o.out.empty()) j["written_to"] = o.out[static_cast<std::size_t>(&l - loaded.data())];
      files.push_back(j);
    }
    nlohmann::json j = {{"files", files}};
    if (o.associate) j["association"] = association;
    std::printf("%s\n", DumpFiniteJson(j, 2).c_str());
  } else {
    for (const Loaded& l : loaded) PrintSummary(stdout, l, SummarizeTrajectory(l.trajectory, o.gap_factor));
    if (o.associate) std::printf("%s\n", EscapeControlCharacters(association).c_str());
    for (std::size_t i = 0; i < o.out.size(); ++i) std::printf("wrote %s\n", EscapeControlCharacters(o.out[i]).c_str());
    for (std::size_t i = 0; i < o.out_times.size(); ++i) {
      std::printf("wrote %s\n", EscapeControlCharacters(o.out_times[i]).c_str());
    }
  }
  return kExitOk;
}

}  // namespace vo::cli
