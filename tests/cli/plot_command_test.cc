#include <filesystem>
#include <fstream>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "metrics/synthetic_drive.h"
#include "metrics/trajectory_io.h"
#include "tests/cli/cli_runner.h"
#include "tests/support/fixtures.h"

namespace vo {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::StartsWith;
using testing::Quoted;
using testing::RunVoBench;

std::string ReadBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Every kind of figure in every format from the real KITTI 00 files: the
// files are what each format's magic says they are.
TEST(PlotCommand, EveryKindInEveryFormatOnKitti00) {
  VO_SKIP_WITHOUT_FIXTURES();
  const fs::path k = testing::FixturesDir() / "kitti";
  const std::string files = Quoted(k / "poses" / "00.txt") + " " + Quoted(k / "estimates" / "00_orbslam2.txt") + " " +
                            Quoted(k / "estimates" / "00_sptam.txt");
  const fs::path dir = testing::MakeTempDir("plot_kinds");
  for (const char* kind : {"trajectory", "ape", "rpe", "box", "per-length"}) {
    for (const char* ext : {"svg", "pdf", "png"}) {
      const fs::path out = dir / (std::string(kind) + "." + ext);
      const testing::CommandResult r =
          RunVoBench(std::string("plot ") + kind + " " + files + " --out " + Quoted(out) + " --align se3");
      ASSERT_EQ(r.exit_code, 0) << kind << " " << ext << "\n" << r.output;
      const std::string bytes = ReadBytes(out);
      ASSERT_GT(bytes.size(), 500u) << out;
      const std::string magic = std::string(ext) == "svg" ? "<?xml" : std::string(ext) == "pdf" ? "%PDF-" : "\x89PNG";
      EXPECT_THAT(bytes, StartsWith(magic)) << out;
      if (std::string(ext) == "svg") {
        EXPECT_THAT(bytes, HasSubstr("<svg")) << out;
      }
    }
  }
}

TEST(PlotCommand, UsageErrorsNameTheOptionAndExit2) {
  const fs::path dir = testing::MakeTempDir("plot_errors");
  const Trajectory gt = RandomDrive(300, 5);
  WriteTrajectory(dir / "gt.txt", gt, TrajectoryFormat::kKitti);
  WriteTrajectory(dir / "est.txt", NoisyEstimate(gt, 6, {}), TrajectoryFormat::kKitti);
  const std::string files = Quoted(dir / "gt.txt") + " " + Quoted(dir / "est.txt");
  const std::string out = " --out " + Quoted(dir / "f.svg");
  struct Case {
    std::string arguments, expected;
  };
  const Case cases[] = {
      {"trajectroy " + files + out, "kind trajectroy: unknown plot; expected trajectory, ape, rpe, box or per-length; did you mean 'trajectory'?"},
      {"ape " + files + " --out " + Quoted(dir / "f.jpg"), "unknown figure format"},
      {"trajectory " + files + out + " --plane xw", "--plane xw"},
      {"ape " + files + out + " --x speed", "--x speed"},
      {"ape " + files + out + " --x time", "--x time: est has no timestamps"},
      {"rpe " + files + out + " --rpe-unit meters", "--rpe-unit meters: unknown unit"},
      {"ape " + files + out + " --align sim4", "--align sim4: unknown alignment"},
      {"ape " + files + out + " --label a --label b", "--label: got 2 label(s) for 1 estimate(s)"},
      {"ape " + files + out + " --width 10", "--width 10"},
      {"trajectory " + files + " " + Quoted(dir / "est.txt") + out + " --color-by ape",
       "--color-by ape: colours one estimate by its APE; got 2 estimates"},
  };
  for (const Case& c : cases) {
    const testing::CommandResult r = RunVoBench("plot " + c.arguments);
    EXPECT_EQ(r.exit_code, 2) << c.arguments << "\n" << r.output;
    EXPECT_THAT(r.output, HasSubstr(c.expected)) << c.arguments;
  }
  const testing::CommandResult missing = RunVoBench("plot ape " + Quoted(dir / "gt.txt") + " " +
                                                    Quoted(dir / "missing.txt") + out);
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_THAT(missing.output, HasSubstr("missing.txt: no such file"));
}

}  // namespace
}  // namespace vo
