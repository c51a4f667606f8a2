#include "cli/scoring_options.h"

namespace vo::cli {

void EvalRequestOptions::AddScoring(CLI::App& app) {
  EvalRequest& r = request_;
  app.add_option("--protocol", r.protocol,
                 "evaluation protocol: zerovo (paper, per-sequence means), kitti (devkit, pooled) or evo (evo's "
                 "conventions)")
      ->capture_default_str();
  app.add_option("--align", r.align,
                 "alignment of the estimate: none, scale, scale-7dof, se3, sim3, posyaw, per-frame-scale")
      ->capture_default_str();
  app.add_option("--align-frames", align_frames_, "estimate the alignment on the first N poses only (default: all)");
  app.add_flag("--align-origin", r.align_origin,
               "then move the estimate's first pose onto GT's (with --align none, scale or scale-7dof)");
  app.add_option("--yaw-axis", r.yaw_axis, "posyaw: the vertical axis, x, y or z (KITTI camera poses: y)")
      ->capture_default_str();
  AddRpe(app);
}

void EvalRequestOptions::AddRpe(CLI::App& app) {
  app.add_option("--rpe-delta", rpe_delta_, "RPE pair distance (default: the protocol's, 1 frame)");
  app.add_option("--rpe-unit", rpe_unit_, "RPE delta unit: frames, m, deg or rad (evo's f, d, r too)");
  app.add_option("--rpe-pairs", rpe_pairs_, "RPE pairs: consecutive (evo's default) or all (evo --all_pairs)");
  app.add_option("--rpe-pairs-from", rpe_pairs_from_,
                 "where RPE distances are measured: gt (evo --pairs_from_reference) or est (evo's default)");
  app.add_option("--rpe-delta-tol", rpe_delta_tol_,
                 "all pairs by m/deg/rad: accepted deviation from the delta, as a fraction of it (evo --delta_tol)")
      ->capture_default_str();
}

void EvalRequestOptions::AddPairing(CLI::App& app) {
  EvalRequest& r = request_;
  app.add_option("--t-start", t_start_s_, "keep pairs stamped at or after this time (s, the files' clock)");
  app.add_option("--t-end", t_end_s_, "keep pairs stamped at or before this time (s, the files' clock)");
  app.add_flag("--interpolate-gt", r.interpolate_gt,
               "pair each estimate stamp with GT interpolated on SE(3) instead of the nearest GT stamp");
  app.add_option("--max-interpolation-gap", max_interpolation_gap_s_,
                 "--interpolate-gt: longest GT interval to interpolate across (s; default twice the median GT step)");
  app.add_option("--gt-format", r.gt_format, "GT file format: auto, kitti, tum, euroc")->capture_default_str();
  app.add_option("--est-format", r.est_format, "estimate file format: auto, kitti, tum, euroc")->capture_default_str();
  app.add_option("--gt-axes", r.gt_axes,
                 "axes of the GT file: rdf (camera: x right, y down, z forward; KITTI), ned (TartanAir), flu, enu")
      ->capture_default_str();
  app.add_option("--est-axes", r.est_axes,
                 "axes of the estimate files: rdf, ned (TartanVO's output), flu or enu; converted to camera axes")
      ->capture_default_str();
  app.add_option("--gt-times", r.gt_times, "KITTI times.txt giving the GT file's stamps (to pair with TUM estimates)");
  app.add_option("--max-time-diff", r.max_time_diff, "timestamp association tolerance in seconds")
      ->capture_default_str();
  app.add_option("--time-offset", r.time_offset, "seconds added to estimate stamps before association")
      ->capture_default_str();
  app.add_flag("--strict-stamps", r.strict_stamps,
               "reject files with a repeated timestamp instead of keeping its first pose");
}

EvalRequest EvalRequestOptions::Request(const CLI::App& app) const {
  EvalRequest r = request_;
  // An option this command did not register (run takes only the RPE ones) was not given.
  const auto given = [&](const char* name) {
    try {
      return app.count(name) > 0;
    } catch (const CLI::OptionNotFound&) {
      return false;
    }
  };
  if (given("--align-frames")) r.align_frames = align_frames_;
  if (given("--rpe-delta")) r.rpe_delta = rpe_delta_;
  if (given("--rpe-unit")) r.rpe_unit = rpe_unit_;
  if (given("--rpe-pairs")) r.rpe_pairs = rpe_pairs_;
  if (given("--rpe-pairs-from")) r.rpe_pairs_from = rpe_pairs_from_;
  if (given("--rpe-delta-tol")) r.rpe_delta_tol = rpe_delta_tol_;
  if (given("--t-start")) r.t_start = t_start_s_;
  if (given("--t-end")) r.t_end = t_end_s_;
  if (given("--max-interpolation-gap")) r.max_interpolation_gap = max_interpolation_gap_s_;
  return r;
}

}  // namespace vo::cli
