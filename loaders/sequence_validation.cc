#include "loaders/sequence_validation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "gta_capture_format/capture_io.h"
#include "loaders/condition_vocabulary.h"
#include "loaders/image_file.h"
#include "loaders/loader.h"
#include "loaders/youtube.h"
#include "util/input_error.h"

namespace vo {
namespace fs = std::filesystem;

namespace {

constexpr double kPi = 3.14159265358979323846;

std::string Number(double value, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  return buffer;
}

// Issues of one check, capped at kMaxIssuesPerCheck per sequence.
class CappedIssues {
 public:
  CappedIssues(ValidationReport& report, IssueSeverity severity, std::string what)
      : report_(report), severity_(severity), what_(std::move(what)) {}
  ~CappedIssues() {
    if (count_ > kMaxIssuesPerCheck) {
      report_.issues.push_back({severity_, "", 0, -1,
                                "... and " + std::to_string(count_ - kMaxIssuesPerCheck) + " more frames with " + what_});
    }
  }
  CappedIssues(const CappedIssues&) = delete;
  CappedIssues& operator=(const CappedIssues&) = delete;

  void Add(const std::string& file, std::int64_t frame, const std::string& message) {
    if (++count_ <= kMaxIssuesPerCheck) report_.issues.push_back({severity_, file, 0, frame, message});
  }

 private:
  ValidationReport& report_;
  IssueSeverity severity_;
  std::string what_;
  std::size_t count_ = 0;
};

std::string PoseOrigin(const Sequence& sequence, const std::string& origin) {
  if (!origin.empty()) return origin;
  const auto gt = sequence.metadata.find("gt");
  if (gt != sequence.metadata.end() && gt->is_string()) return gt->get<std::string>();
  return "";
}

double Seconds(std::int64_t ns) { return static_cast<double>(ns) * 1e-9; }

}  // namespace

void ValidateTimestamps(const Sequence& sequence, const std::string& origin, ValidationReport& report) {
  const std::vector<Frame>& frames = sequence.frames;
  if (frames.empty()) {
    // A loader that knows why (an AV2 log without the camera's folder) says so
    // in metadata: that is a gap in the download, not broken data.
    const auto why = sequence.metadata.find("missing_camera");
    if (why != sequence.metadata.end()) {
      report.issues.push_back({IssueSeverity::kWarning, origin, 0, -1,
                               "sequence " + sequence.id + " has no frames: missing camera (" +
                                   (sequence.metadata.contains(kNoFramesKey) ? NoFramesReason(sequence)
                                    : why->is_string()                       ? why->get<std::string>()
                                                                             : why->dump()) +
                                   ")"});
    } else {
      report.issues.push_back(
          {IssueSeverity::kError, origin, 0, -1, "sequence " + sequence.id + " has no frames: " + NoFramesReason(sequence)});
    }
    return;
  }
  std::vector<std::int64_t> steps;
  {
    CappedIssues duplicates(report, IssueSeverity::kError, "repeated timestamps");
    CappedIssues backwards(report, IssueSeverity::kError, "timestamps going backwards");
    for (std::size_t i = 1; i < frames.size(); ++i) {
      const std::int64_t step = frames[i].t_ns - frames[i - 1].t_ns;
      const std::string pair = "frames " + std::to_string(frames[i - 1].index) + " and " + std::to_string(frames[i].index);
      if (step == 0) {
        duplicates.Add(origin, frames[i].index,
                       "duplicate timestamp: " + pair + " both at t_ns " + std::to_string(frames[i].t_ns) +
                           "; expected strictly increasing timestamps");
      } else if (step < 0) {
        backwards.Add(origin, frames[i].index,
                      "timestamp goes backwards: " + pair + " at t_ns " + std::to_string(frames[i - 1].t_ns) + " then " +
                          std::to_string(frames[i].t_ns) + "; expected strictly increasing timestamps");
      } else {
        steps.push_back(step);
      }
    }
  }
  if (steps.empty()) return;
  std::vector<std::int64_t> sorted = steps;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
  const std::int64_t median = sorted[sorted.size() / 2];
  const double rate_hz = 1.0 / Seconds(median);
  if (rate_hz < kMinPlausibleRateHz || rate_hz > kMaxPlausibleRateHz) {
    report.issues.push_back({IssueSeverity::kWarning, origin, 0, -1,
                             "median frame rate " + Number(rate_hz, 3) + " Hz; expected " +
                                 Number(kMinPlausibleRateHz, 0) + ".." + Number(kMaxPlausibleRateHz, 0) + " Hz"});
  }
  CappedIssues gaps(report, IssueSeverity::kWarning, "gaps");
  for (std::size_t i = 1; i < frames.size(); ++i) {
    const std::int64_t step = frames[i].t_ns - frames[i - 1].t_ns;
    if (step > 0 && static_cast<double>(step) > kMaxGapInMedianPeriods * static_cast<double>(median)) {
      gaps.Add(origin, frames[i].index,
               "gap of " + Number(Seconds(step), 3) + " s before frame " + std::to_string(frames[i].index) + " (" +
                   Number(static_cast<double>(step) / static_cast<double>(median), 1) + "x the median period " +
                   Number(Seconds(median), 4) + " s); expected at most " + Number(kMaxGapInMedianPeriods, 0) + "x");
    }
  }
}

void ValidatePoses(const Sequence& sequence, const std::string& origin, ValidationReport& report) {
  if (!sequence.has_gt) return;
  const std::string file = PoseOrigin(sequence, origin);
  CappedIssues missing(report, IssueSeverity::kWarning, "no GT pose");
  CappedIssues broken(report, IssueSeverity::kError, "invalid poses");
  CappedIssues fast(report, IssueSeverity::kWarning, "implausible speed");
  CappedIssues accelerating(report, IssueSeverity::kWarning, "implausible acceleration");
  CappedIssues turning(report, IssueSeverity::kWarning, "implausible yaw rate");

  // The previous two valid poses, for the finite differences.
  const Frame* previous = nullptr;
  Eigen::Vector3d previous_velocity = Eigen::Vector3d::Zero();
  bool has_previous_velocity = false;
  std::int64_t previous_step_ns = 0;
  for (const Frame& frame : sequence.frames) {
    if (!frame.T_world_cam) {
      missing.Add(file, frame.index, "frame " + std::to_string(frame.index) + " has no GT pose; expected one per frame");
      previous = nullptr;
      has_previous_velocity = false;
      continue;
    }
    const Rigid3d& pose = *frame.T_world_cam;
    if (!pose.rotation.allFinite() || !pose.translation.allFinite()) {
      broken.Add(file, frame.index, "frame " + std::to_string(frame.index) + ": pose is not finite (NaN or Inf)");
      previous = nullptr;
      has_previous_velocity = false;
      continue;
    }
    if (!IsRotation(pose.rotation, kValidPoseRotationTolerance)) {
      broken.Add(file, frame.index,
                 "frame " + std::to_string(frame.index) + ": rotation is not a rotation (orthonormality error " +
                     Number(OrthonormalityError(pose.rotation), 6) + ", det " + Number(pose.rotation.determinant(), 6) +
                     "); expected R^T R = I within " + Number(kValidPoseRotationTolerance, 4) + " and det R = +1");
      previous = nullptr;
      has_previous_velocity = false;
      continue;
    }
    if (previous != nullptr && frame.t_ns > previous->t_ns) {
      const std::int64_t step_ns = frame.t_ns - previous->t_ns;
      const double dt = Seconds(step_ns);
      const Eigen::Vector3d velocity = (pose.translation - previous->T_world_cam->translation) / dt;
      const std::string at = "frame " + std::to_string(frame.index) + " (from frame " + std::to_string(previous->index) + ")";
      const double speed = velocity.norm();
      if (speed > kMaxPlausibleSpeedMps) {
        fast.Add(file, frame.index,
                 "implausible speed " + Number(speed, 1) + " m/s at " + at + "; expected at most " +
                     Number(kMaxPlausibleSpeedMps, 0) + " m/s");
      }
      if (has_previous_velocity) {
        const double accel = (velocity - previous_velocity).norm() / (Seconds(step_ns + previous_step_ns) / 2.0);
        if (accel > kMaxPlausibleAccelerationMps2) {
          accelerating.Add(file, frame.index,
                           "implausible acceleration " + Number(accel, 1) + " m/s^2 at " + at + "; expected at most " +
                               Number(kMaxPlausibleAccelerationMps2, 0) + " m/s^2");
        }
      }
      const Eigen::Matrix3d relative = previous->T_world_cam->rotation.transpose() * pose.rotation;
      const double yaw_rate = std::abs(std::atan2(relative(0, 2), relative(2, 2))) * 180.0 / kPi / dt;
      if (yaw_rate > kMaxPlausibleYawRateDegPerS) {
        turning.Add(file, frame.index,
                    "implausible yaw rate " + Number(yaw_rate, 1) + " deg/s at " + at + "; expected at most " +
                        Number(kMaxPlausibleYawRateDegPerS, 0) + " deg/s");
      }
      previous_velocity = velocity;
      has_previous_velocity = true;
      previous_step_ns = step_ns;
    } else {
      has_previous_velocity = false;
    }
    previous = &frame;
  }
}

void ValidateCamera(const Camera& camera, const std::string& origin, std::int64_t frame, ValidationReport& report) {
  const std::string where = frame >= 0 ? "frame " + std::to_string(frame) + " camera: " : "camera: ";
  auto error = [&](const std::string& message) {
    report.issues.push_back({IssueSeverity::kError, origin, 0, frame, where + message});
  };
  auto warning = [&](const std::string& message) {
    report.issues.push_back({IssueSeverity::kWarning, origin, 0, frame, where + message});
  };
  if (camera.provenance == CameraProvenance::kUnknown && camera.fx == 0 && camera.fy == 0) return;  // no intrinsics
  const bool finite = std::isfinite(camera.fx) && std::isfinite(camera.fy) && std::isfinite(camera.cx) &&
                      std::isfinite(camera.cy);
  if (!finite) {
    error("intrinsics are not finite; expected numbers");
    return;
  }
  if (camera.width <= 0 || camera.height <= 0) {
    error("image size " + std::to_string(camera.width) + "x" + std::to_string(camera.height) + "; expected positive");
    return;
  }
  bool focal_ok = true;
  if (camera.fx <= 0) {
    error("fx = " + Number(camera.fx, 3) + "; expected fx > 0");
    focal_ok = false;
  }
  if (camera.fy <= 0) {
    error("fy = " + Number(camera.fy, 3) + "; expected fy > 0");
    focal_ok = false;
  }
  if (camera.cx < 0 || camera.cx > camera.width || camera.cy < 0 || camera.cy > camera.height) {
    error("principal point (" + Number(camera.cx, 2) + ", " + Number(camera.cy, 2) + ") outside the " +
          std::to_string(camera.width) + "x" + std::to_string(camera.height) + " image; expected inside");
  }
  if (!focal_ok) return;
  const double aspect = camera.fx / camera.fy;
  if (aspect < kMinFocalAspect || aspect > kMaxFocalAspect) {
    warning("fx/fy = " + Number(aspect, 3) + "; expected " + Number(kMinFocalAspect, 1) + ".." +
            Number(kMaxFocalAspect, 1));
  }
  const double fov = 2.0 * std::atan(camera.width / (2.0 * camera.fx)) * 180.0 / kPi;
  if (fov < kMinFovDeg || fov > kMaxFovDeg) {
    warning("horizontal field of view " + Number(fov, 1) + " deg (fx " + Number(camera.fx, 2) + ", width " +
            std::to_string(camera.width) + "); expected " + Number(kMinFovDeg, 0) + ".." + Number(kMaxFovDeg, 0) +
            " deg");
  }
}

void ValidateImages(const Sequence& sequence, const SequenceValidationOptions& options, ValidationReport& report) {
  if (!options.check_images) return;
  const std::vector<Frame>& frames = sequence.frames;
  CappedIssues missing(report, IssueSeverity::kError, "missing images");
  CappedIssues undecodable(report, IssueSeverity::kError, "undecodable images");
  CappedIssues wrong_size(report, IssueSeverity::kError, "images of the wrong size");
  CappedIssues repeated(report, IssueSeverity::kWarning, "repeated image paths");
  std::map<std::string, bool> videos;  // video file -> present
  std::set<std::string> seen;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const Frame& frame = frames[i];
    const Camera& camera = frame.camera ? *frame.camera : sequence.camera;
    const std::string frame_text = "frame " + std::to_string(frame.index);
    if (frame.image_path.empty()) {
      missing.Add("", frame.index, frame_text + " has no image path");
      continue;
    }
    if (!seen.insert(frame.image_path).second) {
      repeated.Add(frame.image_path, frame.index, frame_text + " repeats the image of an earlier frame");
    }
    const bool sampled = options.decode_all || i == 0 || i + 1 == frames.size() ||
                         (options.decode_every > 0 && i % options.decode_every == 0);
    const std::optional<VideoFrameRef> video = ParseVideoFrameImagePath(frame.image_path);
    std::error_code ec;
    if (video) {
      auto [it, inserted] = videos.try_emplace(video->video_path, false);
      if (inserted) it->second = fs::is_regular_file(video->video_path, ec);
      if (!it->second) {
        missing.Add(video->video_path, frame.index, frame_text + ": video file missing");
        continue;
      }
    } else if (!fs::exists(frame.image_path, ec)) {
      missing.Add(frame.image_path, frame.index, frame_text + ": image file missing");
      continue;
    }
    std::optional<ImageSize> size;
    std::string why;
    if (!video) size = ReadImageHeaderSize(frame.image_path, &why);
    // A cut file decodes (libjpeg fills the missing rows grey), so its end is
    // what tells: an error whether or not the frame is in the decoded sample.
    if (!video && !size && why.find("truncated") != std::string::npos) {
      undecodable.Add(frame.image_path, frame.index, frame_text + ": image is truncated (" + why + ")");
      continue;
    }
    if (sampled || (!video && !size)) {
      try {
        const cv::Mat pixels = video ? ReadFrameImage(frame) : DecodeImageFile(frame.image_path, cv::IMREAD_UNCHANGED);
        if (pixels.empty()) {
          undecodable.Add(frame.image_path, frame.index, frame_text + ": image cannot be decoded" +
                                                             (why.empty() ? std::string() : " (" + why + ")"));
          continue;
        }
        size = ImageSize{pixels.cols, pixels.rows};
      } catch (const InputError& e) {
        undecodable.Add(frame.image_path, frame.index, frame_text + ": " + e.what());
        continue;
      } catch (const cv::Exception& e) {
        undecodable.Add(frame.image_path, frame.index, frame_text + ": image cannot be decoded (" + e.what() + ")");
        continue;
      }
    }
    if (size && camera.width > 0 && camera.height > 0 &&
        (size->width != camera.width || size->height != camera.height)) {
      wrong_size.Add(frame.image_path, frame.index,
                     frame_text + ": image is " + std::to_string(size->width) + "x" + std::to_string(size->height) +
                         "; expected the camera's " + std::to_string(camera.width) + "x" +
                         std::to_string(camera.height));
    }
  }
}

void ValidateTags(const Sequence& sequence, const std::string& origin, ValidationReport& report) {
  for (const ConditionTag& tag : sequence.tags) {
    switch (CheckConditionTag(tag.key, tag.value)) {
      case TagCheck::kKnown: break;
      case TagCheck::kUnknownKey:
        report.issues.push_back({IssueSeverity::kWarning, origin, 0, -1,
                                 "tag " + tag.key + "=" + tag.value + ": unknown key '" + tag.key +
                                     "'; expected a key of the condition vocabulary (docs/datasets.md)"});
        break;
      case TagCheck::kUnknownValue: {
        std::string allowed;
        if (const ConditionKey* key = FindConditionKey(tag.key)) {
          for (const std::string_view value : key->values) allowed += (allowed.empty() ? "" : ", ") + std::string(value);
        }
        report.issues.push_back({IssueSeverity::kWarning, origin, 0, -1,
                                 "tag " + tag.key + "=" + tag.value + ": unknown value; expected " +
                                     (allowed.empty() ? std::string("a non-empty value") : "one of " + allowed)});
        break;
      }
    }
  }
}

ValidationReport ValidateSequence(const Sequence& sequence, const SequenceValidationOptions& options,
                                  const std::string& origin) {
  ValidationReport report;
  ValidateTimestamps(sequence, origin, report);
  ValidatePoses(sequence, origin, report);
  ValidateCamera(sequence.camera, origin, -1, report);
  {
    // Per-frame cameras: check each distinct one once.
    std::vector<const Camera*> checked;
    for (const Frame& frame : sequence.frames) {
      if (!frame.camera) continue;
      const Camera& c = *frame.camera;
      const bool seen = std::any_of(checked.begin(), checked.end(), [&](const Camera* o) {
        return o->width == c.width && o->height == c.height && o->fx == c.fx && o->fy == c.fy && o->cx == c.cx &&
               o->cy == c.cy;
      });
      if (seen || checked.size() >= kMaxIssuesPerCheck) continue;
      checked.push_back(&c);
      ValidateCamera(c, origin, frame.index, report);
    }
  }
  ValidateImages(sequence, options, report);
  ValidateTags(sequence, origin, report);
  return report;
}

ValidationReport ValidateLoadedSequence(const DatasetLoader& loader, const Sequence& sequence,
                                        const SequenceValidationOptions& options) {
  ValidationReport report = ValidateSequence(sequence, options);
  if (loader.name() == "gta") {
    // Both validators read every image header: an image already reported for
    // its frame is not reported again in the clip's own terms.
    const auto canonical = [](const std::string& file) {
      std::error_code ec;
      const fs::path resolved = fs::weakly_canonical(file, ec);
      return ec ? file : resolved.string();
    };
    std::set<std::pair<std::int64_t, std::string>> images;
    for (const ValidationIssue& issue : report.issues) {
      if (issue.frame >= 0) images.emplace(issue.frame, canonical(issue.file));
    }
    for (const ValidationIssue& issue : ValidateGtaClip(GtaClipDir(loader.root(), sequence.id)).issues) {
      if (issue.frame >= 0 && images.count({issue.frame, canonical(issue.file)}) > 0) continue;
      report.issues.push_back(issue);
    }
  }
  return report;
}

std::string IssueText(const ValidationIssue& issue) {
  // InputError messages carry their own FILE:LINE prefix.
  std::string text;
  const bool prefixed = !issue.file.empty() && issue.message.rfind(issue.file, 0) == 0;
  if (!issue.file.empty() && !prefixed) {
    text += issue.file;
    if (issue.line > 0) text += ":" + std::to_string(issue.line);
    text += ": ";
  }
  if (issue.frame >= 0 && issue.message.rfind("frame ", 0) != 0) text += "frame " + std::to_string(issue.frame) + ": ";
  return text + issue.message;
}

}  // namespace vo
