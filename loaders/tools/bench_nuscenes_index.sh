#!/usr/bin/env bash
# nuScenes index benchmark at trainval scale:
#   BUILD=/work/main/build-nusc loaders/tools/bench_nuscenes_index.sh [OUT_DIR]
# 1. generates synthetic tables (850 scenes, 2.6 M sample_data and ego_pose rows) in OUT_DIR;
# 2. (a) first open of the loader: index build time and peak RSS;
#    (c) second open (index only) time;
#    (b) python3 json.load of sample_data.json + ego_pose.json + the small tables (time, peak RSS);
# 3. deletes OUT_DIR (KEEP=1 keeps it).
# Targets: (a) <= 10% of (b); peak RSS of (a) <= 1.5 x size of sample_data.json.
set -euo pipefail
BUILD=${BUILD:-$(dirname "$0")/../../build-nusc}
OUT=${1:-/tmp/vo_bench_nuscenes_tables}
SCENES=${SCENES:-850}
ROWS=${ROWS:-2600000}
TABLES="$OUT/v1.0-trainval"

df -h "$(dirname "$OUT")"
uptime
rm -rf "$OUT"
trap '[ "${KEEP:-0}" = 1 ] || rm -rf "$OUT"' EXIT
start=$(date +%s.%N)
"$BUILD/loaders/make_nuscenes_tables" --out "$OUT" --scenes "$SCENES" --sample-data "$ROWS"
echo "generate_s: $(echo "$(date +%s.%N) - $start" | bc)"
ls -l "$TABLES"
# Both contenders read from the page cache.
cat "$TABLES"/*.json > /dev/null

echo "== (a) loader, first open (builds the index)"
"$BUILD/loaders/vo_bench_nuscenes_index" --root "$OUT" --mode build
echo "== (c) loader, second open (index only)"
"$BUILD/loaders/vo_bench_nuscenes_index" --root "$OUT" --mode open
ls -l "$TABLES/.vo_bench_index.bin"

echo "== (b) python3 json.load"
cd "$TABLES"
/usr/bin/time -f '{"python_json_load_s": %e, "python_cpu_s": %U + %S, "python_peak_rss_kb": %M}' python3 -c 'import json; [json.load(open(f)) for f in ["sample_data.json", "ego_pose.json", "scene.json", "sample.json", "calibrated_sensor.json", "sensor.json", "log.json"]]'
