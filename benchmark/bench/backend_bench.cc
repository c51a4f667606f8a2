// Backend costs per frame: the built-in oracle, and the external-process
// protocol round trip (frame message out, pose reply in, JSON both ways) with
// a backend that does no work, in Python (python/vo_bench_backend.py) and
// in /bin/sh-free C++ terms: the child is `python3 echo.py`.
//
//   build-*/benchmark/vo_bench_backend_bench
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <benchmark/benchmark.h>

#include "benchmark/backends/oracle_backend.h"
#include "benchmark/backends/process_backend.h"
#include "metrics/synthetic_drive.h"

namespace vo {
namespace {

Sequence DriveSequence(std::size_t frames) {
  const Trajectory gt = RandomDrive(frames, 1);
  Sequence sequence;
  sequence.id = "bench";
  sequence.has_gt = true;
  for (std::size_t i = 0; i < frames; ++i) {
    Frame frame;
    frame.index = static_cast<std::int64_t>(i);
    frame.image_path = "/data/kitti/sequences/00/image_0/" + std::to_string(i) + ".png";
    frame.T_world_cam = gt.poses[i];
    sequence.frames.push_back(frame);
  }
  return sequence;
}

void RunFrames(benchmark::State& state, Backend& backend, const Sequence& sequence, bool pass_gt) {
  SequenceBegin begin;
  begin.sequence_id = sequence.id;
  begin.width = 1241;
  begin.height = 376;
  begin.sequence = pass_gt ? &sequence : nullptr;
  backend.BeginSequence(begin);
  std::size_t k = 0;
  FrameInput input;
  for (auto _ : state) {
    if (k == sequence.frames.size()) {  // a new sequence every N frames, as a run does
      backend.EndSequence();
      backend.BeginSequence(begin);
      k = 0;
    }
    const Frame& frame = sequence.frames[k++];
    input.index = frame.index;
    input.t_ns = frame.t_ns;
    input.image_path = frame.image_path;
    benchmark::DoNotOptimize(backend.ProcessFrame(input));
  }
  backend.EndSequence();
  state.SetItemsProcessed(state.iterations());
}

void BM_OracleFrame(benchmark::State& state) {
  const Sequence sequence = DriveSequence(1000);
  OracleOptions options;
  options.seed = 1;
  options.rotation_sigma_rad = 0.001;
  options.translation_sigma_m = 0.01;
  auto oracle = MakeOracleBackend(options);
  RunFrames(state, *oracle, sequence, true);
}
BENCHMARK(BM_OracleFrame);

std::filesystem::path EchoScript() {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("vo_bench_echo_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::filesystem::path path = dir / "echo_backend.py";
  std::ofstream(path) << "import sys\nsys.path.insert(0, '" << VO_PYTHON_DIR << "')\n"
                      << "import vo_bench_backend as vb\n"
                      << "class Echo(vb.Backend):\n"
                      << "    name = 'echo'\n"
                      << "    def step(self, image_path, t_ns):\n"
                      << "        return [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 1.0]]\n"
                      << "vb.run(Echo)\n";
  return path;
}

void BM_ProcessProtocolPythonEcho(benchmark::State& state) {
  if (std::system("python3 -c 'import json' > /dev/null 2>&1") != 0) {
    state.SkipWithError("python3 is not installed");
    return;
  }
  const Sequence sequence = DriveSequence(1000);
  const std::filesystem::path script = EchoScript();
  ProcessBackend backend({"python3", script.string()}, ProcessOptions{});
  RunFrames(state, backend, sequence, false);
  std::filesystem::remove_all(script.parent_path());
}
BENCHMARK(BM_ProcessProtocolPythonEcho)->Unit(benchmark::kMicrosecond);

void BM_ProcessProtocolShellCat(benchmark::State& state) {
  // The floor of the transport: a child that answers each frame with a fixed
  // pose line from /bin/sh's builtin read/echo loop (no JSON parsing in the child).
  const Sequence sequence = DriveSequence(1000);
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("vo_bench_sh_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::filesystem::path path = dir / "answer.sh";
  // The index must match: the shell cuts it out of the frame message.
  std::ofstream(path) << "read -r hello\necho '{\"type\":\"hello\",\"protocol\":1,\"translation\":\"metric\"}'\n"
                      << "first=1\n"
                      << "while read -r line; do\n"
                      << "  case \"$line\" in\n"
                      << "  *'\"type\":\"frame\"'*) i=${line#*\\\"index\\\":}; i=${i%%,*}\n"
                      << "    if [ $first = 1 ]; then first=0; echo \"{\\\"type\\\":\\\"pose\\\",\\\"index\\\":$i,\\\"T\\\":null}\";\n"
                      << "    else echo \"{\\\"type\\\":\\\"pose\\\",\\\"index\\\":$i,\\\"T\\\":[1,0,0,0,0,1,0,0,0,0,1,1]}\"; fi;;\n"
                      << "  *sequence_begin*) first=1;;\n"
                      << "  *bye*) exit 0;;\n"
                      << "  esac\n"
                      << "done\n";
  ProcessBackend backend({"/bin/sh", path.string()}, ProcessOptions{});
  RunFrames(state, backend, sequence, false);
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_ProcessProtocolShellCat)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace vo

BENCHMARK_MAIN();
