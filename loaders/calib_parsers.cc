#include "loaders/calib_parsers.h"

#include <charconv>
#include <cmath>
#include <sstream>

#include "util/finite_number.h"
#include "util/input_error.h"
#include "util/input_file.h"

namespace vo {
namespace {

constexpr std::uintmax_t kMaxCalibBytes = 1 << 20;

std::vector<std::string> SplitWhitespace(const std::string& text) {
  std::vector<std::string> tokens;
  std::istringstream stream(text);
  std::string token;
  while (stream >> token) tokens.push_back(token);
  return tokens;
}

std::optional<double> ParseFiniteDouble(const std::string& token) {
  const char* begin = token.data();
  const char* end = token.data() + token.size();
  if (begin != end && *begin == '+') ++begin;
  double value = 0;
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec != std::errc() || ptr != end || !std::isfinite(value)) return std::nullopt;
  return value;
}

// prefix + number, built by appending: GCC 12 warns falsely (-Wrestrict,
// PR105329) on `"literal" + std::to_string(n)`.
template <typename Int>
std::string KeyWithNumber(const char* prefix, Int number) {
  std::string key(prefix);
  key.append(std::to_string(number));
  return key;
}

bool StartsWithNumber(const std::string& line) {
  const std::vector<std::string> tokens = SplitWhitespace(line);
  return !tokens.empty() && ParseFiniteDouble(tokens.front()).has_value();
}

}  // namespace

const CalibEntry* KittiCalibFile::Find(const std::string& key) const {
  for (const CalibEntry& entry : entries) {
    if (entry.key == key) return &entry;
  }
  return nullptr;
}

std::vector<double> KittiCalibFile::Numbers(const std::string& key, std::size_t count,
                                            const std::string& shape) const {
  const CalibEntry* entry = Find(key);
  if (entry == nullptr) {
    throw InputError(path + ": no '" + key + ":' line; expected " + std::to_string(count) + " numbers (" + shape + ")");
  }
  if (entry->tokens.size() != count) {
    throw InputError(path, entry->line,
                     "found " + std::to_string(entry->tokens.size()) + " numbers; expected " + std::to_string(count) +
                         " (" + shape + ")");
  }
  std::vector<double> values;
  values.reserve(count);
  for (const std::string& token : entry->tokens) {
    const std::optional<double> value = ParseFiniteDouble(token);
    if (!value) {
      throw InputError(path, entry->line,
                       "'" + token + "' in " + key + " is not a finite number; expected " + std::to_string(count) +
                           " numbers (" + shape + ")");
    }
    // Focal lengths, principal points, fx * baseline and translations: the
    // bound on positions covers them all with room to spare.
    const std::string why = FiniteRuleViolation(*value, kMaxAbsPositionM, "the bound on calibration numbers");
    if (!why.empty()) throw InputError(path, entry->line, key + ": " + why);
    values.push_back(*value);
  }
  return values;
}

Matrix34d KittiCalibFile::Matrix3x4(const std::string& key) const {
  const std::vector<double> v = Numbers(key, 12, "3x4 row-major");
  Matrix34d m;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) m(r, c) = v[static_cast<std::size_t>(4 * r + c)];
  }
  return m;
}

Eigen::Matrix3d KittiCalibFile::Matrix3x3(const std::string& key) const {
  const std::vector<double> v = Numbers(key, 9, "3x3 row-major");
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) m(r, c) = v[static_cast<std::size_t>(3 * r + c)];
  }
  return m;
}

Eigen::Vector3d KittiCalibFile::Vector3(const std::string& key) const {
  const std::vector<double> v = Numbers(key, 3, "3-vector");
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

KittiCalibFile ReadKittiCalibFile(const std::filesystem::path& path) {
  const std::string text = ReadWholeFile(path, kMaxCalibBytes, "a KITTI calibration file");
  std::istringstream in{std::string(WithoutUtf8Bom(text))};
  KittiCalibFile file;
  file.path = path.string();
  std::string line;
  std::size_t line_number = 0;
  int labeled = 0;
  int unlabeled = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (SplitWhitespace(line).empty()) continue;
    CalibEntry entry;
    entry.line = line_number;
    const std::size_t colon = line.find(':');
    if (colon != std::string::npos && !StartsWithNumber(line)) {
      const std::vector<std::string> key_tokens = SplitWhitespace(line.substr(0, colon));
      if (key_tokens.size() != 1) {
        throw InputError(file.path, line_number, "malformed key '" + line.substr(0, colon) + "'; expected 'KEY: v1 v2 ...'");
      }
      entry.key = key_tokens.front();
      entry.tokens = SplitWhitespace(line.substr(colon + 1));
      ++labeled;
    } else {
      entry.key = KeyWithNumber("P", unlabeled);
      entry.tokens = SplitWhitespace(line);
      ++unlabeled;
    }
    if (labeled > 0 && unlabeled > 0) {
      throw InputError(file.path, line_number,
                       "labeled and unlabeled lines mixed; expected every line as 'KEY: numbers' or none");
    }
    for (const CalibEntry& previous : file.entries) {
      if (previous.key == entry.key) {
        throw InputError(file.path, line_number,
                         "second '" + entry.key + "' line (first at line " + std::to_string(previous.line) +
                             "); expected each key once");
      }
    }
    file.entries.push_back(std::move(entry));
  }
  if (file.entries.empty()) throw InputError(path.string() + ": empty; expected KITTI calibration lines");
  return file;
}

void CheckRectifiedProjection(const Matrix34d& P, const std::string& origin) {
  const double fx = P(0, 0), fy = P(1, 1);
  const bool triangular = P(1, 0) == 0 && P(2, 0) == 0 && P(2, 1) == 0;
  if (!(fx > 0) || !(fy > 0) || !triangular || std::abs(P(2, 2) - 1.0) > 1e-9) {
    std::ostringstream found;
    found << "K = P[:, 0:3] has fx " << fx << ", fy " << fy << ", K(2,2) " << P(2, 2)
          << (triangular ? "" : ", non-zero below the diagonal");
    throw InputError(origin + ": " + found.str() +
                     "; expected a rectified projection K [I | t] with fx, fy > 0 and K(2,2) = 1");
  }
}

KittiOdometryCalib ReadKittiOdometryCalib(const std::filesystem::path& path) {
  const KittiCalibFile file = ReadKittiCalibFile(path);
  KittiOdometryCalib calib;
  calib.path = file.path;
  for (std::size_t i = 0; i < calib.P.size(); ++i) {
    const std::string key = KeyWithNumber("P", i);
    const CalibEntry* entry = file.Find(key);
    if (entry == nullptr) continue;
    calib.P[i] = file.Matrix3x4(key);
    CheckRectifiedProjection(*calib.P[i], file.path + ":" + std::to_string(entry->line) + ": " + key);
  }
  if (!calib.P[0]) throw InputError(file.path + ": no P0 line; expected 'P0: 12 numbers' (3x4 row-major)");
  if (file.Find("Tr") != nullptr) calib.Tr = file.Matrix3x4("Tr");
  return calib;
}

Camera CameraFromProjection(const Matrix34d& P, int width, int height) {
  Camera camera;
  camera.width = width;
  camera.height = height;
  camera.fx = P(0, 0);
  camera.fy = P(1, 1);
  camera.cx = P(0, 2);
  camera.cy = P(1, 2);
  camera.provenance = CameraProvenance::kCalibrated;
  return camera;
}

Rigid3d CamiFromCam0(const Matrix34d& P) {
  const Eigen::Matrix3d K = P.leftCols<3>();
  // K is upper triangular with positive diagonal (CheckRectifiedProjection).
  const Eigen::Vector3d t = K.triangularView<Eigen::Upper>().solve(Eigen::Vector3d(P.col(3)));
  return Rigid3d(Eigen::Matrix3d::Identity(), t);
}

KittiRawCamToCam ReadKittiRawCamToCam(const std::filesystem::path& path) {
  const KittiCalibFile file = ReadKittiCalibFile(path);
  KittiRawCamToCam calib;
  calib.path = file.path;
  for (std::size_t i = 0; i < 4; ++i) {
    const std::string suffix = KeyWithNumber("0", i);
    const std::string p_key = "P_rect_" + suffix;
    const std::string r_key = "R_rect_" + suffix;
    if (i == 0 || file.Find(p_key) != nullptr) {
      calib.P_rect[i] = file.Matrix3x4(p_key);
      CheckRectifiedProjection(*calib.P_rect[i],
                               file.path + ":" + std::to_string(file.Find(p_key)->line) + ": " + p_key);
    }
    if (i == 0 || file.Find(r_key) != nullptr) {
      calib.R_rect[i] = file.Matrix3x3(r_key);
      if (!IsRotation(*calib.R_rect[i], 1e-3)) {
        throw InputError(file.path, file.Find(r_key)->line,
                         r_key + " is not a rotation (orthonormality error " +
                             std::to_string(OrthonormalityError(*calib.R_rect[i])) + "); expected R^T R = I, det +1");
      }
    }
  }
  return calib;
}

Rigid3d ReadKittiRawRigid(const std::filesystem::path& path) {
  const KittiCalibFile file = ReadKittiCalibFile(path);
  const Eigen::Matrix3d R = file.Matrix3x3("R");
  if (!IsRotation(R, 1e-3)) {
    throw InputError(file.path, file.Find("R")->line,
                     "R is not a rotation (orthonormality error " + std::to_string(OrthonormalityError(R)) +
                         "); expected R^T R = I, det +1");
  }
  return Rigid3d(R, file.Vector3("T"));
}

}  // namespace vo
