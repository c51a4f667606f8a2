#!/usr/bin/env python3
"""What vobench.evaluate costs on NumPy poses against the C++ evaluation it wraps.

    PYTHONPATH=build/python /usr/bin/python3 python/bench/evaluate_bench.py \\
        --cpp-bench build/metrics/vo_bench_metrics_bench [--poses 1000000] [--repetitions 5]

The drive is the C++ benchmark's (RandomDrive seed 7, NoisyEstimate seed 8, scale 0.97) and the
evaluation the same (zerovo protocol, Sim3 alignment: segments, ATE, s_err, RPE). Timed here:
  numpy      vobench.evaluate(gt, est) on two N x 3 x 4 float64 arrays: conversion and checks of
             every pose, pairing, the evaluation, the result document and every array (segment
             errors, per-length curves, APE and RPE series, re-based and aligned trajectories)
  numpy-4x4  the same from N x 4 x 4 arrays
  trajectory vobench.evaluate on vobench.Trajectory objects (no conversion; still the copies
             pairing makes and all the arrays)
and, with --cpp-bench, BM_FullZerovoEvaluationSim3/N of vo_bench_metrics_bench (EvaluateSequence
alone on C++ trajectories). Both sides keep freed memory in the process, as vo-bench does, so
repetitions reuse pages instead of faulting them in. Medians of CPU time (the process's, single
threaded work) and of wall time, and the fastest CPU time (the least disturbed by other
processes on a loaded machine); the machine's load is printed with them, and the ratios to the
faster of the two C++ runs.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

import numpy as np

import vobench


def timed(function, repetitions):
    function()  # warm-up: first touch of the buffers
    cpu, wall = [], []
    for _ in range(repetitions):
        c0, w0 = time.process_time(), time.perf_counter()
        function()
        cpu.append(time.process_time() - c0)
        wall.append(time.perf_counter() - w0)
    return statistics.median(cpu), min(cpu), statistics.median(wall)


def cpp_times(binary, poses, repetitions):
    out = subprocess.run([binary, "--benchmark_filter=BM_FullZerovoEvaluationSim3/%d/" % poses,
                          "--benchmark_repetitions=%d" % repetitions, "--benchmark_format=json"],
                         capture_output=True, text=True, check=True)
    runs = json.loads(out.stdout)["benchmarks"]
    median = next(b for b in runs if b.get("aggregate_name") == "median")
    scale = {"ms": 1e-3, "us": 1e-6, "ns": 1e-9, "s": 1.0}[median["time_unit"]]
    fastest = min(b["cpu_time"] for b in runs if b.get("run_type") == "iteration")
    return median["cpu_time"] * scale, fastest * scale, median["real_time"] * scale


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--poses", type=int, default=1_000_000)
    parser.add_argument("--repetitions", type=int, default=7)
    parser.add_argument("--cpp-bench", help="path of vo_bench_metrics_bench (build/metrics/)")
    args = parser.parse_args()

    vobench.keep_freed_memory_in_process()
    truth = vobench.synthetic.random_drive(args.poses, 7)
    estimate = vobench.synthetic.noisy_estimate(truth, 8, scale=0.97)
    gt_3x4, est_3x4 = np.array(truth.poses), np.array(estimate.poses)
    gt_4x4, est_4x4 = truth.matrices(), estimate.matrices()
    result = vobench.evaluate(gt_3x4, est_3x4, align="sim3")
    sequence = result["sequences"][0]
    print("%d poses: %d segments, t_err %.4f %%, ATE %.4f m, %d RPE pairs" % (
        args.poses, sequence["segments"], sequence["t_err"], sequence["ate"],
        len(result.arrays[0].rpe)))

    rows = []
    if args.cpp_bench:
        rows.append(("C++ EvaluateSequence", cpp_times(args.cpp_bench, args.poses, args.repetitions)))
    rows.append(("numpy N x 3 x 4", timed(lambda: vobench.evaluate(gt_3x4, est_3x4, align="sim3"), args.repetitions)))
    rows.append(("numpy N x 4 x 4", timed(lambda: vobench.evaluate(gt_4x4, est_4x4, align="sim3"), args.repetitions)))
    rows.append(("vobench.Trajectory", timed(lambda: vobench.evaluate(truth, estimate, align="sim3"),
                                             args.repetitions)))
    if args.cpp_bench:
        rows.append(("C++ EvaluateSequence (again)", cpp_times(args.cpp_bench, args.poses, args.repetitions)))
    # The faster of the two C++ measurements is the reference: the ratios err against Python.
    cpp = [times for name, times in rows if name.startswith("C++")]
    print("%-30s %12s %12s %12s %9s %9s" % ("", "cpu median", "cpu min", "wall median", "median", "min"))
    for name, (cpu, fastest, wall) in rows:
        ratios = ("", "") if not cpp else ("%.2fx" % (cpu / min(c[0] for c in cpp)),
                                           "%.2fx" % (fastest / min(c[1] for c in cpp)))
        print("%-30s %9.1f ms %9.1f ms %9.1f ms %9s %9s" % ((name, cpu * 1e3, fastest * 1e3, wall * 1e3) + ratios))
    print("load average (1, 5, 15 min): %.2f %.2f %.2f on %d cores" % (os.getloadavg() + (os.cpu_count(),)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
