#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "benchmark/results_store.h"
#include "metrics/synthetic_drive.h"
#include "metrics/trajectory_io.h"
#include "tests/cli/cli_runner.h"
#include "tests/support/fixtures.h"
#include "tests/support/generated_kitti.h"

namespace vo {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::RunVoBench;

std::string Quoted(const fs::path& p) { return "'" + p.string() + "'"; }

fs::path MakeKittiDataset(std::size_t sequences, std::size_t frames) {
  return testing::MakeGeneratedKittiDataset("run_cli_kitti", std::vector<std::size_t>(sequences, frames), 1);
}

TEST(RunCommand, OracleOverAKittiLayoutStoresAndSummarises) {
  const fs::path root = MakeKittiDataset(2, 200);
  const fs::path db = testing::MakeTempDir("run_cli_db") / "r.db";
  const testing::CommandResult r = RunVoBench("run --dataset " + Quoted(root) + " --method oracle --db " + Quoted(db));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("2 scored, 0 failed"));
  EXPECT_THAT(r.output, HasSubstr("mean"));
  ResultsStore store(db);
  ASSERT_EQ(store.Runs().size(), 1u);
  EXPECT_EQ(store.Runs()[0].method, "oracle");
  EXPECT_EQ(store.Sequences(store.Runs()[0].id).size(), 2u);
}

TEST(RunCommand, MethodsListsTheShippedManifests) {
  const testing::CommandResult r = RunVoBench("methods");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* m : {"oracle", "classical", "zerovo"}) EXPECT_THAT(r.output, HasSubstr(m));
}

TEST(RunCommand, ZerovoWithoutModelStopsBeforeAnyWorkSayingWhatIsMissing) {
  const fs::path root = MakeKittiDataset(1, 20);
  const fs::path db = testing::MakeTempDir("run_cli_db") / "r.db";
  const testing::CommandResult r =
      RunVoBench("run --dataset " + Quoted(root) + " --method zerovo --db " + Quoted(db));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.output, HasSubstr("needs VO_BENCH_ZEROVO_ADAPTER"));
  EXPECT_FALSE(fs::exists(db));  // nothing was started
}

TEST(RunCommand, ZerovoPredictionsAreScoredWithoutTheModel) {
  const fs::path root = MakeKittiDataset(2, 150);
  const fs::path predictions = testing::MakeTempDir("run_cli_pred");
  for (const char* id : {"00", "01"}) fs::copy_file(root / "poses" / (std::string(id) + ".txt"), predictions / (std::string(id) + ".txt"));
  const fs::path db = testing::MakeTempDir("run_cli_db") / "r.db";
  const testing::CommandResult r = RunVoBench("run --dataset " + Quoted(root) + " --method zerovo --predictions " +
                                              Quoted(predictions) + " --db " + Quoted(db));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("2 scored"));
  ResultsStore store(db);
  for (const SequenceRecord& s : store.Sequences(store.Runs()[0].id)) EXPECT_NEAR(*s.ate, 0.0, 1e-9);
}

// A slow external backend; vo-bench is killed with SIGKILL mid-run and
// --resume completes the rest.
TEST(RunCommand, KillNineLosesOnlyTheSequencesInFlightAndResumeCompletes) {
  const fs::path root = MakeKittiDataset(5, 30);
  const fs::path dir = testing::MakeTempDir("run_cli_kill");
  std::ofstream(dir / "slow.py") << "import sys, time\nsys.path.insert(0, " << Quoted(VO_BENCH_PYTHON_DIR)
                                 << ")\nimport vo_bench_backend as vb\n"
                                    "class Slow(vb.Backend):\n"
                                    "    name = 'slow'\n"
                                    "    translation = 'up-to-scale'\n"
                                    "    def begin(self, info):\n        self.first = True\n"
                                    "    def step(self, image_path, t_ns):\n"
                                    "        time.sleep(0.05)\n"
                                    "        if self.first:\n            self.first = False\n            return None\n"
                                    "        return [[1,0,0,0],[0,1,0,0],[0,0,1,0.9]]\n"
                                    "if __name__ == '__main__':\n    vb.run(Slow)\n";
  std::ofstream(dir / "slow.json") << R"({"name": "slow", "kind": "process", "command": ["python3", "slow.py"],
                                       "translation": "up-to-scale", "intrinsics": "none"})";
  const fs::path db = dir / "r.db";
  const std::string run = "run --dataset " + Quoted(root) + " --method slow --db " + Quoted(db);
  const std::string env = "VO_BENCH_METHODS_PATH=" + Quoted(dir) + " ";
  // 5 sequences x 30 frames x 50 ms: ~7.5 s; killed after 3 s.
  const testing::CommandResult killed = RunVoBench("--version && " + env + "timeout -s KILL 3 " +
                                                   std::string(VO_BENCH_EXECUTABLE) + " " + run);
  std::size_t stored_before = 0;
  {
    ResultsStore store(db);
    ASSERT_EQ(store.Runs().size(), 1u);
    EXPECT_EQ(store.Runs()[0].status, "running");  // never finished
    stored_before = store.Sequences(store.Runs()[0].id).size();
  }
  EXPECT_LT(stored_before, 5u);
  const testing::CommandResult resumed = RunVoBench("--version && " + env + std::string(VO_BENCH_EXECUTABLE) + " " +
                                                    run + " --resume");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_THAT(resumed.output, HasSubstr(std::to_string(stored_before) + " resumed of 5"));
  ResultsStore store(db);
  ASSERT_EQ(store.Runs().size(), 1u);
  EXPECT_EQ(store.Runs()[0].status, "finished");
  const std::vector<SequenceRecord> all = store.Sequences(store.Runs()[0].id);
  ASSERT_EQ(all.size(), 5u);
  for (const SequenceRecord& s : all) EXPECT_EQ(s.status, SequenceStatus::kOk) << s.reason;
}

}  // namespace
}  // namespace vo
