// The ground module's rules, each on its own: input files (containment,
// regular files only, bounded sizes, BOM), output files (atomic, nothing
// left on failure), terminal escaping and the finite-number rule.

#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/support/fixtures.h"
#include "util/finite_number.h"
#include "util/input_error.h"
#include "util/input_file.h"
#include "util/output_file.h"
#include "util/terminal_text.h"

namespace vo {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::IsEmpty;

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

std::string Read(const fs::path& p) { return testing::ReadFileText(p); }

std::vector<std::string> Names(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  return names;
}

TEST(TerminalText, ControlCharactersBecomeVisibleAndUtf8Stays) {
  EXPECT_EQ(EscapeControlCharacters("plain scene-0001"), "plain scene-0001");
  EXPECT_EQ(EscapeControlCharacters("M\xC3\xBCnchen \xE6\x9D\xB1\xE4\xBA\xAC"), "M\xC3\xBCnchen \xE6\x9D\xB1\xE4\xBA\xAC");
  EXPECT_EQ(EscapeControlCharacters("a\x1b[31mb\x07"), "a\\x1b[31mb\\x07");
  EXPECT_EQ(EscapeControlCharacters("tab\tline\nend\r"), "tab\\x09line\\x0aend\\x0d");
  EXPECT_EQ(EscapeControlCharacters("tab\tline\nend\r", /*keep_newlines=*/true), "tab\tline\nend\r");
  EXPECT_EQ(EscapeControlCharacters("del\x7f"), "del\\x7f");
  // U+009B (CSI as a C1 control) and invalid UTF-8 (a lone continuation byte, a cut sequence).
  EXPECT_EQ(EscapeControlCharacters("c1\xC2\x9B" "2J"), "c1\\u009b2J");
  EXPECT_EQ(EscapeControlCharacters("bad\x80x\xE6\x9D"), "bad\\x80x\\xe6\\x9d");
  EXPECT_EQ(EscapeControlCharacters(std::string("nul\0x", 5)), "nul\\x00x");
  EXPECT_TRUE(IsCleanText("ok \xC3\xA9"));
  EXPECT_FALSE(IsCleanText("\x1b"));
}

TEST(FiniteNumber, TheRuleSaysWhatItFoundAndExpected) {
  EXPECT_TRUE(IsFiniteWithin(1e9, kMaxAbsPositionM));
  EXPECT_FALSE(IsFiniteWithin(1.0000001e9, kMaxAbsPositionM));
  EXPECT_FALSE(IsFiniteWithin(std::nan(""), 1.0));
  EXPECT_EQ(PositionViolation(12.5), "");
  EXPECT_EQ(PositionViolation(1e308),
            "found 1e+308; expected a finite number with |value| <= 1e+09 (m, the physical bound on positions)");
  EXPECT_EQ(PositionViolation(-HUGE_VAL), "found -inf; expected a finite number");
  EXPECT_EQ(NumberText(0.1), "0.1");
}

class InputFileTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::MakeTempDir("util_input"); }
  fs::path dir_;
};

TEST_F(InputFileTest, OnlyRegularFilesAreOpenedAndNothingBlocks) {
  const fs::path fifo = dir_ / "pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_EQ(ErrorOf([&] { ReadableFile::Open(fifo, "a trajectory file"); }),
            fifo.string() + ": is a FIFO (named pipe); expected a trajectory file");
  EXPECT_EQ(ErrorOf([&] { ReadableFile::Open(dir_); }), dir_.string() + ": is a directory; expected a regular file");
  EXPECT_THAT(ErrorOf([&] { ReadableFile::Open("/dev/null"); }), HasSubstr("is a character device"));
  EXPECT_THAT(ErrorOf([&] { ReadableFile::Open(dir_ / "missing"); }),
              HasSubstr("cannot open: No such file or directory; expected a regular file"));
  const fs::path file = dir_ / "f.txt";
  std::ofstream(file) << "0123456789";
  const ReadableFile opened = ReadableFile::Open(file);
  EXPECT_EQ(opened.size(), 10u);
  char buffer[4] = {};
  opened.ReadAt(6, buffer, 4);
  EXPECT_EQ(std::string(buffer, 4), "6789");
  EXPECT_THAT(ErrorOf([&] { opened.ReadAt(8, buffer, 4); }), HasSubstr("file ends at byte 10"));
  EXPECT_THAT(ErrorOf([&] { ReadWholeFile(file, 5, "a small file"); }),
              HasSubstr("10 bytes; expected a small file of at most 5 bytes"));
  EXPECT_EQ(ReadWholeFile(file, 10, "x"), "0123456789");
  EXPECT_EQ(WithoutUtf8Bom("\xEF\xBB\xBFP0: 1"), "P0: 1");
  EXPECT_EQ(WithoutUtf8Bom("\xEF\xBBP0"), "\xEF\xBBP0");
}

TEST_F(InputFileTest, PathsStayInsideTheRootAfterSymlinks) {
  const fs::path root = dir_ / "root";
  fs::create_directories(root / "images");
  std::ofstream(root / "images" / "a.png") << "x";
  std::ofstream(dir_ / "secret") << "y";
  fs::create_symlink(dir_ / "secret", root / "images" / "b.png");
  fs::create_symlink(root / "images" / "a.png", root / "images" / "c.png");  // inside: fine
  const fs::path canonical = fs::canonical(root);
  EXPECT_EQ(RequireInsideRoot(root, root / "images" / "a.png"), canonical / "images" / "a.png");
  EXPECT_EQ(RequireInsideRoot(root, root / "images" / "c.png"), canonical / "images" / "a.png");
  EXPECT_EQ(RequireInsideRoot(root, root / "images" / "missing.png"), canonical / "images" / "missing.png");
  EXPECT_THAT(ErrorOf([&] { RequireInsideRoot(root, root / "images" / "b.png"); }),
              HasSubstr("resolves to " + fs::canonical(dir_ / "secret").string() + ", outside the dataset root"));
  EXPECT_THAT(ErrorOf([&] { RequireInsideRoot(root, root / ".." / "secret"); }), HasSubstr("outside the dataset root"));
  EXPECT_THAT(ErrorOf([&] { ResolveInsideRoot(root, "../secret", "frames.csv:3: image"); }),
              HasSubstr("frames.csv:3: image: path '../secret' resolves to"));
  EXPECT_THAT(ErrorOf([&] { ResolveInsideRoot(root, "/etc/passwd", "t.json: filename"); }), HasSubstr("is absolute"));
  EXPECT_THAT(ErrorOf([&] { ResolveInsideRoot(root, "", "t.json: filename"); }), HasSubstr("empty path"));
}

class OutputFileTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::MakeTempDir("util_output"); }
  fs::path dir_;
};

TEST_F(OutputFileTest, WholeOrNothing) {
  const fs::path target = dir_ / "out.txt";
  WriteFileAtomically(target, "first");
  EXPECT_EQ(Read(target), "first");
  {
    AtomicFile abandoned(target);
    abandoned.Write("half");
  }  // no Commit: as after an exception
  EXPECT_EQ(Read(target), "first");
  EXPECT_EQ(Names(dir_), std::vector<std::string>{"out.txt"});
  EXPECT_THAT(ErrorOf([&] { AtomicFile to_dir(dir_); }), HasSubstr("is a directory; expected a file name to write"));
  EXPECT_THAT(ErrorOf([&] { WriteFileAtomically(dir_ / "no" / "such" / "x", "y"); }),
              HasSubstr("No such file or directory"));
}

TEST_F(OutputFileTest, WriteAtFillsAHeaderInAndLaterWritesAppend) {
  // The nuScenes index writes a placeholder header, the blocks, then the
  // header with the sizes it learnt.
  const fs::path target = dir_ / "index.bin";
  AtomicFile out(target);
  out.Write("0000");
  out.Write("body");
  out.WriteAt(0, "HEAD");
  out.Write("tail");
  out.Commit();
  EXPECT_EQ(Read(target), "HEADbodytail");
  const fs::path fifo = dir_ / "pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::thread reader([&] { Read(fifo); });
  {
    AtomicFile direct(fifo);
    EXPECT_THAT(ErrorOf([&] { direct.WriteAt(0, "x"); }), HasSubstr("a device or pipe cannot seek"));
  }
  reader.join();
}

TEST_F(OutputFileTest, ASymlinkIsFollowedAndTheFileKeepsItsPermissions) {
  const fs::path real = dir_ / "real.txt";
  WriteFileAtomically(real, "old");
  fs::permissions(real, fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
  const fs::path link = dir_ / "link.txt";
  fs::create_symlink("real.txt", link);
  WriteFileAtomically(link, "new");
  EXPECT_TRUE(fs::is_symlink(link)) << "the rename replaced the link instead of the file";
  EXPECT_EQ(Read(real), "new");
  EXPECT_EQ(fs::status(real).permissions(),
            fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
  // A dangling link, through a second link: the file appears where the last one points.
  fs::create_symlink("link2.txt", dir_ / "dangling.txt");
  fs::create_symlink("created.txt", dir_ / "link2.txt");
  WriteFileAtomically(dir_ / "dangling.txt", "made");
  EXPECT_TRUE(fs::is_symlink(dir_ / "dangling.txt"));
  EXPECT_EQ(Read(dir_ / "created.txt"), "made");
}

TEST_F(OutputFileTest, AFifoIsWrittenDirectlyAndStaysAFifo) {
  // A pipe (a shell's >(...), /dev/stdout) has nothing to stage beside it;
  // renaming onto it would put a regular file in its place.
  const fs::path fifo = dir_ / "pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::string received;
  std::thread reader([&] { received = Read(fifo); });
  WriteFileAtomically(fifo, "through the pipe");
  reader.join();
  EXPECT_EQ(received, "through the pipe");
  EXPECT_TRUE(fs::is_fifo(fifo));
  EXPECT_EQ(Names(dir_), std::vector<std::string>{"pipe"});
}

TEST_F(OutputFileTest, AFailedWriteSaysWhyAndLeavesNothing) {
  // Past the file size limit writes fail with EFBIG, as on a full disk.
  struct rlimit old {};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old), 0);
  const auto previous = std::signal(SIGXFSZ, SIG_IGN);
  struct rlimit small = old;
  small.rlim_cur = 1000;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  const fs::path target = dir_ / "big.txt";
  const std::string error = ErrorOf([&] { WriteFileAtomically(target, std::string(100000, 'x')); });
  ::setrlimit(RLIMIT_FSIZE, &old);
  std::signal(SIGXFSZ, previous);
  EXPECT_THAT(error, HasSubstr(target.string() + ": cannot write: File too large (nothing was written"));
  EXPECT_THAT(Names(dir_), IsEmpty());
}

TEST_F(OutputFileTest, AFolderAppearsWhenCommittedOnly) {
  const fs::path target = dir_ / "plain";
  {
    AtomicDirectory staging(target);
    std::ofstream(staging.path() / "manifest.json") << "{}";
    EXPECT_FALSE(fs::exists(target));
  }
  EXPECT_THAT(Names(dir_), IsEmpty());
  {
    AtomicDirectory staging(target);
    std::ofstream(staging.path() / "manifest.json") << "{}";
    staging.Commit();
  }
  EXPECT_EQ(Names(target), std::vector<std::string>{"manifest.json"});
  EXPECT_THAT(ErrorOf([&] { AtomicDirectory again(target); }), HasSubstr("exists and is not an empty folder"));
  // A symlink to an empty folder: the folder is replaced, the link stays.
  fs::create_directories(dir_ / "empty");
  fs::create_directory_symlink("empty", dir_ / "to_empty");
  {
    AtomicDirectory staging(dir_ / "to_empty");
    std::ofstream(staging.path() / "manifest.json") << "{}";
    staging.Commit();
  }
  EXPECT_TRUE(fs::is_symlink(dir_ / "to_empty"));
  EXPECT_TRUE(fs::is_regular_file(dir_ / "empty" / "manifest.json"));
}

}  // namespace
}  // namespace vo
