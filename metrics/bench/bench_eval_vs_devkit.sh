#!/bin/sh
# Whole-process `vo-bench eval` against the KITTI devkit's algorithm
# (vo_bench_devkit_scan) on the same files: POSES poses at 100 Hz (default
# 200,000), GT and estimate in the KITTI pose format. Prints CPU time (user +
# sys) and wall time of each, the median of REPS runs, and the text-parse
# floor (vo_bench_read_trajectories reads the two files and stops).
#   metrics/bench/bench_eval_vs_devkit.sh [BUILD_DIR] [POSES] [REPS]
set -eu
build=${1:-build}
poses=${2:-200000}
reps=${3:-5}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
"$build/metrics/make_eval_bench_files" "$poses" "$dir/gt.txt" "$dir/est.txt"
echo "files: $(wc -c < "$dir/gt.txt") + $(wc -c < "$dir/est.txt") bytes, $poses poses each; load: $(cut -d' ' -f1-3 /proc/loadavg)"

# median of REPS runs: "cpu_s wall_s"
measure() {
  i=0
  : > "$dir/times"
  while [ "$i" -lt "$reps" ]; do
    /usr/bin/time -f "%U %S %e" -o "$dir/t" "$@" > "$dir/out" 2>/dev/null
    awk '{ printf "%.3f %.3f\n", $1 + $2, $3 }' "$dir/t" >> "$dir/times"
    i=$((i + 1))
  done
  sort -n "$dir/times" | awk -v n="$reps" 'NR == int((n + 1) / 2) { print }'
}

devkit=$(measure "$build/metrics/vo_bench_devkit_scan" "$dir/gt.txt" "$dir/est.txt")
echo "devkit algorithm (fscanf + scan from every start):  cpu $(echo "$devkit" | cut -d' ' -f1) s  wall $(echo "$devkit" | cut -d' ' -f2) s   $(cat "$dir/out")"
parse=$(measure "$build/metrics/vo_bench_read_trajectories" "$dir/gt.txt" "$dir/est.txt")
echo "vo-bench text parse only (the floor):               cpu $(echo "$parse" | cut -d' ' -f1) s  wall $(echo "$parse" | cut -d' ' -f2) s"
eval_=$(measure "$build/cli/vo-bench" eval "$dir/gt.txt" "$dir/est.txt" --protocol kitti --format json)
echo "vo-bench eval (segments, ATE+APE, s_err, RPE, stats): cpu $(echo "$eval_" | cut -d' ' -f1) s  wall $(echo "$eval_" | cut -d' ' -f2) s"
awk -v d="$devkit" -v e="$eval_" -v p="$parse" 'BEGIN {
  split(d, dv, " "); split(e, ev, " "); split(p, pv, " ");
  printf "speed-up (cpu): %.1fx; eval cpu / parse-floor cpu: %.2f; devkit cpu / parse-floor cpu: %.1f\n",
         dv[1] / ev[1], ev[1] / pv[1], dv[1] / pv[1] }'
