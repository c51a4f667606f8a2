#include "benchmark/backends/oracle_backend.h"

#include <charconv>
#include <cmath>
#include <unordered_map>

#include "util/input_error.h"

namespace vo {
namespace {

// The arithmetic below is written out element by element, in the same order
// as the C plugin and the Python oracle, so that the three agree to the last
// bits instead of depending on how Eigen schedules a product.
using M3 = double[3][3];

void MatMul(const M3 a, const M3 b, M3 out) {
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out[r][c] = a[r][0] * b[0][c] + a[r][1] * b[1][c] + a[r][2] * b[2][c];
  }
}

void Rodrigues(const double w[3], M3 out) {
  const double theta = std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out[r][c] = r == c ? 1.0 : 0.0;
  }
  if (theta == 0.0) return;
  const double k[3] = {w[0] / theta, w[1] / theta, w[2] / theta};
  const M3 kx = {{0.0, -k[2], k[1]}, {k[2], 0.0, -k[0]}, {-k[1], k[0], 0.0}};
  M3 kx2;
  MatMul(kx, kx, kx2);
  const double s = std::sin(theta);
  const double v = 1.0 - std::cos(theta);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out[r][c] = out[r][c] + s * kx[r][c] + v * kx2[r][c];
  }
}

double ParseNumber(const std::map<std::string, std::string>& values, const std::string& key,
                   const std::string& origin) {
  const std::string& text = values.at(key);
  double value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(value)) {
    throw InputError(origin, 0, "oracle option " + key + "='" + text + "' is not a number; expected a finite decimal");
  }
  return value;
}

class OracleBackend : public Backend {
 public:
  explicit OracleBackend(const OracleOptions& options) : options_(options) {}

  std::string name() const override { return "oracle"; }
  TranslationScale scale() const override { return TranslationScale::kMetric; }

  void BeginSequence(const SequenceBegin& begin) override {
    if (begin.sequence == nullptr || !begin.sequence->has_gt) {
      throw BackendError(BackendFailure::kError,
                         "oracle: sequence '" + begin.sequence_id + "' has no ground truth; the oracle needs GT poses");
    }
    sequence_ = begin.sequence;
    sequence_options_ = options_;
    sequence_options_.seed = OracleSequenceSeed(options_.seed, begin.sequence_id);
    position_.clear();
    for (std::size_t k = 0; k < sequence_->frames.size(); ++k) position_[sequence_->frames[k].index] = k;
    previous_.reset();
  }

  std::optional<Rigid3d> ProcessFrame(const FrameInput& frame) override {
    if (sequence_ == nullptr) throw BackendError(BackendFailure::kError, "oracle: frame before BeginSequence");
    const auto it = position_.find(frame.index);
    if (it == position_.end() || !sequence_->frames[it->second].T_world_cam) {
      throw BackendError(BackendFailure::kError,
                         "oracle: frame " + std::to_string(frame.index) + " has no ground-truth pose");
    }
    const Rigid3d& current = *sequence_->frames[it->second].T_world_cam;
    std::optional<Rigid3d> result;
    if (previous_) result = OracleRelativePose(*previous_, current, frame.index, sequence_options_);
    previous_ = current;
    return result;
  }

  void EndSequence() override {
    sequence_ = nullptr;
    previous_.reset();
  }

 private:
  OracleOptions options_;
  OracleOptions sequence_options_;  // options_ with this sequence's seed
  const Sequence* sequence_ = nullptr;
  std::unordered_map<std::int64_t, std::size_t> position_;
  std::optional<Rigid3d> previous_;
};

}  // namespace

OracleOptions ParseOracleOptions(const std::map<std::string, std::string>& values, const std::string& origin) {
  OracleOptions options;
  for (const auto& [key, text] : values) {
    if (key == "seed") {
      std::uint64_t seed = 0;
      const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), seed);
      if (ec != std::errc() || end != text.data() + text.size() || text.empty()) {
        throw InputError(origin, 0, "oracle option seed='" + text + "'; expected an unsigned 64-bit integer");
      }
      options.seed = seed;
    } else if (key == "rotation_sigma") {
      options.rotation_sigma_rad = ParseNumber(values, key, origin);
    } else if (key == "translation_sigma") {
      options.translation_sigma_m = ParseNumber(values, key, origin);
    } else if (key == "scale") {
      options.scale = ParseNumber(values, key, origin);
    } else if (key == "yaw_drift") {
      options.yaw_drift_rad = ParseNumber(values, key, origin);
    } else {
      throw InputError(origin, 0,
                       "unknown oracle option '" + key +
                           "'; expected seed, rotation_sigma, translation_sigma, scale or yaw_drift");
    }
  }
  if (options.rotation_sigma_rad < 0 || options.translation_sigma_m < 0) {
    throw InputError(origin, 0, "negative oracle noise sigma; expected sigmas >= 0");
  }
  if (!(options.scale > 0)) throw InputError(origin, 0, "oracle scale <= 0; expected a positive factor");
  return options;
}

std::unique_ptr<Backend> MakeOracleBackend(const OracleOptions& options) {
  return std::make_unique<OracleBackend>(options);
}

std::uint64_t SplitMix64At(std::uint64_t seed, std::uint64_t counter) {
  std::uint64_t z = seed + (counter + 1) * 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

double OracleUniform(std::uint64_t seed, std::uint64_t counter) {
  return (static_cast<double>(SplitMix64At(seed, counter) >> 12) + 0.5) * 0x1p-52;
}

std::uint64_t OracleSequenceSeed(std::uint64_t seed, std::string_view sequence_id) {
  std::uint64_t hash = 0xcbf29ce484222325ull;
  for (const char ch : sequence_id) {
    hash ^= static_cast<unsigned char>(ch);
    hash *= 0x100000001b3ull;
  }
  return seed ^ hash;
}

double OracleNormal(std::uint64_t seed, std::uint64_t k) {
  const double u1 = OracleUniform(seed, 2 * k);
  const double u2 = OracleUniform(seed, 2 * k + 1);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

Rigid3d OracleRelativePose(const Rigid3d& T_world_prev, const Rigid3d& T_world_cur, std::int64_t index,
                           const OracleOptions& options) {
  M3 ra, rb;
  double ta[3], tb[3];
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      ra[r][c] = T_world_prev.rotation(r, c);
      rb[r][c] = T_world_cur.rotation(r, c);
    }
    ta[r] = T_world_prev.translation(r);
    tb[r] = T_world_cur.translation(r);
  }
  M3 rg;
  double tg[3];
  const double d[3] = {tb[0] - ta[0], tb[1] - ta[1], tb[2] - ta[2]};
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) rg[r][c] = ra[0][r] * rb[0][c] + ra[1][r] * rb[1][c] + ra[2][r] * rb[2][c];
    tg[r] = ra[0][r] * d[0] + ra[1][r] * d[1] + ra[2][r] * d[2];
  }
  const std::uint64_t base = 6 * static_cast<std::uint64_t>(index);
  double n[6];
  for (int j = 0; j < 6; ++j) n[j] = OracleNormal(options.seed, base + static_cast<std::uint64_t>(j));
  const double w[3] = {options.rotation_sigma_rad * n[0], options.rotation_sigma_rad * n[1],
                       options.rotation_sigma_rad * n[2]};
  M3 exp_w, tmp, out;
  Rodrigues(w, exp_w);
  const double cy = std::cos(options.yaw_drift_rad), sy = std::sin(options.yaw_drift_rad);
  const M3 yaw = {{cy, 0.0, sy}, {0.0, 1.0, 0.0}, {-sy, 0.0, cy}};
  MatMul(rg, exp_w, tmp);
  MatMul(tmp, yaw, out);
  Rigid3d pose;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) pose.rotation(r, c) = out[r][c];
    pose.translation(r) = options.scale * tg[r] + options.translation_sigma_m * n[3 + r];
  }
  return pose;
}

}  // namespace vo
