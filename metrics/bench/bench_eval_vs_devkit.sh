#!/bin/sh
# Whole-process `vo-bench eval` against the KITTI devkit's algorithm
# (vo_bench_devkit_scan) on the same files: POSES poses at 100 Hz (default
# 200,000), GT and estimate in the KITTI pose format. Prints CPU time (user +
# sys) and wall time of each, the median of REPS runs, and the parts of eval:
# the text-parse floor and the metrics-only process (vo_bench_eval_core: the
# same reading, pairing, scoring and JSON without vo-bench's start-up), and
# the start-up alone (vo-bench --version).
# Target (issue 14): whole-process eval at least 10x faster than the devkit's
# algorithm in CPU time. The parse floor bounds what any eval of these text
# files can reach, so the last line prints both the target and that bound.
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
parse=$(measure "$build/metrics/vo_bench_eval_core" --parse-only "$dir/gt.txt" "$dir/est.txt")
echo "text parse only (the floor):                        cpu $(echo "$parse" | cut -d' ' -f1) s  wall $(echo "$parse" | cut -d' ' -f2) s"
core=$(measure "$build/metrics/vo_bench_eval_core" "$dir/gt.txt" "$dir/est.txt")
echo "eval, metrics library only (no vo-bench start-up):  cpu $(echo "$core" | cut -d' ' -f1) s  wall $(echo "$core" | cut -d' ' -f2) s"
startup=$(measure "$build/cli/vo-bench" --version)
echo "vo-bench start-up alone (--version):                cpu $(echo "$startup" | cut -d' ' -f1) s  wall $(echo "$startup" | cut -d' ' -f2) s"
eval_=$(measure "$build/cli/vo-bench" eval "$dir/gt.txt" "$dir/est.txt" --protocol kitti --format json)
echo "vo-bench eval (segments, ATE+APE, s_err, RPE, stats): cpu $(echo "$eval_" | cut -d' ' -f1) s  wall $(echo "$eval_" | cut -d' ' -f2) s"
awk -v d="$devkit" -v e="$eval_" -v p="$parse" -v c="$core" 'BEGIN {
  split(d, dv, " "); split(e, ev, " "); split(p, pv, " "); split(c, cv, " ");
  printf "speed-up over the devkit (cpu): vo-bench eval %.1fx, metrics-only process %.1fx, parse floor %.1fx\n",
         dv[1] / ev[1], dv[1] / cv[1], dv[1] / pv[1];
  printf "target: >= 10x (%s); the parse floor allows at most %.1fx\n",
         (dv[1] / ev[1] >= 10 ? "met" : "not met"), dv[1] / pv[1] }'
