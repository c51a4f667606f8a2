// Times the nuScenes loader on a dataset root (see loaders/tools/bench_nuscenes_index.sh):
//   vo_bench_nuscenes_index --root DIR --mode build   first open: parse the JSON tables, write the index
//   vo_bench_nuscenes_index --root DIR --mode open    later open: read the index, list, load one scene
// Prints one JSON line with wall times and this process's peak RSS (VmHWM).
// One run is one measurement: a multi-second index build is not something to
// repeat in a Google Benchmark loop, so this is a plain program; run it in a
// fresh process per measurement so that VmHWM belongs to that step alone.

#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>

#include "loaders/nuscenes.h"
#include "util/input_error.h"

namespace {

long StatusKb(const char* key) {
  std::ifstream status("/proc/self/status");
  std::string line;
  const std::string prefix = std::string(key) + ":";
  while (std::getline(status, line)) {
    if (line.rfind(prefix, 0) == 0) return std::stol(line.substr(prefix.size()));
  }
  return -1;
}

// User + system CPU seconds of this process: on a shared machine the wall
// time also counts the time other processes held the cores.
double CpuSeconds() {
  rusage usage;
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

double Seconds(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

}  // namespace

int main(int argc, char** argv) {
  std::string root, mode = "build";
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string arg = argv[i];
    if (arg == "--root") root = argv[i + 1];
    if (arg == "--mode") mode = argv[i + 1];
  }
  if (root.empty() || (mode != "build" && mode != "open")) {
    std::fprintf(stderr, "usage: vo_bench_nuscenes_index --root DIR --mode build|open\n");
    return 2;
  }
  try {
    vo::LoaderOptions options;
    if (mode == "build") options["rebuild_index"] = "true";
    const double cpu0 = CpuSeconds();
    const auto t0 = std::chrono::steady_clock::now();
    vo::NuScenesLoader loader(root, options);
    const auto t1 = std::chrono::steady_clock::now();
    const double open_cpu = CpuSeconds() - cpu0;
    const std::vector<vo::SequenceInfo> infos = loader.ListSequences();
    const auto t2 = std::chrono::steady_clock::now();
    std::size_t frames = 0;
    for (const vo::SequenceInfo& info : infos) frames += info.frames;
    const vo::Sequence first = loader.LoadSequence(infos.at(0).id);
    const auto t3 = std::chrono::steady_clock::now();
    std::printf(
        "{\"mode\": \"%s\", \"index_origin\": \"%s\", \"open_s\": %.3f, \"open_cpu_s\": %.3f, \"list_s\": %.6f, \"load_one_s\": %.6f, "
        "\"sequences\": %zu, \"cam_front_frames\": %zu, \"first_sequence_frames\": %zu, \"peak_rss_kb\": %ld, "
        "\"index\": \"%s\"}\n",
        mode.c_str(), loader.index_origin() == vo::NuScenesLoader::IndexOrigin::kBuilt ? "built" : "cache",
        Seconds(t0, t1), open_cpu, Seconds(t1, t2), Seconds(t2, t3), infos.size(), frames, first.frames.size(),
        StatusKb("VmHWM"), loader.index_path().c_str());
  } catch (const vo::InputError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 0;
}
