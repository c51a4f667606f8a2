#include "benchmark/backends/classical_backend.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <deque>
#include <unordered_map>
#include <vector>

#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <Eigen/SVD>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "loaders/image_file.h"
#include "util/input_error.h"

namespace vo {
namespace {

struct Intrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;
};

// One frame of the window: where each track was seen, and the pose of this
// frame in the previous window frame (identity for the first).
struct WindowFrame {
  std::unordered_map<int, cv::Point2d> observations;
  Rigid3d T_prev_this;
};

struct ReprojectionError {
  ReprojectionError(double u, double v, const Intrinsics& k) : u_(u), v_(v), k_(k) {}
  // pose = [angle-axis of R_cam_world (3), t_cam_world (3)], point in the window frame.
  template <typename T>
  bool operator()(const T* const rotation, const T* const translation, const T* const point, T* residual) const {
    T p[3];
    ceres::AngleAxisRotatePoint(rotation, point, p);
    p[0] += translation[0];
    p[1] += translation[1];
    p[2] += translation[2];
    if (p[2] < T(1e-6)) return false;
    residual[0] = T(k_.fx) * p[0] / p[2] + T(k_.cx) - T(u_);
    residual[1] = T(k_.fy) * p[1] / p[2] + T(k_.cy) - T(v_);
    return true;
  }
  double u_, v_;
  Intrinsics k_;
};

// Linear triangulation (DLT) from two views with T_cam_world poses.
bool Triangulate(const Rigid3d& a, const Rigid3d& b, const Eigen::Vector2d& xa, const Eigen::Vector2d& xb,
                 Eigen::Vector3d* point) {
  Eigen::Matrix<double, 3, 4> pa, pb;
  pa << a.rotation, a.translation;
  pb << b.rotation, b.translation;
  Eigen::Matrix4d m;
  m.row(0) = xa.x() * pa.row(2) - pa.row(0);
  m.row(1) = xa.y() * pa.row(2) - pa.row(1);
  m.row(2) = xb.x() * pb.row(2) - pb.row(0);
  m.row(3) = xb.y() * pb.row(2) - pb.row(1);
  const Eigen::JacobiSVD<Eigen::Matrix4d> svd(m, Eigen::ComputeFullV);
  const Eigen::Vector4d h = svd.matrixV().col(3);
  if (std::abs(h(3)) < 1e-12) return false;
  *point = h.head<3>() / h(3);
  return (a * *point).z() > 0 && (b * *point).z() > 0;
}

// The road region of classical-metric: pixels below the horizon of a level
// camera whose ray meets flat ground at height `camera_height` below the
// camera within `max_distance` ahead and `half_width` to either side. Pitch,
// roll and slopes move the true road a little; the plane fit's RANSAC removes
// what is not road.
struct RoadRegion {
  Intrinsics k;
  double camera_height = 0, max_distance = 0, half_width = 0;
  bool Contains(double u, double v) const {
    const double below = v - k.cy;
    if (below <= 0) return false;
    const double distance = k.fy * camera_height / below;
    if (distance > max_distance) return false;
    return std::abs((u - k.cx) / k.fx * distance) < half_width;
  }
  int FirstRow() const { return static_cast<int>(std::ceil(k.cy + k.fy * camera_height / max_distance)); }
};

}  // namespace

struct ClassicalBackend::State {
  Intrinsics k;
  bool guessed = false;
  int width = 0, height = 0;
  // The previous frame's image pyramid with its derivatives: built once per
  // frame and used by the forward (as the target) and backward (as the
  // source) tracking and again by the next frame, instead of four builds per
  // frame inside calcOpticalFlowPyrLK.
  std::vector<cv::Mat> previous_pyramid;
  std::vector<cv::Point2f> points;
  std::vector<int> ids;
  int next_id = 0;
  std::deque<WindowFrame> window;
  std::optional<Rigid3d> last_step;  // the last answered T_(i-1,i)
  bool started = false;
  // classical-metric
  double camera_height = 0;
  std::optional<ScaleFilter> scale;
  cv::Mat road_mask;     // CV_8U, RoadRegion rows from road_top down
  int road_top = 0;
  std::uint64_t frame = 0;
};

ClassicalBackend::ClassicalBackend(const ClassicalOptions& options) : options_(options) {}
ClassicalBackend::~ClassicalBackend() = default;

bool ClassicalBackend::guessed_intrinsics() const { return state_ && state_->guessed; }

void ClassicalBackend::BeginSequence(const SequenceBegin& begin) {
  state_ = std::make_unique<State>();
  state_->width = begin.width;
  state_->height = begin.height;
  if (begin.camera && begin.camera->has_intrinsics()) {
    state_->k = {begin.camera->fx, begin.camera->fy, begin.camera->cx, begin.camera->cy};
  } else {
    state_->guessed = true;  // filled from the first image's size
  }
  if (options_.metric) {
    if (options_.camera_height_m) {
      state_->camera_height = *options_.camera_height_m;
    } else if (begin.camera_height && begin.camera_height->metres > 0) {
      state_->camera_height = begin.camera_height->metres;
    } else {
      throw BackendError(BackendFailure::kError,
                         "classical-metric: sequence " + begin.sequence_id +
                             " has no camera height above the road (the dataset does not record it); give it with "
                             "--method-option camera_height_m=METRES");
    }
    state_->scale.emplace(options_.scale_filter);
  }
}

void ClassicalBackend::EndSequence() { state_.reset(); }

namespace {

void Detect(const cv::Mat& gray, const ClassicalOptions& options, std::vector<cv::Point2f>& points,
            std::vector<int>& ids, int& next_id) {
  const int wanted = options.max_features - static_cast<int>(points.size());
  if (wanted <= 0) return;
  cv::Mat mask(gray.size(), CV_8U, cv::Scalar(255));
  const int radius = std::max(1, static_cast<int>(options.min_feature_distance_px));
  for (const cv::Point2f& p : points) cv::circle(mask, p, radius, cv::Scalar(0), -1);
  std::vector<cv::Point2f> corners;
  cv::goodFeaturesToTrack(gray, corners, wanted, options.feature_quality, options.min_feature_distance_px, mask);
  for (const cv::Point2f& c : corners) {
    points.push_back(c);
    ids.push_back(next_id++);
  }
}

// T_cam_world of every window frame, the world being the window's first camera.
std::vector<Rigid3d> WindowCameraFromWorld(const std::deque<WindowFrame>& window) {
  std::vector<Rigid3d> cam_from_world(window.size());
  Rigid3d world_from_cam;
  for (std::size_t i = 0; i < window.size(); ++i) {
    if (i > 0) world_from_cam = world_from_cam * window[i].T_prev_this;
    cam_from_world[i] = world_from_cam.Inverse();
  }
  return cam_from_world;
}

// Bundle adjustment over the window. Returns false (and leaves the window
// alone) when too few points are usable or the solver fails.
bool RefineWindow(std::deque<WindowFrame>& window, const Intrinsics& k, const ClassicalOptions& options) {
  const std::size_t n = window.size();
  const std::vector<Rigid3d> cam_from_world = WindowCameraFromWorld(window);
  // Tracks seen at least twice in the window, triangulated from their first and last views.
  struct Track {
    std::vector<std::pair<std::size_t, cv::Point2d>> views;
  };
  std::unordered_map<int, Track> tracks;
  for (std::size_t i = 0; i < n; ++i) {
    for (const auto& [id, uv] : window[i].observations) tracks[id].views.emplace_back(i, uv);
  }
  auto normalized = [&k](const cv::Point2d& uv) { return Eigen::Vector2d((uv.x - k.cx) / k.fx, (uv.y - k.cy) / k.fy); };
  std::vector<std::pair<const Track*, Eigen::Vector3d>> points;
  for (const auto& [id, track] : tracks) {
    if (track.views.size() < 2) continue;
    const auto& [ia, uva] = track.views.front();
    const auto& [ib, uvb] = track.views.back();
    Eigen::Vector3d x;
    if (!Triangulate(cam_from_world[ia], cam_from_world[ib], normalized(uva), normalized(uvb), &x)) continue;
    // Enough parallax for a usable depth: the rays differ by at least ~0.3 degrees.
    const Eigen::Vector3d ray_a = x - cam_from_world[ia].Inverse().translation;
    const Eigen::Vector3d ray_b = x - cam_from_world[ib].Inverse().translation;
    const double cos_angle = ray_a.normalized().dot(ray_b.normalized());
    if (cos_angle > std::cos(0.3 * M_PI / 180.0)) continue;
    points.emplace_back(&track, x);
  }
  if (points.size() < 30) return false;
  if (points.size() > static_cast<std::size_t>(options.max_points)) {
    // Keep the longest tracks: they tie the most frames together.
    std::nth_element(points.begin(), points.begin() + options.max_points, points.end(),
                     [](const auto& a, const auto& b) { return a.first->views.size() > b.first->views.size(); });
    points.resize(static_cast<std::size_t>(options.max_points));
  }
  std::vector<std::array<double, 3>> rotations(n), translations(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Matrix3d r = cam_from_world[i].rotation;  // column-major, as ceres expects
    ceres::RotationMatrixToAngleAxis(r.data(), rotations[i].data());
    for (int j = 0; j < 3; ++j) translations[i][static_cast<std::size_t>(j)] = cam_from_world[i].translation(j);
  }
  std::vector<std::array<double, 3>> xyz(points.size());
  ceres::Problem problem;
  for (std::size_t p = 0; p < points.size(); ++p) {
    for (int j = 0; j < 3; ++j) xyz[p][static_cast<std::size_t>(j)] = points[p].second(j);
    for (const auto& [i, uv] : points[p].first->views) {
      auto* cost = new ceres::AutoDiffCostFunction<ReprojectionError, 2, 3, 3, 3>(new ReprojectionError(uv.x, uv.y, k));
      problem.AddResidualBlock(cost, new ceres::HuberLoss(options.huber_px), rotations[i].data(),
                               translations[i].data(), xyz[p].data());
    }
  }
  // Gauge: the first pose fixed, and the second's translation kept on the
  // sphere of its current length (the first step's length fixes the scale).
  // Both frames must be seen by a kept point: Ceres aborts the process when
  // a block that no residual uses is set constant (seen on a snow clip,
  // where every long track started after the window's first frame).
  if (!problem.HasParameterBlock(rotations[0].data()) || !problem.HasParameterBlock(translations[1].data())) {
    return false;
  }
  problem.SetParameterBlockConstant(rotations[0].data());
  problem.SetParameterBlockConstant(translations[0].data());
  const double first_step =
      std::sqrt(translations[1][0] * translations[1][0] + translations[1][1] * translations[1][1] +
                translations[1][2] * translations[1][2]);
  if (first_step < 1e-9) return false;
  problem.SetManifold(translations[1].data(), new ceres::SphereManifold<3>());
  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::DENSE_SCHUR;
  solver.max_num_iterations = options.max_iterations;
  // Stop when an iteration lowers the cost by less than 0.1 %: the RMS
  // reprojection error then moves by < 0.05 %, far below the tracker's
  // ~0.1 px noise. The default (1e-6) ran 10 iterations a frame on average
  // against 4.4 for the same trajectories (KITTI 06: ATE within 1 mm), and
  // the adjustment was a third of the pipeline's time.
  solver.function_tolerance = 1e-3;
  solver.num_threads = 1;
  solver.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  if (!summary.IsSolutionUsable()) return false;
  std::vector<Rigid3d> refined(n);
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::Matrix3d r;
    ceres::AngleAxisToRotationMatrix(rotations[i].data(), r.data());
    refined[i] = Rigid3d(r, Eigen::Vector3d(translations[i][0], translations[i][1], translations[i][2])).Inverse();
  }
  const Rigid3d before = window[n - 1].T_prev_this;
  const Rigid3d after = RelativePose(refined[n - 2], refined[n - 1]);
  // A refinement that swings the newest step by more than 5 degrees has
  // fallen into a bad minimum; the two-view estimate is kept instead.
  if (RotationAngle(before.rotation.transpose() * after.rotation) > 5.0 * M_PI / 180.0) return false;
  if (after.translation.norm() < 1e-9 ||
      before.translation.normalized().dot(after.translation.normalized()) < std::cos(20.0 * M_PI / 180.0)) {
    return false;
  }
  for (std::size_t i = 1; i < n; ++i) window[i].T_prev_this = RelativePose(refined[i - 1], refined[i]);
  return true;
}

// Below this parallax a road point's depth is too uncertain to help: its
// relative height error (angular noise / parallax) would exceed ~10 % for
// half a pixel of noise at f ~ 400 px.
constexpr double kMinGroundParallaxRad = 0.7 * M_PI / 180.0;

// The road candidates of the newest window frame, triangulated from the
// previous frame, in the newest camera's frame and the window's units. Two
// views, not the track's whole life in the window: the height is then in
// units of the newest step itself, so height and step share every error of
// that one relative pose (an older view would add the errors of the older
// steps' relative lengths, which measured on KITTI 06 tripled the scatter of
// the per-frame fits).
std::vector<GroundPoint> GroundCandidates(const std::deque<WindowFrame>& window, const Intrinsics& k,
                                          const RoadRegion& road) {
  std::vector<GroundPoint> out;
  const std::size_t n = window.size();
  if (n < 2) return out;
  const Rigid3d previous;  // the previous camera as the origin
  const Rigid3d newest = window[n - 1].T_prev_this.Inverse();
  const Eigen::Vector3d newest_centre = window[n - 1].T_prev_this.translation;
  auto normalized = [&k](const cv::Point2d& uv) { return Eigen::Vector2d((uv.x - k.cx) / k.fx, (uv.y - k.cy) / k.fy); };
  for (const auto& [id, uv] : window[n - 1].observations) {
    if (!road.Contains(uv.x, uv.y)) continue;
    const auto seen = window[n - 2].observations.find(id);
    if (seen == window[n - 2].observations.end()) continue;
    Eigen::Vector3d x;
    if (!Triangulate(previous, newest, normalized(seen->second), normalized(uv), &x)) continue;
    const Eigen::Vector3d ray_b = x - newest_centre;
    const double parallax = std::acos(std::clamp(x.normalized().dot(ray_b.normalized()), -1.0, 1.0));
    if (parallax >= kMinGroundParallaxRad) out.push_back({newest * x, parallax});
  }
  return out;
}

// Corners in the road region up to `options.ground_features` tracks there.
void DetectRoad(const cv::Mat& gray, const ClassicalOptions& options, const RoadRegion& road, const cv::Mat& road_mask,
                int road_top, std::vector<cv::Point2f>& points, std::vector<int>& ids, int& next_id) {
  if (road_mask.empty()) return;
  int inside = 0;
  for (const cv::Point2f& p : points) inside += road.Contains(p.x, p.y) ? 1 : 0;
  // On top of max_features: facades would otherwise take the whole budget.
  const int wanted = options.ground_features - inside;
  if (wanted <= 0) return;
  cv::Mat mask = road_mask.clone();
  const int radius = std::max(1, static_cast<int>(options.min_feature_distance_px));
  for (const cv::Point2f& p : points) {
    if (p.y >= static_cast<float>(road_top)) cv::circle(mask, cv::Point2f(p.x, p.y - static_cast<float>(road_top)), radius, cv::Scalar(0), -1);
  }
  std::vector<cv::Point2f> corners;
  const cv::Mat strip = gray.rowRange(road_top, gray.rows);
  cv::goodFeaturesToTrack(strip, corners, wanted, options.feature_quality, options.min_feature_distance_px, mask);
  for (const cv::Point2f& c : corners) {
    points.emplace_back(c.x, c.y + static_cast<float>(road_top));
    ids.push_back(next_id++);
  }
}

// The metric length of the newest window step: the road plane's height in
// window units against the known camera height, through the scale filter.
// A step the road did not measure (too few road points, or the fit gated
// out) keeps the previous step's speed as far as the filter's uncertainty
// allows (ScaleFilter::Prior): the window's unit drifts without a fit, and on
// a snow-covered road, where there is none for a whole clip, following it made
// the steps grow 78-fold in 190 frames. Before the first fit of a sequence the
// previous step's length is kept outright (1 m after a start).
// `previous_length` is 0 before the sequence's first answered step.
double MetricLength(ScaleFilter& filter, const std::deque<WindowFrame>& window, const Intrinsics& k,
                    const RoadRegion& road, std::uint64_t frame, const GroundFitOptions& fit,
                    const ScaleFilterOptions& filter_options, double previous_length,
                    ClassicalStats& stats) {
  filter.Predict();
  const std::vector<GroundPoint> candidates = GroundCandidates(window, k, road);
  stats.last_ground_points = static_cast<double>(candidates.size());
  bool measured = false;
  if (const std::optional<GroundPlane> plane = FitGroundPlane(candidates, fit, frame)) {
    ++stats.ground_fits;
    stats.last_height_units = plane->height;
    measured = filter.Update(road.camera_height / plane->height, plane->relative_sigma);
    if (!measured) ++stats.ground_rejected;
  }
  const double units = window.back().T_prev_this.translation.norm();
  const bool prior = !measured && previous_length > 0 && units > 0;
  if (prior) {
    ++stats.constant_speed_steps;
    filter.Prior(previous_length / units, filter_options.speed_change_per_frame);
  }
  const std::optional<double> metres_per_unit = filter.metres_per_unit();
  if (!metres_per_unit) {
    ++stats.unscaled_steps;
    return prior ? previous_length : units;
  }
  return *metres_per_unit * units;
}

}  // namespace

std::optional<Rigid3d> ClassicalBackend::ProcessFrame(const FrameInput& frame) {
  if (!state_) throw BackendError(BackendFailure::kError, "classical: frame before BeginSequence");
  State& s = *state_;
  ++stats_.frames;
  cv::Mat gray;
  if (!frame.image.empty()) {
    if (frame.image.channels() == 3) {
      cv::cvtColor(frame.image, gray, cv::COLOR_BGR2GRAY);
    } else {
      gray = frame.image;
    }
  } else {
    try {
      gray = DecodeImageFile(frame.image_path, cv::IMREAD_GRAYSCALE);
    } catch (const InputError& e) {
      throw BackendError(BackendFailure::kError, std::string("classical: ") + e.what());
    }
  }
  if (gray.depth() != CV_8U) throw BackendError(BackendFailure::kError, "classical: the image is not 8-bit");
  if (s.guessed && s.k.fx == 0) {
    const double f = 0.8 * std::max(gray.cols, gray.rows);
    s.k = {f, f, 0.5 * gray.cols, 0.5 * gray.rows};
  }
  const RoadRegion road{s.k, s.camera_height, options_.ground_max_distance_m, options_.ground_half_width_m};
  if (options_.metric && s.road_mask.empty()) {
    s.road_top = std::clamp(road.FirstRow(), 0, gray.rows);
    s.road_mask = cv::Mat::zeros(gray.rows - s.road_top, gray.cols, CV_8U);
    for (int v = 0; v < s.road_mask.rows; ++v) {
      unsigned char* row = s.road_mask.ptr<unsigned char>(v);
      for (int u = 0; u < s.road_mask.cols; ++u) row[u] = road.Contains(u + 0.5, v + s.road_top + 0.5) ? 255 : 0;
    }
  }
  const cv::Size lk_window(options_.lk_window_px, options_.lk_window_px);
  std::vector<cv::Mat> pyramid;
  cv::buildOpticalFlowPyramid(gray, pyramid, lk_window, options_.lk_levels, true);
  auto detect = [&](const cv::Mat& image) {
    Detect(image, options_, s.points, s.ids, s.next_id);
    if (options_.metric) DetectRoad(image, options_, road, s.road_mask, s.road_top, s.points, s.ids, s.next_id);
  };

  auto restart = [&](const cv::Mat& image) {
    s.points.clear();
    s.ids.clear();
    detect(image);
    s.window.clear();
    WindowFrame first;
    for (std::size_t j = 0; j < s.points.size(); ++j) first.observations[s.ids[j]] = s.points[j];
    s.window.push_back(std::move(first));
    s.previous_pyramid = pyramid;
  };
  if (!s.started) {
    s.started = true;
    restart(gray);
    return std::nullopt;
  }
  ++stats_.steps;
  ++s.frame;
  auto fallback = [&]() {
    ++stats_.fallbacks;
    restart(gray);
    const Rigid3d step = s.last_step ? *s.last_step : Rigid3d(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 1));
    // The window starts over in new units (its first step is one unit long):
    // assume the speed holds over the gap until the road says otherwise.
    if (s.scale) s.scale->Restart(step.translation.norm(), 0.2);
    s.last_step = step;
    return step;
  };

  std::vector<cv::Point2f> tracked, back;
  std::vector<unsigned char> status, back_status;
  std::vector<float> error;
  if (s.points.empty()) return fallback();
  cv::calcOpticalFlowPyrLK(s.previous_pyramid, pyramid, s.points, tracked, status, error, lk_window, options_.lk_levels);
  cv::calcOpticalFlowPyrLK(pyramid, s.previous_pyramid, tracked, back, back_status, error, lk_window, options_.lk_levels);
  std::vector<cv::Point2f> p0, p1;
  std::vector<int> kept_ids;
  for (std::size_t j = 0; j < s.points.size(); ++j) {
    if (!status[j] || !back_status[j]) continue;
    if (cv::norm(back[j] - s.points[j]) > options_.max_forward_backward_px) continue;
    if (tracked[j].x < 0 || tracked[j].y < 0 || tracked[j].x >= static_cast<float>(gray.cols) ||
        tracked[j].y >= static_cast<float>(gray.rows)) {
      continue;
    }
    p0.push_back(s.points[j]);
    p1.push_back(tracked[j]);
    kept_ids.push_back(s.ids[j]);
  }
  stats_.last_tracks = p0.size();
  stats_.last_inliers = 0;
  if (static_cast<int>(p0.size()) < std::max(options_.min_inliers, 8)) return fallback();

  const cv::Matx33d K(s.k.fx, 0, s.k.cx, 0, s.k.fy, s.k.cy, 0, 0, 1);
  cv::Mat mask;
  cv::Mat E = cv::findEssentialMat(p0, p1, K, cv::RANSAC, options_.ransac_confidence, options_.ransac_threshold_px,
                                   mask);
  if (E.rows < 3 || E.cols != 3) return fallback();
  if (E.rows > 3) E = E.rowRange(0, 3).clone();  // several solutions: the first is RANSAC's best
  cv::Mat R, t;
  const int inliers = cv::recoverPose(E, p0, p1, K, R, t, mask);
  stats_.last_inliers = static_cast<std::size_t>(inliers);
  if (inliers < options_.min_inliers) return fallback();
  Eigen::Matrix3d r_cur_prev;
  Eigen::Vector3d t_cur_prev;
  cv::cv2eigen(R, r_cur_prev);
  cv::cv2eigen(t, t_cur_prev);
  Rigid3d step = Rigid3d(r_cur_prev, t_cur_prev).Inverse();  // recoverPose gives x_cur = R x_prev + t
  step.translation.normalize();

  // Inlier tracks go on; the rest are dropped, then new corners fill the image.
  s.points.clear();
  s.ids.clear();
  for (std::size_t j = 0; j < p1.size(); ++j) {
    if (mask.at<unsigned char>(static_cast<int>(j)) == 0) continue;
    s.points.push_back(p1[j]);
    s.ids.push_back(kept_ids[j]);
  }
  // The window's own units: the new step starts at the previous step's length.
  WindowFrame current;
  const double length = s.window.size() >= 2 ? s.window.back().T_prev_this.translation.norm() : 1.0;
  current.T_prev_this = Rigid3d(step.rotation, step.translation * length);
  for (std::size_t j = 0; j < s.points.size(); ++j) current.observations[s.ids[j]] = s.points[j];
  if (static_cast<int>(s.points.size()) < options_.min_features) {
    Detect(gray, options_, s.points, s.ids, s.next_id);
  }
  if (options_.metric) DetectRoad(gray, options_, road, s.road_mask, s.road_top, s.points, s.ids, s.next_id);
  // Features born on this frame are observed here, so later frames can use them.
  for (std::size_t j = 0; j < s.points.size(); ++j) current.observations.emplace(s.ids[j], s.points[j]);
  s.window.push_back(std::move(current));
  while (s.window.size() > static_cast<std::size_t>(std::max(options_.window, 2))) {
    s.window.pop_front();
    s.window.front().T_prev_this = Rigid3d();
  }
  if (options_.window >= 2 && s.window.size() >= 2 && RefineWindow(s.window, s.k, options_)) {
    ++stats_.refinements;
    const Rigid3d& refined = s.window.back().T_prev_this;
    step = Rigid3d(refined.rotation, refined.translation.normalized());
  }
  if (s.scale) {
    const double previous_length = s.last_step ? s.last_step->translation.norm() : 0.0;  // 0: none yet
    step.translation *= MetricLength(*s.scale, s.window, s.k, road, s.frame, options_.ground_fit,
                                     options_.scale_filter, previous_length, stats_);
  }
  s.previous_pyramid = pyramid;
  const std::size_t estimated = stats_.steps - stats_.fallbacks;
  stats_.mean_inliers += (static_cast<double>(inliers) - stats_.mean_inliers) / static_cast<double>(estimated);
  s.last_step = step;
  return step;
}

ClassicalOptions ParseClassicalOptions(const std::map<std::string, std::string>& values, const std::string& origin,
                                       bool metric) {
  ClassicalOptions options;
  options.metric = metric;
  const std::string method = metric ? "classical-metric" : "classical";
  auto integer = [&](const std::string& key, const std::string& text, int low) {
    int value = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (ec != std::errc() || end != text.data() + text.size() || value < low) {
      throw InputError(origin, 0,
                       method + " option " + key + "='" + text + "'; expected an integer >= " + std::to_string(low));
    }
    return value;
  };
  auto real = [&](const std::string& key, const std::string& text, double high = 1e300) {
    double value = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (ec != std::errc() || end != text.data() + text.size() || !(value > 0) || !(value <= high)) {
      char bound[32] = "";
      if (high < 1e300) std::snprintf(bound, sizeof bound, " <= %g", high);
      throw InputError(origin, 0, method + " option " + key + "='" + text + "'; expected a positive number" + bound);
    }
    return value;
  };
  const std::string common =
      "max_features, min_features, min_inliers, window, max_iterations, max_points, lk_window_px, lk_levels, huber_px, "
      "ransac_threshold_px";
  const std::string ground =
      "camera_height_m, ground_max_distance_m, ground_half_width_m, ground_features, ground_min_points, "
      "ground_inlier_ratio, ground_max_tilt_deg, scale_drift, scale_measurement_floor, scale_speed_change";
  for (const auto& [key, text] : values) {
    if (key == "max_features") options.max_features = integer(key, text, 8);
    else if (key == "min_features") options.min_features = integer(key, text, 0);
    else if (key == "min_inliers") options.min_inliers = integer(key, text, 5);
    else if (key == "window") options.window = integer(key, text, 0);
    else if (key == "max_iterations") options.max_iterations = integer(key, text, 1);
    else if (key == "max_points") options.max_points = integer(key, text, 30);
    else if (key == "lk_window_px") options.lk_window_px = integer(key, text, 5);
    else if (key == "lk_levels") options.lk_levels = integer(key, text, 0);
    else if (key == "huber_px") options.huber_px = real(key, text);
    else if (key == "ransac_threshold_px") options.ransac_threshold_px = real(key, text);
    else if (metric && key == "camera_height_m") options.camera_height_m = real(key, text, 10.0);
    else if (metric && key == "ground_max_distance_m") options.ground_max_distance_m = real(key, text);
    else if (metric && key == "ground_half_width_m") options.ground_half_width_m = real(key, text);
    else if (metric && key == "ground_features") options.ground_features = integer(key, text, 0);
    else if (metric && key == "ground_min_points") {
      options.ground_fit.min_points = static_cast<std::size_t>(integer(key, text, 3));
    } else if (metric && key == "ground_inlier_ratio") options.ground_fit.inlier_ratio = real(key, text, 1.0);
    else if (metric && key == "ground_max_tilt_deg") options.ground_fit.max_tilt_deg = real(key, text, 89.0);
    else if (metric && key == "scale_drift") options.scale_filter.drift_per_frame = real(key, text, 1.0);
    else if (metric && key == "scale_measurement_floor") options.scale_filter.measurement_floor = real(key, text, 1.0);
    else if (metric && key == "scale_speed_change") options.scale_filter.speed_change_per_frame = real(key, text, 1.0);
    else {
      throw InputError(origin, 0,
                       "unknown " + method + " option '" + key + "'; expected " + common +
                           (metric ? ", " + ground : " (the ground-plane options are classical-metric's)"));
    }
  }
  return options;
}

std::unique_ptr<ClassicalBackend> MakeClassicalBackend(const ClassicalOptions& options) {
  return std::make_unique<ClassicalBackend>(options);
}

}  // namespace vo
