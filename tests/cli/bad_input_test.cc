// The bad-input suite of issue 12: every bad input, argument, fault and
// hostile dataset it lists, tried through the built vo-bench as a user would.
// Each case asserts the exit code and the words of the message, and that no
// wrong number, half-written file or raw control character comes out.
// docs/robustness.md lists what each command promises and names these tests;
// .ci/run runs this suite again under AddressSanitizer and UBSan.

#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <nlohmann/json.hpp>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "benchmark/results_store.h"
#include "gta_capture_format/capture_io.h"
#include "tests/cli/cli_runner.h"
#include "tests/support/fixtures.h"
#include "tests/support/generated_kitti.h"
#include "tests/support/minimal_nuscenes.h"

namespace vo {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;
using testing::CommandResult;
using testing::Quoted;
using testing::RunVoBench;

// Runs vo-bench after `shell_setup` (e.g. a file size limit) in a subshell,
// so that the limit applies to vo-bench only; `wrapper` goes before the
// executable (timeout 60).
CommandResult RunWithSetup(const std::string& shell_setup, const std::string& arguments,
                           const std::string& wrapper = "") {
  return testing::RunShell("(" + shell_setup + "; exec " + wrapper + " " + std::string(VO_BENCH_EXECUTABLE) + " " +
                           arguments + ")");
}

// A full disk, as far as vo-bench can tell: writes past 512 bytes fail with
// EFBIG ("File too large"); SIGXFSZ is ignored so that the write returns.
constexpr const char* kDiskFull = "trap '' XFSZ; ulimit -f 1";

using testing::ReadFileText;
using testing::WriteFileText;

// Files in `dir` (recursively), for "nothing half-written remains".
std::vector<std::string> FilesIn(const fs::path& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : fs::recursive_directory_iterator(dir, ec)) names.push_back(entry.path().filename().string());
  return names;
}

// KITTI 12-column lines of a straight drive along z, 1 m a frame, with one
// line's tz replaced by `bad` when `bad_line` > 0 (1-based).
std::string KittiDrive(std::size_t frames, std::size_t bad_line = 0, const std::string& bad = "") {
  std::string text;
  for (std::size_t i = 0; i < frames; ++i) {
    const std::string tz = i + 1 == bad_line ? bad : std::to_string(i) + ".0";
    // A slight sideways weave, so that Sim3/SE3 alignment is determined.
    text += "1 0 0 " + std::to_string(0.1 * static_cast<double>(i % 3)) + " 0 1 0 0 0 0 1 " + tz + "\n";
  }
  return text;
}

bool HasRawControl(const std::string& text) {
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if ((u < 0x20 && c != '\n' && c != '\t' && c != '\r') || u == 0x7F) return true;
  }
  return false;
}

// ---------------------------------------------------------------------------
// eval: the finite-number rule, FIFOs, seconds options, BOM, atomic --out.

class EvalBadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir("bad_eval");
    gt_ = dir_ / "gt.txt";
    WriteFileText(gt_, KittiDrive(30));
  }
  fs::path dir_, gt_;
};

TEST_F(EvalBadInput, A1e308TranslationIsAnErrorNamingFileAndLineNotAnInfScore) {
  const fs::path est = dir_ / "est.txt";
  WriteFileText(est, KittiDrive(30, 3, "1e308"));
  for (const char* format : {"table", "json"}) {
    const CommandResult r = RunVoBench("eval " + Quoted(gt_) + " " + Quoted(est) + " --format " + format);
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_THAT(r.output, HasSubstr(est.string() + ":3: column 12 (a position): found 1e+308; expected a finite "
                                                   "number with |value| <= 1e+09"));
    EXPECT_THAT(r.output, Not(HasSubstr("inf")));
    EXPECT_THAT(r.output, Not(HasSubstr("null")));
  }
}

TEST_F(EvalBadInput, A1e200PositionUnderSim3IsNamedNotCalledCollinear) {
  const fs::path est = dir_ / "est.txt";
  WriteFileText(est, KittiDrive(30, 7, "1e200"));
  const CommandResult r = RunVoBench("eval " + Quoted(gt_) + " " + Quoted(est) + " --align sim3");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr(est.string() + ":7: column 12 (a position): found 1e+200"));
  EXPECT_THAT(r.output, Not(HasSubstr("collinear")));
}

TEST_F(EvalBadInput, AFifoAsEstimateIsRefusedAtOnceNotReadForever) {
  const fs::path fifo = dir_ / "est.txt";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // timeout(1) turns a hang into exit 124 (not 1) instead of a stuck test.
  const CommandResult r = RunWithSetup("true", "eval " + Quoted(gt_) + " " + Quoted(fifo), "timeout 60");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr(fifo.string() + ": is a FIFO (named pipe); expected a trajectory file"));
  const CommandResult gt_fifo = RunWithSetup("true", "eval " + Quoted(fifo) + " " + Quoted(gt_), "timeout 60");
  EXPECT_EQ(gt_fifo.exit_code, 1);
  EXPECT_THAT(gt_fifo.output, HasSubstr("is a FIFO (named pipe)"));
}

TEST_F(EvalBadInput, SecondsOptionsMustBeFinite) {
  const CommandResult nan_diff = RunVoBench("eval " + Quoted(gt_) + " " + Quoted(gt_) + " --max-time-diff nan");
  EXPECT_EQ(nan_diff.exit_code, 2) << nan_diff.output;
  EXPECT_THAT(nan_diff.output, HasSubstr("--max-time-diff nan: expected a finite number of seconds, 0 <= value"));
  EXPECT_THAT(nan_diff.output, Not(HasSubstr("9223372036854775808")));
  const CommandResult negative = RunVoBench("eval " + Quoted(gt_) + " " + Quoted(gt_) + " --max-time-diff -1");
  EXPECT_EQ(negative.exit_code, 2);
  EXPECT_THAT(negative.output, HasSubstr("--max-time-diff -1: expected a finite number of seconds"));
  for (const char* value : {"inf", "nan", "1e300"}) {
    const CommandResult offset =
        RunVoBench("eval " + Quoted(gt_) + " " + Quoted(gt_) + " --time-offset " + std::string(value));
    EXPECT_EQ(offset.exit_code, 2) << value << ": " << offset.output;
    EXPECT_THAT(offset.output, HasSubstr("--time-offset"));
    EXPECT_THAT(offset.output, HasSubstr("expected a finite number of seconds, |value| <= 9.2e+09"));
  }
  // The crop and interpolation options become nanoseconds by the same rule.
  for (const char* option : {"--t-start 1e300", "--t-end nan", "--interpolate-gt --max-interpolation-gap 1e300"}) {
    const CommandResult r = RunVoBench("eval " + Quoted(gt_) + " " + Quoted(gt_) + " " + option);
    EXPECT_EQ(r.exit_code, 2) << option << ": " << r.output;
    EXPECT_THAT(r.output, HasSubstr("expected a finite number of seconds")) << option;
  }
  const CommandResult frames = RunVoBench("eval " + Quoted(gt_) + " " + Quoted(gt_) + " --rpe-delta 1e300");
  EXPECT_EQ(frames.exit_code, 2) << frames.output;
  EXPECT_THAT(frames.output, HasSubstr("no RPE pair on any trajectory"));
}

TEST_F(EvalBadInput, AFailedStoreWriteLeavesNoStoreFile) {
  const fs::path db = testing::MakeTempDir("bad_eval_db") / "r.db";
  const std::string args = "eval " + Quoted(gt_) + " " + Quoted(gt_) + " --db " + Quoted(db) + " --method m";
  const CommandResult r = RunWithSetup(kDiskFull, args);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr(db.string() + ": cannot create the results store"));
  EXPECT_THAT(FilesIn(db.parent_path()), ::testing::IsEmpty());
  const CommandResult again = RunVoBench(args);
  EXPECT_EQ(again.exit_code, 0) << again.output;
  EXPECT_THAT(again.output, HasSubstr("stored as run 1"));
}

TEST_F(EvalBadInput, AUtf8ByteOrderMarkIsAcceptedAsInEveryReader) {
  const fs::path bom = dir_ / "bom.txt";
  WriteFileText(bom, "\xEF\xBB\xBF" + KittiDrive(30));
  const CommandResult r = RunVoBench("eval " + Quoted(gt_) + " " + Quoted(bom));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("bom"));
  EXPECT_THAT(r.output, Not(HasSubstr("???")));
}

TEST_F(EvalBadInput, AFailedOutWriteLeavesNoFileAndSaysWhy) {
  const fs::path out = dir_ / "out" / "scores.json";
  fs::create_directories(out.parent_path());
  const CommandResult r =
      RunWithSetup(kDiskFull, "eval " + Quoted(gt_) + " " + Quoted(gt_) + " --format json --segments --out " + Quoted(out));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr(out.string() + ": cannot write"));
  EXPECT_THAT(r.output, HasSubstr("File too large"));
  EXPECT_THAT(FilesIn(out.parent_path()), ::testing::IsEmpty());
  const CommandResult to_dir = RunVoBench("eval " + Quoted(gt_) + " " + Quoted(gt_) + " --out " + Quoted(dir_));
  EXPECT_EQ(to_dir.exit_code, 1);
  EXPECT_THAT(to_dir.output, HasSubstr(dir_.string() + ": is a directory; expected a file name to write"));
}

TEST_F(EvalBadInput, OutOntoAPipeADeviceOrASymlinkWritesThroughAndReplacesNothing) {
  // A FIFO read by cat: written directly, and still a FIFO afterwards.
  const fs::path fifo = dir_ / "pipe";
  const fs::path captured = dir_ / "captured.txt";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const CommandResult piped = RunWithSetup("(cat " + Quoted(fifo) + " > " + Quoted(captured) + " &)",
                                           "eval " + Quoted(gt_) + " " + Quoted(gt_) + " --out " + Quoted(fifo),
                                           "timeout 60");
  EXPECT_EQ(piped.exit_code, 0) << piped.output;
  EXPECT_TRUE(fs::is_fifo(fifo)) << "the output replaced the FIFO with a regular file";
  for (int i = 0; i < 100 && ReadFileText(captured).find("ATE") == std::string::npos; ++i) ::usleep(50000);
  EXPECT_THAT(ReadFileText(captured), HasSubstr("ATE"));
  // A character device like /dev/null (made here, where root may make one).
  const fs::path device = dir_ / "null";
  if (::mknod(device.c_str(), S_IFCHR | 0666, makedev(1, 3)) == 0) {
    const CommandResult r = RunVoBench("eval " + Quoted(gt_) + " " + Quoted(gt_) + " --out " + Quoted(device));
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_TRUE(fs::is_character_file(device)) << "the output replaced the device with a regular file";
  }
  // A symlink: the file it points to is replaced, the link stays.
  const fs::path real = dir_ / "real.json";
  const fs::path link = dir_ / "link.json";
  WriteFileText(real, "old");
  fs::create_symlink("real.json", link);
  const CommandResult r = RunVoBench("eval " + Quoted(gt_) + " " + Quoted(gt_) + " --format json --out " + Quoted(link));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_THAT(ReadFileText(real), HasSubstr("\"sequences\""));
}

// ---------------------------------------------------------------------------
// import: ranges, nan, BOM, no empty store left behind.

class ImportBadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir("bad_import");
    db_ = dir_ / "store" / "results.db";
    fs::create_directories(db_.parent_path());
  }
  CommandResult ImportCsv(const std::string& rows) {
    const fs::path csv = dir_ / "results.csv";
    WriteFileText(csv, "sequence,t_err,r_err,ate,s_err\n" + rows);
    return RunVoBench("import csv " + Quoted(csv) + " --method m --dataset kitti --db " + Quoted(db_));
  }
  fs::path dir_, db_;
};

TEST_F(ImportBadInput, ImpossibleValuesAreRefusedNamingMetricAndBound) {
  struct Case {
    std::string row;
    std::string words;
  };
  const std::vector<Case> cases = {
      {"00,1.0,0.5,-1,0.1\n", "results.csv:2: column ate: refused ate -1: expected a finite number, 0 <= ate <= 1e+10 m"},
      {"00,1.0,0.5,1e308,0.1\n", "results.csv:2: column ate: refused ate 1e+308"},
      {"00,1.0,0.5,nan,0.1\n", "results.csv:2: column ate: refused 'nan': expected a finite number, or an empty cell"},
      {"00,1.0,0.5,2.0,1.5\n", "results.csv:2: column s_err: refused s_err 1.5: expected a finite number, 0 <= s_err <= 1"},
      {"00,-3,0.5,2.0,0.1\n", "column t_err: refused t_err -3"},
      {"00,1.0,200,2.0,0.1\n", "column r_err: refused r_err 200: expected a finite number, 0 <= r_err <= 180 deg/100m"},
      {"00,1.0,0.5,inf,0.1\n", "column ate: refused 'inf': expected a finite number"},
  };
  for (const Case& c : cases) {
    const CommandResult r = ImportCsv(c.row);
    EXPECT_EQ(r.exit_code, 1) << c.row << r.output;
    EXPECT_THAT(r.output, HasSubstr(c.words)) << c.row;
    EXPECT_FALSE(fs::exists(db_)) << "a refused import created " << db_;
  }
  const fs::path json = dir_ / "results.json";
  WriteFileText(json, R"([{"sequence": "00", "t_err": 1.0, "r_err": 0.5, "ate": -2.0, "s_err": 0.1}])");
  const CommandResult j = RunVoBench("import json " + Quoted(json) + " --method m --dataset kitti --db " + Quoted(db_));
  EXPECT_EQ(j.exit_code, 1);
  EXPECT_THAT(j.output, HasSubstr("[0].ate: refused ate -2"));
  const fs::path zerovo = dir_ / "KITTI.json";
  WriteFileText(zerovo, R"({"000": {"00": [2.1, 0.9, 12.3, 7.0]}})");
  const CommandResult z = RunVoBench("import zerovo " + Quoted(zerovo) + " --method m --db " + Quoted(db_));
  EXPECT_EQ(z.exit_code, 1);
  EXPECT_THAT(z.output, HasSubstr("[3]: refused s_err 7"));
  EXPECT_FALSE(fs::exists(db_));
}

TEST_F(ImportBadInput, UndefinedIsAnEmptyCellNullOrNaAndABomIsAccepted) {
  const fs::path csv = dir_ / "bom.csv";
  WriteFileText(csv, "\xEF\xBB\xBFsequence,t_err,r_err,ate,s_err\n00,,n/a,1.5,null\n");
  const CommandResult r = RunVoBench("import csv " + Quoted(csv) + " --method m --dataset kitti --db " + Quoted(db_));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ResultsStore store(db_);
  const std::vector<SequenceRecord> rows = store.Sequences(store.Runs().at(0).id);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_FALSE(rows[0].scores.t_err.has_value());
  EXPECT_FALSE(rows[0].scores.s_err.has_value());
  EXPECT_DOUBLE_EQ(*rows[0].scores.ate, 1.5);
}

TEST_F(ImportBadInput, AFullDiskLeavesNoStoreFile) {
  const fs::path csv = dir_ / "ok.csv";
  WriteFileText(csv, "sequence,t_err,r_err,ate,s_err\n00,1,0.5,2,0.1\n01,1,0.5,2,0.1\n");
  const CommandResult r =
      RunWithSetup(kDiskFull, "import csv " + Quoted(csv) + " --method m --dataset kitti --db " + Quoted(db_));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr(db_.parent_path().string()));
  EXPECT_THAT(FilesIn(db_.parent_path()), ::testing::IsEmpty());
  const CommandResult again = RunVoBench("import csv " + Quoted(csv) + " --method m --dataset kitti --db " + Quoted(db_));
  EXPECT_EQ(again.exit_code, 0) << again.output;
  EXPECT_THAT(again.output, HasSubstr("2 sequences imported"));
}

// ---------------------------------------------------------------------------
// The store and report: a directory as the store, atomic --out, counts.

class StoreBadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir("bad_store");
    db_ = dir_ / "results.db";
    // Enough sequences that an HTML report is larger than the 40 KB the
    // full-disk case allows (SQLite's WAL index alone needs 32 KB).
    std::string rows = "sequence,t_err,r_err,ate,s_err\n";
    for (int i = 0; i < 400; ++i) rows += "seq" + std::to_string(i) + ",1," + "0.5,2," + "0.1\n";
    const fs::path csv = dir_ / "results.csv";
    WriteFileText(csv, rows);
    ASSERT_EQ(RunVoBench("import csv " + Quoted(csv) + " --method m --dataset kitti --db " + Quoted(db_)).exit_code, 0);
  }
  fs::path dir_, db_;
};

TEST_F(StoreBadInput, ADirectoryAsTheStoreIsNamedAsADirectory) {
  const fs::path folder = dir_ / "a_folder";
  fs::create_directories(folder);
  const CommandResult report = RunVoBench("report --db " + Quoted(folder));
  EXPECT_EQ(report.exit_code, 1) << report.output;
  EXPECT_THAT(report.output, HasSubstr(folder.string() + ": is a directory; expected a results store file (SQLite)"));
  EXPECT_THAT(report.output, Not(HasSubstr("no such results store")));
  const fs::path kitti = testing::MakeGeneratedKittiDataset("bad_store_kitti", {12});
  const CommandResult run = RunVoBench("run --dataset " + Quoted(kitti) + " --method oracle --db " + Quoted(folder));
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_THAT(run.output, HasSubstr(folder.string() + ": is a directory; expected a results store file (SQLite)"));
  const CommandResult missing = RunVoBench("report --db " + Quoted(dir_ / "nothing.db"));
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_THAT(missing.output, HasSubstr("no such results store"));
}

TEST_F(StoreBadInput, AFailedReportWriteLeavesNoFileAndTheOldOneIntact) {
  const fs::path out_dir = dir_ / "out";
  fs::create_directories(out_dir);
  const fs::path out = out_dir / "report.html";
  const std::string disk_full = "trap '' XFSZ; ulimit -f 80";
  const CommandResult r = RunWithSetup(disk_full, "report --db " + Quoted(db_) + " --out " + Quoted(out));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr(out.string() + ": cannot write: File too large"));
  EXPECT_THAT(FilesIn(out_dir), ::testing::IsEmpty());
  WriteFileText(out, "previous report");
  const CommandResult again = RunWithSetup(disk_full, "report --db " + Quoted(db_) + " --out " + Quoted(out));
  EXPECT_EQ(again.exit_code, 1);
  EXPECT_EQ(ReadFileText(out), "previous report");
  EXPECT_EQ(FilesIn(out_dir).size(), 1u);
  const CommandResult ok = RunVoBench("report --db " + Quoted(db_) + " --out " + Quoted(out));
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_THAT(ReadFileText(out), HasSubstr("<html"));
}

TEST_F(StoreBadInput, NegativeCountsAreRefused) {
  const CommandResult r = RunVoBench("report --db " + Quoted(db_) + " --max-plots -1");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--max-plots -1: expected 0..100000"));
}

// ---------------------------------------------------------------------------
// run and validate on KITTI layouts: jobs, snippet, containment, validation.

class KittiBadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = testing::MakeGeneratedKittiDataset("bad_kitti", {20});
    db_ = testing::MakeTempDir("bad_kitti_db") / "r.db";
  }
  CommandResult Run(const std::string& extra) {
    return RunVoBench("run --dataset " + Quoted(root_) + " --method oracle --db " + Quoted(db_) + " " + extra);
  }
  fs::path root_, db_;
};

TEST_F(KittiBadInput, JobsAndSnippetAreBoundedBeforeAnyWork) {
  for (const char* jobs : {"100000", "20000", "-1", "0"}) {
    const CommandResult r = Run(std::string("--jobs ") + jobs);
    EXPECT_EQ(r.exit_code, 1) << jobs << ": " << r.output;
    EXPECT_THAT(r.output, HasSubstr(std::string("--jobs ") + jobs + ": expected 1.."));
    EXPECT_THAT(r.output, HasSubstr("per core"));
    EXPECT_FALSE(fs::exists(db_)) << "no store before the arguments are good";
  }
  const CommandResult snippet = Run("--snippet -1");
  EXPECT_EQ(snippet.exit_code, 1) << snippet.output;
  EXPECT_THAT(snippet.output, HasSubstr("--snippet -1: expected 0.."));
  // What was typed is quoted, not what a clamp made of it.
  const CommandResult huge = Run("--snippet 99999999999999999999");
  EXPECT_EQ(huge.exit_code, 1) << huge.output;
  EXPECT_THAT(huge.output, HasSubstr("--snippet 99999999999999999999: expected 0.."));
  const CommandResult typo = Run("--jobs 2x");
  EXPECT_EQ(typo.exit_code, 1) << typo.output;
  EXPECT_THAT(typo.output, HasSubstr("--jobs 2x: expected an integer 1.."));
  EXPECT_FALSE(fs::exists(db_));
  const CommandResult ok = Run("--jobs 4");
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_THAT(ok.output, HasSubstr("1 scored, 0 failed"));
}

TEST_F(KittiBadInput, AnImageSymlinkedOutOfTheRootIsNeitherValidatedNorRead) {
  const fs::path outside = testing::MakeTempDir("bad_kitti_outside") / "elsewhere.png";
  const fs::path image = root_ / "sequences" / "00" / "image_0" / "000003.png";
  fs::copy_file(image, outside);
  fs::remove(image);
  fs::create_symlink(outside, image);
  const CommandResult v = RunVoBench("validate " + Quoted(root_) + " --decode-all");
  EXPECT_EQ(v.exit_code, 1) << v.output;
  EXPECT_THAT(v.output, HasSubstr(image.string() + ": resolves to " + outside.string() + ", outside the dataset root"));
  const CommandResult r = Run("");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("0 scored, 1 failed"));
  EXPECT_THAT(r.output, HasSubstr("outside the dataset root"));
}

TEST_F(KittiBadInput, RunRefusesWhatValidateCallsAnErrorUnlessNoValidate) {
  struct Case {
    double frame5_s;  // the stamp of frame 5 (frame 4 is at 0.4 s)
    std::string words;
  };
  for (const Case& c : {Case{0.4, "duplicate timestamp"}, Case{0.35, "timestamp goes backwards"}}) {
    std::string times;
    for (int i = 0; i < 20; ++i) times += std::to_string(i == 5 ? c.frame5_s : i * 0.1) + "\n";
    WriteFileText(root_ / "sequences" / "00" / "times.txt", times);
    db_ = testing::MakeTempDir("bad_kitti_validate_db") / "r.db";
    const CommandResult v = RunVoBench("validate " + Quoted(root_));
    EXPECT_EQ(v.exit_code, 1) << v.output;
    EXPECT_THAT(v.output, HasSubstr(c.words));
    const CommandResult r = Run("");
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_THAT(r.output, HasSubstr("0 scored, 1 failed"));
    EXPECT_THAT(r.output, HasSubstr("validate: "));
    EXPECT_THAT(r.output, HasSubstr(c.words));
    EXPECT_THAT(r.output, HasSubstr("--no-validate scores the sequence anyway"));
    {
      ResultsStore store(db_);
      const SequenceRecord stored = store.Sequences(store.Runs().at(0).id).at(0);
      EXPECT_EQ(stored.status, SequenceStatus::kFailed);
      EXPECT_FALSE(stored.scores.ate.has_value());
    }
    const CommandResult forced = Run("--no-validate");
    EXPECT_EQ(forced.exit_code, 0) << forced.output;
    EXPECT_THAT(forced.output, HasSubstr("1 scored, 0 failed"));
  }
}

TEST_F(KittiBadInput, AFailedConvertLeavesNoPartialFolderAndTheRetryWorks) {
  const fs::path out = testing::MakeTempDir("bad_kitti_convert") / "plain";
  const CommandResult r = RunWithSetup(kDiskFull, "convert " + Quoted(root_) + " --out " + Quoted(out));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("File too large"));
  EXPECT_FALSE(fs::exists(out));
  EXPECT_THAT(FilesIn(out.parent_path()), ::testing::IsEmpty());
  const CommandResult again = RunVoBench("convert " + Quoted(root_) + " --out " + Quoted(out));
  EXPECT_EQ(again.exit_code, 0) << again.output;
  EXPECT_TRUE(fs::is_regular_file(out / "manifest.json"));
}

TEST_F(KittiBadInput, ACalibrationWithABomAndAnAbsurdNumber) {
  const fs::path calib = root_ / "sequences" / "00" / "calib.txt";
  const std::string good = ReadFileText(calib);
  WriteFileText(calib, "\xEF\xBB\xBF" + good);
  const CommandResult bom = RunVoBench("datasets info " + Quoted(root_));
  EXPECT_EQ(bom.exit_code, 0) << bom.output;
  WriteFileText(calib, "P0: 1e300 0 32 0 0 100 16 0 0 0 1 0\n");
  const CommandResult absurd = RunVoBench("validate " + Quoted(root_));
  EXPECT_EQ(absurd.exit_code, 1) << absurd.output;
  EXPECT_THAT(absurd.output, HasSubstr(calib.string() + ":1: P0: found 1e+300; expected a finite number with |value| <= 1e+09"));
}

// The plain layout convert writes, read back: its image links may lead into
// the dataset it was converted from and nowhere else; its manifest keeps the
// finite-number rule and never blocks as a FIFO.
class PlainBadInput : public KittiBadInput {
 protected:
  void SetUp() override {
    KittiBadInput::SetUp();
    plain_ = testing::MakeTempDir("bad_plain") / "plain";
    const CommandResult c = RunVoBench("convert " + Quoted(root_) + " --out " + Quoted(plain_));
    ASSERT_EQ(c.exit_code, 0) << c.output;
  }
  nlohmann::json Manifest() const { return nlohmann::json::parse(ReadFileText(plain_ / "manifest.json")); }
  void WriteManifest(const nlohmann::json& j) const { WriteFileText(plain_ / "manifest.json", j.dump()); }
  fs::path plain_;
};

TEST_F(PlainBadInput, ImageLinksLeadIntoTheSourceDatasetOnly) {
  const CommandResult ok = RunVoBench("validate " + Quoted(plain_) + " --decode-all");
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  const fs::path link = plain_ / "images" / "00" / "000003.png";
  ASSERT_TRUE(fs::is_symlink(link));
  fs::remove(link);
  fs::create_symlink("/etc/passwd", link);
  const CommandResult v = RunVoBench("validate " + Quoted(plain_) + " --decode-all");
  EXPECT_EQ(v.exit_code, 1) << v.output;
  EXPECT_THAT(v.output, HasSubstr("image_files[3]: " + link.string() + ": resolves to /etc/passwd, outside the dataset root"));
  EXPECT_THAT(v.output, HasSubstr("or the converted dataset " + fs::canonical(root_).string()));
  const CommandResult r = RunVoBench("run --dataset " + Quoted(plain_) + " --method oracle --db " + Quoted(db_));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("0 scored, 1 failed"));
  EXPECT_THAT(r.output, HasSubstr("outside the dataset root"));
  // A manifest naming /etc as the source does not make /etc a root.
  nlohmann::json j = Manifest();
  j["source_root"] = "/etc";
  WriteManifest(j);
  const CommandResult etc = RunVoBench("validate " + Quoted(plain_));
  EXPECT_EQ(etc.exit_code, 1) << etc.output;
  EXPECT_THAT(etc.output, HasSubstr("the manifest's source_root '/etc' is not a kitti dataset"));
  // A file name with a path in it is refused before anything is resolved.
  j = Manifest();
  j["sequences"][0]["image_files"][0] = "../../../../../../etc/passwd";
  WriteManifest(j);
  const CommandResult dotdot = RunVoBench("validate " + Quoted(plain_));
  EXPECT_EQ(dotdot.exit_code, 1) << dotdot.output;
  EXPECT_THAT(dotdot.output, HasSubstr("image file '../../../../../../etc/passwd'; expected a file name inside images/00"));
}

TEST_F(PlainBadInput, AbsurdNumbersInTheManifestAreNamedAndAFifoManifestDoesNotBlock) {
  const nlohmann::json good = Manifest();
  nlohmann::json j = good;
  j["sequences"][0]["camera"]["fx"] = 1e300;
  WriteManifest(j);
  const CommandResult fx = RunVoBench("datasets info " + Quoted(plain_));
  EXPECT_EQ(fx.exit_code, 1) << fx.output;
  EXPECT_THAT(fx.output, HasSubstr("sequence 00.camera.fx: found 1e+300; expected a finite number with |value| <= 1e+09"));
  for (const nlohmann::json& frames : {nlohmann::json(1e300), nlohmann::json(-3), nlohmann::json("20")}) {
    j = good;
    j["sequences"][0]["frames"] = frames;
    WriteManifest(j);
    const CommandResult r = RunVoBench("datasets info " + Quoted(plain_));
    EXPECT_EQ(r.exit_code, 1) << frames.dump() << ": " << r.output;
    EXPECT_THAT(r.output, HasSubstr("no frames of the expected type")) << frames.dump();
  }
  j = good;
  j["sequences"][0]["t_ns"][2] = 18446744073709551615u;
  WriteManifest(j);
  const CommandResult stamp = RunVoBench("validate " + Quoted(plain_));
  EXPECT_EQ(stamp.exit_code, 1) << stamp.output;
  EXPECT_THAT(stamp.output, HasSubstr("t_ns[2] is not an integer of int64 nanoseconds"));
  j = good;
  j["sequences"][0]["tags"] = {{{"key", 5}, {"value", "x"}}};
  WriteManifest(j);
  const CommandResult tag = RunVoBench("datasets info " + Quoted(plain_));
  EXPECT_EQ(tag.exit_code, 1) << tag.output;
  EXPECT_THAT(tag.output, HasSubstr("manifest.json: sequences[0].tags: no key of the expected type"));
  j = good;
  j["sequences"][0]["tags"] = {{{"key", "weather"}, {"value", "x"}, {"source", 7}}};
  WriteManifest(j);
  const CommandResult source = RunVoBench("datasets info " + Quoted(plain_));
  EXPECT_EQ(source.exit_code, 1) << source.output;
  EXPECT_THAT(source.output, HasSubstr("manifest.json: "));
  EXPECT_THAT(source.output, Not(HasSubstr("internal error")));
  fs::remove(plain_ / "manifest.json");
  ASSERT_EQ(::mkfifo((plain_ / "manifest.json").c_str(), 0600), 0);
  for (const std::string& command : {"datasets info " + Quoted(plain_), "validate " + Quoted(plain_)}) {
    const CommandResult r = RunWithSetup("true", command, "timeout 60");
    EXPECT_EQ(r.exit_code, 1) << command << ": " << r.output;  // 124: blocked on the FIFO
  }
  const CommandResult named = RunWithSetup("true", "datasets info " + Quoted(plain_) + " --kind plain", "timeout 60");
  EXPECT_EQ(named.exit_code, 1) << named.output;
  EXPECT_THAT(named.output, HasSubstr("manifest.json: is a FIFO (named pipe)"));
}

// ---------------------------------------------------------------------------
// GTA captures: positions, jumps, truncated images, containment, control
// characters in strings.

class GtaBadInput : public ::testing::Test {
 protected:
  // One clip of 12 frames at 10 Hz, 32x16 JPEGs, driving 1 m a frame along y.
  void SetUp() override {
    root_ = testing::MakeTempDir("bad_gta");
    GtaDataset dataset;
    dataset.manifest.name = "bad";
    GtaClip clip;
    clip.clip_id = "c0";
    clip.width = 32;
    clip.height = 16;
    clip.game_weather = "CLEAR";
    clip.game_clock_start = "12:00:00";
    clip.tags.location = "downtown";
    for (int i = 0; i < 12; ++i) {
      GtaFrame f;
      f.index = i;
      f.t_ns = i * 100'000'000LL;
      f.image = GtaDefaultImagePath(i);
      f.position_m = {0.0, static_cast<double>(i), 1.5};
      f.vehicle_speed_mps = 10.0;
      f.vehicle_state = "driving";
      clip.frames.push_back(f);
    }
    dataset.clips.push_back(clip);
    WriteGtaDataset(root_, dataset);
    const cv::Mat image(16, 32, CV_8UC3, cv::Scalar(90, 120, 150));
    for (int i = 0; i < 12; ++i) cv::imwrite((Clip() / GtaDefaultImagePath(i)).string(), image);
    db_ = testing::MakeTempDir("bad_gta_db") / "r.db";
  }
  fs::path Clip() const { return root_ / "clips" / "c0"; }
  // frames.csv with row `frame` (0-based) transformed by `edit`.
  void EditFrameRow(int frame, const std::function<std::string(const std::string&)>& edit) {
    std::istringstream in(ReadFileText(Clip() / "frames.csv"));
    std::string out, line;
    for (int row = -1; std::getline(in, line); ++row) out += (row == frame ? edit(line) : line) + "\n";
    WriteFileText(Clip() / "frames.csv", out);
  }
  CommandResult Run(const std::string& extra = "") {
    return RunVoBench("run --dataset " + Quoted(root_) + " --method oracle --db " + Quoted(db_) + " " + extra);
  }
  fs::path root_, db_;
};

// Column 4 of a frames.csv row (cam_x_m) replaced.
std::string WithCamX(const std::string& row, const std::string& x) {
  std::vector<std::string> fields;
  std::stringstream s(row);
  for (std::string f; std::getline(s, f, ',');) fields.push_back(f);
  fields.at(4) = x;
  std::string out;
  for (std::size_t i = 0; i < fields.size(); ++i) out += (i ? "," : "") + fields[i];
  return out;
}

TEST_F(GtaBadInput, A1e308CameraPositionIsAnErrorNotAnInfAte) {
  EditFrameRow(4, [](const std::string& row) { return WithCamX(row, "1e308"); });
  const CommandResult v = RunVoBench("validate " + Quoted(root_));
  EXPECT_EQ(v.exit_code, 1) << v.output;
  EXPECT_THAT(v.output, HasSubstr("frames.csv:6: cam_x_m: found 1e+308; expected a finite number with |value| <= 1e+09"));
  const CommandResult r = Run();
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("0 scored, 1 failed"));
  EXPECT_THAT(r.output, HasSubstr("cam_x_m: found 1e+308"));
  EXPECT_THAT(r.output, Not(HasSubstr("inf")));
  ResultsStore store(db_);
  const SequenceRecord stored = store.Sequences(store.Runs().at(0).id).at(0);
  EXPECT_EQ(stored.status, SequenceStatus::kFailed);
  EXPECT_FALSE(stored.scores.ate.has_value());
}

TEST_F(GtaBadInput, ACameraJumpIsRefusedByRunAsByValidate) {
  EditFrameRow(6, [](const std::string& row) { return WithCamX(row, "500"); });
  const CommandResult v = RunVoBench("validate " + Quoted(root_));
  EXPECT_EQ(v.exit_code, 1) << v.output;
  EXPECT_THAT(v.output, HasSubstr("teleport or camera switch"));
  const CommandResult r = Run();
  EXPECT_THAT(r.output, HasSubstr("0 scored, 1 failed"));
  EXPECT_THAT(r.output, HasSubstr("validate: "));
  EXPECT_THAT(r.output, HasSubstr("teleport or camera switch"));
  const CommandResult forced = Run("--no-validate");
  EXPECT_THAT(forced.output, HasSubstr("1 scored, 0 failed"));
}

TEST_F(GtaBadInput, ATruncatedFirstJpegIsCaughtByValidate) {
  const fs::path first = Clip() / GtaDefaultImagePath(0);
  const std::string bytes = ReadFileText(first);
  WriteFileText(first, bytes.substr(0, bytes.size() * 2 / 3));
  const CommandResult v = RunVoBench("validate " + Quoted(root_));
  EXPECT_EQ(v.exit_code, 1) << v.output;
  // Where the cut falls (headers or compressed data) decides the words
  // after "ends"; either way the end-of-image marker is missing.
  EXPECT_THAT(v.output, HasSubstr("image is truncated (truncated JPEG: the file ends"));
  EXPECT_THAT(v.output, HasSubstr("before the end-of-image marker"));
  const CommandResult r = Run();
  EXPECT_THAT(r.output, HasSubstr("0 scored, 1 failed"));
  EXPECT_THAT(r.output, HasSubstr("truncated JPEG"));
}

TEST_F(GtaBadInput, AnImageSymlinkedToEtcPasswdIsNeverOpened) {
  const fs::path image = Clip() / GtaDefaultImagePath(2);
  fs::remove(image);
  fs::create_symlink("/etc/passwd", image);
  const CommandResult v = RunVoBench("validate " + Quoted(root_));
  EXPECT_EQ(v.exit_code, 1) << v.output;
  EXPECT_THAT(v.output, HasSubstr("resolves to /etc/passwd, outside the dataset root"));
  EXPECT_THAT(v.output, Not(HasSubstr("image header unreadable")));
}

TEST_F(GtaBadInput, ControlCharactersFromTheDatasetAreEscapedEverywhere) {
  // An escape sequence that would retitle the terminal, and a BEL.
  const std::string hostile = "down\x1b]0;owned\x07town";
  GtaClip clip = ReadGtaClip(Clip());
  clip.tags.location = hostile;
  WriteGtaClip(Clip(), clip);
  const CommandResult info = RunVoBench("datasets info " + Quoted(root_));
  EXPECT_EQ(info.exit_code, 0) << info.output;
  EXPECT_FALSE(HasRawControl(info.output)) << info.output;
  EXPECT_THAT(info.output, HasSubstr("down\\x1b]0;owned\\x07town"));
  const CommandResult json = RunVoBench("datasets info " + Quoted(root_) + " --format json");
  EXPECT_FALSE(HasRawControl(json.output));
  // A value outside the vocabulary is an error that quotes it.
  clip.tags.lighting = hostile;
  WriteGtaClip(Clip(), clip);
  const CommandResult v = RunVoBench("validate " + Quoted(root_));
  EXPECT_EQ(v.exit_code, 1);
  EXPECT_FALSE(HasRawControl(v.output)) << v.output;
  EXPECT_THAT(v.output, HasSubstr("tags.lighting 'down\\x1b]0;owned\\x07town'"));
  const CommandResult r = Run("--no-validate");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(HasRawControl(r.output)) << r.output;
  for (const char* format : {"md", "html", "tex", "csv", "json"}) {
    const fs::path out = db_.parent_path() / (std::string("report.") + format);
    const CommandResult report =
        RunVoBench("report --db " + Quoted(db_) + " --by location --format " + format + " --out " + Quoted(out));
    EXPECT_EQ(report.exit_code, 0) << format << ": " << report.output;
    const std::string text = ReadFileText(out);
    EXPECT_FALSE(HasRawControl(text)) << format;
    EXPECT_THAT(text, HasSubstr("owned")) << format;
  }
  const CommandResult terminal = RunVoBench("report --db " + Quoted(db_) + " --by location");
  EXPECT_FALSE(HasRawControl(terminal.output));
}

TEST_F(GtaBadInput, AByteOrderMarkInFramesCsvAndClipJson) {
  for (const char* file : {"frames.csv", "clip.json"}) {
    const fs::path path = Clip() / file;
    const std::string text = ReadFileText(path);
    WriteFileText(path, "\xEF\xBB\xBF" + text);
    const CommandResult v = RunVoBench("validate " + Quoted(root_));
    EXPECT_EQ(v.exit_code, 0) << file << ": " << v.output;
    WriteFileText(path, text);
  }
}

TEST_F(GtaBadInput, TagRefusesAFifoFrameBoundsJobsAndWritesItsReportWhole) {
  const std::string cache = " --tag-cache " + Quoted(testing::MakeTempDir("bad_gta_tags"));
  const CommandResult jobs = RunVoBench("tag " + Quoted(root_) + " --jobs 100000" + cache);
  EXPECT_EQ(jobs.exit_code, 1) << jobs.output;
  EXPECT_THAT(jobs.output, HasSubstr("--jobs 100000: expected 1.."));
  // A FIFO where frame 3 should be: that frame is named, nothing waits for it.
  const fs::path frame = Clip() / GtaDefaultImagePath(3);
  fs::remove(frame);
  ASSERT_EQ(::mkfifo(frame.c_str(), 0600), 0);
  const CommandResult r = RunWithSetup("true", "tag " + Quoted(root_) + cache, "timeout 60");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr(frame.string() + ": is a FIFO (named pipe)"));
  // --out on a full disk: the system's reason, and no partial report.
  fs::remove(frame);
  cv::imwrite(frame.string(), cv::Mat(16, 32, CV_8UC3, cv::Scalar(90, 120, 150)));
  const fs::path out_dir = testing::MakeTempDir("bad_gta_tag_out");
  const CommandResult full =
      RunWithSetup(kDiskFull, "tag " + Quoted(root_) + " --no-cache --format json --out " + Quoted(out_dir / "t.json"));
  EXPECT_EQ(full.exit_code, 1) << full.output;
  EXPECT_THAT(full.output, HasSubstr("File too large"));
  EXPECT_THAT(FilesIn(out_dir), ::testing::IsEmpty());
}

TEST_F(GtaBadInput, SynthCountsAreBounded) {
  const fs::path out = testing::MakeTempDir("bad_synth") / "sample";
  for (const std::string& option : {std::string("--clips -1"), std::string("--frames -5"), std::string("--jobs -1"),
                                    std::string("--jobs 100000")}) {
    const CommandResult r = RunVoBench("synth --out " + Quoted(out) + " " + option);
    EXPECT_EQ(r.exit_code, 1) << option << ": " << r.output;
    EXPECT_THAT(r.output, HasSubstr(option + ": expected "));
    EXPECT_FALSE(fs::exists(out));
  }
  const CommandResult huge = RunVoBench("synth --out " + Quoted(out) + " --clips 10000 --frames 1000000");
  EXPECT_EQ(huge.exit_code, 1);
  EXPECT_THAT(huge.output, HasSubstr("expected at most 10000000 frames in all"));
}

TEST_F(GtaBadInput, AFailedSynthLeavesNoHalfRenderedSample) {
  const fs::path out = testing::MakeTempDir("bad_synth_full") / "sample";
  const CommandResult r = RunWithSetup(kDiskFull, "synth --out " + Quoted(out) +
                                                      " --clips 1 --frames 3 --size 64x48 --conditions day");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("File too large"));
  EXPECT_THAT(FilesIn(out.parent_path()), ::testing::IsEmpty());
}

// ---------------------------------------------------------------------------
// nuScenes: a table edited in place with the same size and mtime, images
// symlinked out of the root or replaced by a FIFO.

class NuScenesBadInput : public ::testing::Test {
 protected:
  // The minimal table set (scene-0001 "Night, after rain", three CAM_FRONT
  // frames) with its three images.
  void SetUp() override {
    root_ = testing::MakeTempDir("bad_nuscenes");
    for (const auto& [name, content] : testing::MinimalNuScenesTables()) WriteFileText(root_ / "v1.0-mini" / name, content);
    const cv::Mat image(900, 1600, CV_8UC3, cv::Scalar(90, 120, 150));
    for (const char* file : {"samples/CAM_FRONT/a.jpg", "sweeps/CAM_FRONT/b.jpg", "sweeps/CAM_FRONT/c.jpg"}) {
      fs::create_directories((root_ / file).parent_path());
      cv::imwrite((root_ / file).string(), image);
    }
    db_ = testing::MakeTempDir("bad_nuscenes_db") / "r.db";
  }
  fs::path root_, db_;
};

TEST_F(NuScenesBadInput, ATableEditedInPlaceWithTheSameSizeAndMtimeIsNotServedFromTheStaleIndex) {
  // The index in a folder of this test (by default it goes to the user's cache).
  const fs::path cache = testing::MakeTempDir("bad_nuscenes_cache");
  const std::string info = "datasets info " + Quoted(root_) + " --loader-option cache_dir=" + Quoted(cache);
  const CommandResult first = RunVoBench(info);
  ASSERT_EQ(first.exit_code, 0) << first.output;
  EXPECT_THAT(first.output, HasSubstr("time_of_day=night"));
  ASSERT_THAT(FilesIn(cache), ::testing::SizeIs(1)) << "the index was written";
  // As a sync tool or a restore would: same bytes count, the old mtime put back.
  const fs::path scene = root_ / "v1.0-mini" / "scene.json";
  const auto mtime = fs::last_write_time(scene);
  std::string text = ReadFileText(scene);
  const std::size_t at = text.find("Night, after rain");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 17, "Day,   sunny road");
  WriteFileText(scene, text);
  fs::last_write_time(scene, mtime);
  const CommandResult second = RunVoBench(info);
  EXPECT_EQ(second.exit_code, 0) << second.output;
  EXPECT_THAT(second.output, HasSubstr("time_of_day=day"));
  EXPECT_THAT(second.output, Not(HasSubstr("night")));
}

TEST_F(NuScenesBadInput, AnImageSymlinkedOutOfTheRootOrAFifoIsRefusedNotReadNorWaitedFor) {
  const fs::path image = root_ / "sweeps" / "CAM_FRONT" / "b.jpg";
  fs::remove(image);
  fs::create_symlink("/etc/passwd", image);
  const CommandResult v = RunVoBench("validate " + Quoted(root_) + " --decode-all");
  EXPECT_EQ(v.exit_code, 1) << v.output;
  EXPECT_THAT(v.output, HasSubstr("sample_data.json: table sample_data"));
  EXPECT_THAT(v.output, HasSubstr("field 'filename': path 'sweeps/CAM_FRONT/b.jpg' resolves to /etc/passwd, outside "
                                  "the dataset root"));
  const CommandResult r = RunVoBench("run --dataset " + Quoted(root_) + " --method classical --db " + Quoted(db_));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("0 scored, 1 failed"));
  EXPECT_THAT(r.output, HasSubstr("resolves to /etc/passwd, outside the dataset root"));
  // A FIFO where the image should be: refused at once (timeout turns a hang into 124).
  fs::remove(image);
  ASSERT_EQ(::mkfifo(image.c_str(), 0600), 0);
  const CommandResult fifo = RunWithSetup("true", "validate " + Quoted(root_) + " --decode-all", "timeout 60");
  EXPECT_EQ(fifo.exit_code, 1) << fifo.output;
  EXPECT_THAT(fifo.output, HasSubstr(image.string() + ": is a FIFO (named pipe); expected an image file"));
  const CommandResult forced = RunWithSetup(
      "true", "run --dataset " + Quoted(root_) + " --method classical --no-validate --db " + Quoted(db_), "timeout 60");
  EXPECT_EQ(forced.exit_code, 0) << forced.output;
  EXPECT_THAT(forced.output, HasSubstr("0 scored, 1 failed"));
  EXPECT_THAT(forced.output, HasSubstr("is a FIFO (named pipe)"));
}

TEST_F(NuScenesBadInput, ControlCharactersInASceneNameAreEscapedOnTheTerminalAndInReports) {
  // JSON's \u001b and \u0007 decode to raw ESC and BEL: a title-setting sequence.
  const fs::path scene = root_ / "v1.0-mini" / "scene.json";
  std::string text = ReadFileText(scene);
  const std::size_t at = text.find("scene-0001");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 10, "scene-\\u001b]0;owned\\u0007");
  WriteFileText(scene, text);
  // validate names a sequence only in its issues (this one has none).
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"datasets info " + Quoted(root_), "scene-\\x1b]0;owned\\x07"},
      {"datasets info " + Quoted(root_) + " --format json", "scene-\\u001b]0;owned\\u0007"},
      {"validate " + Quoted(root_), ""},
      {"run --dataset " + Quoted(root_) + " --method oracle --db " + Quoted(db_), "scene-\\x1b]0;owned\\x07"}};
  for (const auto& [command, escaped] : cases) {
    const CommandResult r = RunVoBench(command);
    EXPECT_FALSE(HasRawControl(r.output)) << command << ": " << r.output;
    if (!escaped.empty()) {
      EXPECT_THAT(r.output, HasSubstr(escaped)) << command;
    }
  }
  for (const char* format : {"md", "html", "tex", "csv", "json"}) {
    const CommandResult report = RunVoBench("report --db " + Quoted(db_) + " --sequences --format " + format);
    EXPECT_EQ(report.exit_code, 0) << format << ": " << report.output;
    EXPECT_FALSE(HasRawControl(report.output)) << format;
  }
}

// ---------------------------------------------------------------------------
// Argoverse 2: an 8 GB Feather file (sparse: no disk used) is refused by its
// footer, before anything is read for its body, under a memory limit.

TEST(Argoverse2BadInput, AnEightGigabyteFeatherIsRefusedByItsFooterNamingTheFile) {
  const fs::path root = testing::MakeTempDir("bad_av2");
  const std::string log = "00000000-0000-0000-0000-000000000000";
  const fs::path dir = root / "val" / log;
  fs::create_directories(dir / "calibration");
  fs::create_directories(dir / "map");
  fs::create_directories(dir / "sensors" / "cameras" / "ring_front_center");
  WriteFileText(dir / "map" / ("log_map_archive_" + log + "____PIT_city_31785.json"), "{}");
  WriteFileText(dir / "sensors" / "cameras" / "ring_front_center" / "315969904249927217.jpg", "");
  const fs::path big = dir / "calibration" / "intrinsics.feather";
  {
    std::ofstream out(big, std::ios::binary);
    out << "ARROW1";
  }
  fs::resize_file(big, std::uintmax_t{8} << 30);
  // ASan reserves terabytes of address space: the memory limit only where it
  // does not stop the process from starting.
#if defined(__SANITIZE_ADDRESS__)
  const std::string limit = "true";
#else
  const std::string limit = "ulimit -v 2000000";
#endif
  const CommandResult r = RunWithSetup(limit, "datasets info " + Quoted(root) + " --kind argoverse2");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr(big.string() + ": truncated Arrow IPC file (8589934592 bytes)"));
  EXPECT_THAT(r.output, Not(HasSubstr("bad_alloc")));
}

}  // namespace
}  // namespace vo
