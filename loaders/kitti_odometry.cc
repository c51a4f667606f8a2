#include "loaders/kitti_odometry.h"

#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "loaders/calib_parsers.h"
#include "util/input_error.h"
#include "util/input_file.h"
#include "metrics/trajectory_io.h"

namespace vo {
namespace {

namespace fs = std::filesystem;

constexpr int kLastSequence = 21;
constexpr int kLastTrainSequence = 10;

// Raw drives of the GT sequences (devkit readme), kept as source metadata.
constexpr std::array<const char*, 11> kRawDrives = {
    "2011_10_03_drive_0027", "2011_10_03_drive_0042", "2011_10_03_drive_0034", "2011_09_26_drive_0067",
    "2011_09_30_drive_0016", "2011_09_30_drive_0018", "2011_09_30_drive_0020", "2011_09_30_drive_0027",
    "2011_09_30_drive_0028", "2011_09_30_drive_0033", "2011_09_30_drive_0034"};

std::string SequenceId(int number) {
  char buffer[8];
  std::snprintf(buffer, sizeof(buffer), "%02d", number);
  return buffer;
}

// -1 unless `id` is one of "00".."21".
int SequenceNumber(const std::string& id) {
  if (id.size() != 2 || id[0] < '0' || id[0] > '9' || id[1] < '0' || id[1] > '9') return -1;
  const int number = (id[0] - '0') * 10 + (id[1] - '0');
  return number <= kLastSequence ? number : -1;
}

// Index of a file named by exactly `digits` digits and `extension`, or -1.
long long NumberedFileIndex(const std::string& name, std::size_t digits, const std::string& extension) {
  if (name.size() != digits + extension.size() || name.compare(digits, extension.size(), extension) != 0) return -1;
  long long index = 0;
  for (std::size_t i = 0; i < digits; ++i) {
    if (name[i] < '0' || name[i] > '9') return -1;
    index = index * 10 + (name[i] - '0');
  }
  return index;
}

// times.txt of the longest KITTI sequence (00, 4541 frames) is 60 KB.
constexpr std::uint64_t kMaxTimesBytes = std::uint64_t{256} << 20;
constexpr const char* kTimesWhat = "times.txt, one time in seconds per line";

// The number of frames a listing shows; 0 (unknown) when times.txt cannot be
// read: LoadSequence then says why.
std::size_t CountNonEmptyLines(const fs::path& root, const fs::path& path) {
  std::string text;
  try {
    text = ReadWholeFile(RequireInsideRoot(root, path), kMaxTimesBytes, kTimesWhat);
  } catch (const InputError&) {
    return 0;
  }
  std::istringstream in(text);
  std::size_t count = 0;
  std::string line;
  while (std::getline(in, line)) {
    if (line.find_first_not_of(" \t\r") != std::string::npos) ++count;
  }
  return count;
}

std::vector<ConditionTag> KittiTags() { return KittiKarlsruheTags("KITTI odometry is daytime dry Karlsruhe"); }

// times.txt with each line's text kept for Frame::source_time.
std::vector<std::int64_t> ReadTimesWithText(const fs::path& path, std::vector<std::string>* source_times) {
  std::istringstream in{std::string(WithoutUtf8Bom(ReadWholeFile(path, kMaxTimesBytes, kTimesWhat)))};
  std::vector<std::int64_t> t_ns;
  std::string line;
  std::size_t line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    std::istringstream tokens(line);
    std::string token, extra;
    if (!(tokens >> token)) continue;
    if (tokens >> extra) {
      throw InputError(path.string(), line_number, "found more than one value; expected one time in seconds");
    }
    const std::optional<std::int64_t> ns = ParseSecondsToNanoseconds(token);
    if (!ns) {
      throw InputError(path.string(), line_number, "'" + token + "' is not a time; expected seconds (e.g. 1.037359e-01)");
    }
    t_ns.push_back(*ns);
    source_times->push_back(token);
  }
  return t_ns;
}

}  // namespace

ImageSize ReadPngSize(const fs::path& path) {
  const ReadableFile file = ReadableFile::Open(path, "a PNG image");
  unsigned char header[24] = {};
  const std::size_t got = file.ReadSomeAt(0, header, sizeof(header));
  static constexpr unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (got != sizeof(header) ||
      !std::equal(std::begin(kSignature), std::end(kSignature), header)) {
    throw InputError(path.string() + ": no PNG signature; expected a PNG image");
  }
  auto be32 = [&](int offset) {
    const auto byte = [&](int i) { return static_cast<std::uint32_t>(header[offset + i]); };
    return (byte(0) << 24) | (byte(1) << 16) | (byte(2) << 8) | byte(3);
  };
  if (be32(8) != 13 || header[12] != 'I' || header[13] != 'H' || header[14] != 'D' || header[15] != 'R') {
    throw InputError(path.string() + ": first chunk is not a 13-byte IHDR; expected a valid PNG");
  }
  const std::uint32_t width = be32(16);
  const std::uint32_t height = be32(20);
  constexpr std::uint32_t kMax = std::numeric_limits<std::int32_t>::max();
  if (width == 0 || height == 0 || width > kMax || height > kMax) {
    throw InputError(path.string() + ": IHDR size " + std::to_string(width) + "x" + std::to_string(height) +
                     "; expected 1 to 2^31-1 pixels per side");
  }
  return {static_cast<int>(width), static_cast<int>(height)};
}

std::string NumberedFileName(std::size_t index, int digits, const std::string& extension) {
  char name[32];
  std::snprintf(name, sizeof(name), "%0*zu", digits, index);
  return name + extension;
}

void CheckNumberedFiles(const fs::path& dir, int digits, const std::string& extension, std::size_t count,
                        const fs::path& count_origin) {
  // One directory listing rather than a stat per frame.
  std::vector<bool> present(count, false);
  std::size_t file_count = 0;
  std::error_code ec;
  fs::directory_iterator listing(dir, ec);
  if (ec) throw InputError(dir.string() + ": cannot list (" + ec.message() + "); expected a folder of frames");
  for (const fs::directory_entry& entry : listing) {
    const long long index = NumberedFileIndex(entry.path().filename().string(), static_cast<std::size_t>(digits),
                                              extension);
    if (index < 0) continue;
    ++file_count;
    if (static_cast<std::size_t>(index) < count) present[static_cast<std::size_t>(index)] = true;
  }
  if (file_count > count) {
    throw InputError(count_origin.string() + ": " + std::to_string(count) + " times but " + dir.string() +
                     " holds " + std::to_string(file_count) + " " + extension + " files; expected one time per file");
  }
  for (std::size_t i = 0; i < count; ++i) {
    if (!present[i]) {
      throw InputError((dir / NumberedFileName(i, digits, extension)).string() + ": missing; expected frame " +
                       std::to_string(i) + " of " + std::to_string(count) + " (" +
                       count_origin.filename().string() + " has " + std::to_string(count) + " rows)");
    }
  }
}

KittiOdometryLoader::KittiOdometryLoader(const fs::path& root, const LoaderOptions& options)
    : root_(fs::weakly_canonical(fs::absolute(root))) {
  for (const auto& [key, value] : options) {
    if (key == "camera") {
      if (value != "image_0" && value != "image_1" && value != "image_2" && value != "image_3") {
        throw InputError("kitti loader: camera=" + value + "; expected image_0, image_1, image_2 or image_3");
      }
      camera_ = value;
      camera_given_ = true;
    } else {
      throw InputError("kitti loader: unknown option '" + key + "'; expected camera=image_0|image_1|image_2|image_3");
    }
  }
}

void KittiOdometryLoader::PreferColour() { prefer_colour_ = !camera_given_; }

std::vector<SequenceInfo> KittiOdometryLoader::ListSequences() const {
  std::vector<SequenceInfo> infos;
  for (int number = 0; number <= kLastSequence; ++number) {
    const std::string id = SequenceId(number);
    const fs::path dir = root_ / "sequences" / id;
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) continue;
    SequenceInfo info;
    info.id = id;
    info.split = number <= kLastTrainSequence ? "train" : "test";
    info.frames = CountNonEmptyLines(root_, dir / "times.txt");
    info.has_gt = number <= kLastTrainSequence && fs::is_regular_file(root_ / "poses" / (id + ".txt"), ec);
    info.tags = KittiTags();
    infos.push_back(std::move(info));
  }
  return infos;
}

Sequence KittiOdometryLoader::LoadSequence(const std::string& id) const {
  const int number = SequenceNumber(id);
  if (number < 0) throw InputError("kitti: unknown sequence '" + id + "'; expected 00..21");
  const fs::path dir = root_ / "sequences" / id;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw InputError(dir.string() + ": not a directory; expected KITTI odometry sequence " + id);
  }
  const KittiOdometryCalib calib = ReadKittiOdometryCalib(RequireInsideRoot(root_, dir / "calib.txt"));
  std::string camera = camera_;
  std::string colour_fallback;
  if (prefer_colour_) {
    if (!fs::is_directory(dir / "image_2", ec)) {
      colour_fallback = "the method wants colour images but " + (dir / "image_2").string() +
                        " does not exist; serving the grey " + camera_ + " images";
    } else if (!calib.P[2]) {
      colour_fallback = "the method wants colour images but " + calib.path +
                        " has no P2 line for image_2; serving the grey " + camera_ + " images";
    } else {
      camera = "image_2";
    }
  }
  const int camera_index = camera.back() - '0';

  const std::optional<Matrix34d>& P = calib.P[static_cast<std::size_t>(camera_index)];
  if (!P) {
    throw InputError(calib.path + ": no P" + std::to_string(camera_index) + " line; expected the projection of " +
                     camera + " (option camera=" + camera + ")");
  }

  std::vector<std::string> source_times;
  const std::vector<std::int64_t> t_ns = ReadTimesWithText(RequireInsideRoot(root_, dir / "times.txt"), &source_times);
  const std::size_t frame_count = t_ns.size();
  if (frame_count == 0) throw InputError((dir / "times.txt").string() + ": no times; expected one per frame");

  const fs::path image_dir = dir / camera;
  if (!fs::is_directory(image_dir, ec)) {
    throw InputError(image_dir.string() + ": not a directory; expected the images of camera " + camera);
  }
  CheckNumberedFiles(image_dir, 6, ".png", frame_count, dir / "times.txt");
  // Resolved here, so that an image symlinked out of the root is refused
  // before anything opens it.
  auto image_path = [&](std::size_t i) { return RequireInsideRoot(root_, image_dir / NumberedFileName(i, 6, ".png")); };

  Sequence sequence;
  sequence.dataset = "kitti";
  sequence.id = id;
  sequence.split = number <= kLastTrainSequence ? "train" : "test";
  const ImageSize size = ReadPngSize(image_path(0));
  sequence.camera = CameraFromProjection(*P, size.width, size.height);
  sequence.tags = KittiTags();
  sequence.camera_height = KittiCameraHeight();
  sequence.metadata["camera_folder"] = camera;
  if (!colour_fallback.empty()) sequence.metadata[kColourFallbackKey] = colour_fallback;
  sequence.metadata["calib"] = calib.path;
  sequence.metadata["world_frame"] = "rectified cam0 of frame 0 (poses/NN.txt)";
  sequence.metadata["time_reference"] = "seconds since the first frame (times.txt)";
  if (number <= kLastTrainSequence) sequence.metadata["raw_drive"] = kRawDrives[static_cast<std::size_t>(number)];

  sequence.frames.resize(frame_count);
  for (std::size_t i = 0; i < frame_count; ++i) {
    Frame& frame = sequence.frames[i];
    frame.index = static_cast<std::int64_t>(i);
    frame.t_ns = t_ns[i];
    frame.source_time = source_times[i];
    frame.image_path = image_path(i).string();
  }

  const fs::path poses_path = root_ / "poses" / (id + ".txt");
  if (number <= kLastTrainSequence && fs::is_regular_file(poses_path, ec)) {
    const Trajectory gt = ReadTrajectory(RequireInsideRoot(root_, poses_path), TrajectoryFormat::kKitti);
    if (gt.size() != frame_count) {
      throw InputError(poses_path.string() + ": " + std::to_string(gt.size()) + " poses; expected " +
                       std::to_string(frame_count) + " (one per row of " + (dir / "times.txt").string() + ")");
    }
    const Rigid3d cam0_from_cami = CamiFromCam0(*P).Inverse();
    for (std::size_t i = 0; i < frame_count; ++i) {
      sequence.frames[i].T_world_cam = camera_index == 0 ? gt.poses[i] : gt.poses[i] * cam0_from_cami;
    }
    sequence.has_gt = true;
    sequence.metadata["gt"] = poses_path.string();
  }
  return sequence;
}

bool DetectKittiOdometry(const fs::path& root) {
  std::error_code ec;
  if (!fs::is_directory(root / "sequences", ec)) return false;
  for (int number = 0; number <= kLastSequence; ++number) {
    const fs::path dir = root / "sequences" / SequenceId(number);
    if (fs::is_regular_file(dir / "times.txt", ec) || fs::is_regular_file(dir / "calib.txt", ec)) return true;
  }
  return false;
}

LoaderRegistration KittiOdometryRegistration() {
  return {"kitti", "KITTI odometry benchmark: sequences/NN/image_X, calib.txt, times.txt, poses/NN.txt",
          DetectKittiOdometry,
          [](const fs::path& root, const LoaderOptions& options) -> std::unique_ptr<DatasetLoader> {
            return std::make_unique<KittiOdometryLoader>(root, options);
          }};
}

std::vector<ConditionTag> KittiKarlsruheTags(const std::string& evidence) {
  return {{"time_of_day", "day", TagSource::kDatasetField, evidence},
          {"weather", "clear", TagSource::kDatasetField, evidence},
          {"location", "karlsruhe", TagSource::kDatasetField, evidence}};
}

CameraHeight KittiCameraHeight() {
  return {kKittiCameraHeightM,
          "KITTI sensor setup (cvlibs.net/datasets/kitti/setup.php): the cameras 1.65 m above the ground, "
          "measured on the parked car; not calibrated per drive"};
}

}  // namespace vo
