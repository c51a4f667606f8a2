#pragma once

// The oracle: ground-truth relative poses through a seeded noise model. It is
// the one backend allowed to see GT (SequenceBegin::sequence), for checking
// the whole pipeline end to end and for robustness experiments.
//
// Noise model (docs/plugins.md; the C plugin and python/example_oracle_backend.py
// implement the same arithmetic and give the same numbers for a seed):
//   G_i = T_world_cam of frame i; Rg = R_(i-1)^T R_i, tg = R_(i-1)^T (t_i - t_(i-1))
//   w = rotation_sigma * (n0, n1, n2),  tau = translation_sigma * (n3, n4, n5)
//   R = (Rg Exp(w)) Ry(yaw_drift),      t = scale * tg + tau
// Exp is Rodrigues' formula, Ry the rotation about the camera y axis (down in
// OpenCV axes, so a yaw). n_j is a standard normal that depends only on the
// sequence's seed and the frame index i (not on earlier frames, so a
// restarted backend draws the same noise): n_j = OracleNormal(s, 6 i + j)
// with s = OracleSequenceSeed(seed, sequence id), so every sequence of a
// dataset gets its own draws and a sequence gets the same draws in any run,
// shard or order.

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <string_view>

#include "benchmark/backend.h"

namespace vo {

struct OracleOptions {
  std::uint64_t seed = 0;
  double rotation_sigma_rad = 0;    // per axis of the axis-angle noise
  double translation_sigma_m = 0;   // per axis
  double scale = 1.0;               // factor on every GT step (scale bias)
  double yaw_drift_rad = 0;         // yaw added to every step (drift)
};

// Keys: seed (unsigned integer), rotation_sigma (rad), translation_sigma (m),
// scale, yaw_drift (rad per frame). Throws InputError naming `origin` and the
// key for an unknown key, a value that is not a number, a negative sigma or a
// non-positive scale.
OracleOptions ParseOracleOptions(const std::map<std::string, std::string>& values,
                                 const std::string& origin = "oracle options");

std::unique_ptr<Backend> MakeOracleBackend(const OracleOptions& options);

// The portable PRNG shared with the C and Python oracles. SplitMix64 (Steele,
// Lea, Flood 2014) as a counter: output k is Mix(seed + (k + 1) * 0x9E3779B97F4A7C15).
std::uint64_t SplitMix64At(std::uint64_t seed, std::uint64_t counter);
// Uniform in (0, 1): ((x >> 12) + 0.5) * 2^-52, exact in double.
double OracleUniform(std::uint64_t seed, std::uint64_t counter);
// Box-Muller (cosine branch only): sqrt(-2 ln u1) cos(2 pi u2) with
// u1 = OracleUniform(seed, 2 k), u2 = OracleUniform(seed, 2 k + 1).
double OracleNormal(std::uint64_t seed, std::uint64_t k);
// seed XOR FNV-1a-64(sequence id bytes): offset 0xcbf29ce484222325, prime 0x100000001b3.
std::uint64_t OracleSequenceSeed(std::uint64_t seed, std::string_view sequence_id);

// The noisy T_(i-1,i) for frame `index` (the index of the later frame),
// drawn with options.seed as it is (callers pass the sequence's seed).
Rigid3d OracleRelativePose(const Rigid3d& T_world_prev, const Rigid3d& T_world_cur, std::int64_t index,
                           const OracleOptions& options);

}  // namespace vo
