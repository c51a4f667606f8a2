#pragma once

#include <cstddef>
#include <string>

#include <CLI/CLI.hpp>

#include "metrics/evaluation_run.h"

namespace vo::cli {

// The command-line options of vo::EvalRequest (metrics/evaluation_run.h),
// registered in one place for every command that scores: eval and plot take
// all of them, run the RPE ones. What they mean is decided by
// vo::MakeEvalSettings, the one eval path of `vo-bench eval`, `vo-bench plot`
// and vobench.evaluate: unknown names and impossible values are OptionErrors
// (exit 2) naming the option and the value as typed.
class EvalRequestOptions {
 public:
  // --protocol, --align, --align-frames, --align-origin, --yaw-axis and the RPE's.
  void AddScoring(CLI::App& app);
  // --rpe-delta, --rpe-unit, --rpe-pairs, --rpe-pairs-from, --rpe-delta-tol.
  void AddRpe(CLI::App& app);
  // Formats, axes, stamps, association, crop and interpolation.
  void AddPairing(CLI::App& app);
  // The request as typed after parsing: each optional field set only when its
  // option was given (so that the protocol's value applies otherwise).
  EvalRequest Request(const CLI::App& app) const;
  // The fields a command sets itself (--allow-missing, a protocol of its own).
  EvalRequest& request() { return request_; }

 private:
  EvalRequest request_;
  // Plain values for CLI11; moved into the request when given.
  std::size_t align_frames_ = 0;
  double rpe_delta_ = 1.0;
  std::string rpe_unit_, rpe_pairs_, rpe_pairs_from_;
  double rpe_delta_tol_ = 0.1;
  double t_start_s_ = 0.0, t_end_s_ = 0.0;
  double max_interpolation_gap_s_ = 0.0;
};

}  // namespace vo::cli
