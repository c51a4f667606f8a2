#pragma once

// The KITTI odometry benchmark (registry name "kitti"):
//   <root>/sequences/NN/{image_0..3/NNNNNN.png, calib.txt, times.txt}
//   <root>/poses/NN.txt            ground truth, sequences 00-10 only
// Sequences 00-10 are split "train" (with GT when poses/NN.txt exists), 11-21
// split "test" (no GT published).
//
// Option camera=image_0|image_1|image_2|image_3 (default image_0, the left
// gray camera: the one the poses files describe, so its GT is the file
// verbatim). For another camera the GT is moved onto that camera:
// T_world_cami = T_world_cam0 * T_cam0_cami, T_cam0_cami = [I | -t_i],
// t_i = K^-1 P_i[:, 3]. The world frame stays cam0 of frame 0 for every
// camera, so for image_1..3 frame 0 is not the identity (metrics re-base).
// Intrinsics are K = P_i[:, 0:3]; the image size comes from the PNG header of
// the first image. t_ns = round(times.txt seconds * 1e9), relative to the
// sequence start as KITTI writes it.
//
// PreferColour() (a method trained on colour, e.g. XVO on image_2): without a
// camera option, sequences are served from image_2 (the left colour camera);
// a sequence without an image_2 folder or a P2 line falls back to image_0
// with the reason in metadata["colour_fallback"].

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "loaders/loader.h"
#include "metrics/trajectory.h"

namespace vo {

struct ImageSize {
  int width = 0;
  int height = 0;
};

// Width and height from a PNG's IHDR chunk (reads 24 bytes; no decoding).
// Throws InputError naming the file when it is not a PNG or the size is 0 or
// above 2^31 - 1.
ImageSize ReadPngSize(const std::filesystem::path& path);

// "%0<digits>zu<extension>", e.g. NumberedFileName(7, 6, ".png") = "000007.png".
std::string NumberedFileName(std::size_t index, int digits, const std::string& extension);

// Checks that `dir` holds the files 0..count-1 named by `digits` digits and
// `extension` (KITTI image and OXTS folders), with one directory listing.
// Throws InputError naming `count_origin` (the timestamps file that gave
// `count`) when there are more such files than `count`, or naming the first
// missing file.
void CheckNumberedFiles(const std::filesystem::path& dir, int digits, const std::string& extension, std::size_t count,
                        const std::filesystem::path& count_origin);

class KittiOdometryLoader : public DatasetLoader {
 public:
  // Throws InputError for an unknown option key or camera value.
  KittiOdometryLoader(const std::filesystem::path& root, const LoaderOptions& options);

  std::string name() const override { return "kitti"; }
  const std::filesystem::path& root() const override { return root_; }
  // The ids among 00..21 that have a sequences/NN folder; frames = rows of times.txt.
  std::vector<SequenceInfo> ListSequences() const override;
  Sequence LoadSequence(const std::string& id) const override;

  void PreferColour() override;

  const std::string& camera_folder() const { return camera_; }

 private:
  std::filesystem::path root_;
  std::string camera_ = "image_0";
  bool camera_given_ = false;  // camera=... among the options: never overridden
  bool prefer_colour_ = false;
};

// True when <root>/sequences/NN/times.txt or calib.txt exists for some NN in 00..21.
bool DetectKittiOdometry(const std::filesystem::path& root);
LoaderRegistration KittiOdometryRegistration();

// The fixed condition tags of every KITTI recording (odometry and raw): daytime,
// dry weather, Karlsruhe; `evidence` says which dataset the rule is for.
std::vector<ConditionTag> KittiKarlsruheTags(const std::string& evidence);

// The camera height of the KITTI rig (odometry and raw, every camera): the
// setup page's drawing puts all four cameras on one bar 1.65 m above the
// ground. A static figure for the parked car: suspension travel and load
// change it by centimetres while driving.
inline constexpr double kKittiCameraHeightM = 1.65;
CameraHeight KittiCameraHeight();

}  // namespace vo
