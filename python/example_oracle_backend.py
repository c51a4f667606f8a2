#!/usr/bin/env python3
"""The oracle noise model of benchmark/backends/oracle_backend.h as an
external-process backend, a worked example of vo_bench_backend.

A backend never sees ground truth through the protocol; this one is a test
device that reads a KITTI-format pose file (12 numbers a line, T_world_cam of
frame k on line k + 1) named on its command line:

    example_oracle_backend.py POSES.txt [--seed N] [--rotation-sigma RAD]
        [--translation-sigma M] [--scale S] [--yaw-drift RAD]

It draws the same noise as the built-in oracle and the C plugin for a seed.
"""

import argparse
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import vo_bench_backend as vb  # noqa: E402

MASK = (1 << 64) - 1


def splitmix64_at(seed, counter):
    z = (seed + ((counter + 1) * 0x9E3779B97F4A7C15 & MASK)) & MASK
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK
    return z ^ (z >> 31)


def uniform_at(seed, counter):
    return (float(splitmix64_at(seed, counter) >> 12) + 0.5) * 2.0 ** -52


def normal_at(seed, k):
    u1 = uniform_at(seed, 2 * k)
    u2 = uniform_at(seed, 2 * k + 1)
    return math.sqrt(-2.0 * math.log(u1)) * math.cos(6.283185307179586 * u2)


def sequence_seed(seed, sequence_id):
    """seed XOR FNV-1a-64 of the sequence id's UTF-8 bytes."""
    h = 0xCBF29CE484222325
    for byte in sequence_id.encode("utf-8"):
        h = ((h ^ byte) * 0x100000001B3) & MASK
    return seed ^ h


def mat_mul(a, b):
    return [[a[r][0] * b[0][c] + a[r][1] * b[1][c] + a[r][2] * b[2][c] for c in range(3)] for r in range(3)]


def rodrigues(w):
    theta = math.sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2])
    out = [[1.0 if r == c else 0.0 for c in range(3)] for r in range(3)]
    if theta == 0.0:
        return out
    k = [w[0] / theta, w[1] / theta, w[2] / theta]
    kx = [[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]]
    kx2 = mat_mul(kx, kx)
    s = math.sin(theta)
    v = 1.0 - math.cos(theta)
    return [[out[r][c] + s * kx[r][c] + v * kx2[r][c] for c in range(3)] for r in range(3)]


def noisy_relative_pose(a, b, index, o, seed):
    ra = [[a[4 * r + c] for c in range(3)] for r in range(3)]
    rb = [[b[4 * r + c] for c in range(3)] for r in range(3)]
    d = [b[4 * r + 3] - a[4 * r + 3] for r in range(3)]
    rg = [[ra[0][r] * rb[0][c] + ra[1][r] * rb[1][c] + ra[2][r] * rb[2][c] for c in range(3)] for r in range(3)]
    tg = [ra[0][r] * d[0] + ra[1][r] * d[1] + ra[2][r] * d[2] for r in range(3)]
    n = [normal_at(seed, 6 * index + j) for j in range(6)]
    w = [o.rotation_sigma * n[0], o.rotation_sigma * n[1], o.rotation_sigma * n[2]]
    cy, sy = math.cos(o.yaw_drift), math.sin(o.yaw_drift)
    yaw = [[cy, 0.0, sy], [0.0, 1.0, 0.0], [-sy, 0.0, cy]]
    out = mat_mul(mat_mul(rg, rodrigues(w)), yaw)
    return [out[r] + [o.scale * tg[r] + o.translation_sigma * n[3 + r]] for r in range(3)]


class Oracle(vb.Backend):
    name = "example_oracle_py"
    translation = "metric"

    def __init__(self, *argv):
        parser = argparse.ArgumentParser(description=__doc__)
        parser.add_argument("poses")
        parser.add_argument("--seed", type=int, default=0)
        parser.add_argument("--rotation-sigma", type=float, default=0.0)
        parser.add_argument("--translation-sigma", type=float, default=0.0)
        parser.add_argument("--scale", type=float, default=1.0)
        parser.add_argument("--yaw-drift", type=float, default=0.0)
        self.options = parser.parse_args(list(argv))
        with open(self.options.poses) as f:
            self.poses = [[float(x) for x in line.split()] for line in f if line.strip()]
        self.previous = None

    def begin(self, info):
        self.previous = None
        self.seed = sequence_seed(self.options.seed, info["id"])

    def step(self, image_path, t_ns):
        index = self.frame_index
        previous, self.previous = self.previous, index
        if previous is None:
            return None
        return noisy_relative_pose(self.poses[previous], self.poses[index], index, self.options, self.seed)


if __name__ == "__main__":
    vb.run(Oracle, sys.argv[1:])
