#include <fstream>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "reports/escaping.h"
#include "reports/report.h"
#include "tests/reports/demo_store.h"
#include "tests/support/fixtures.h"

namespace vo::reports {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

const std::string kEvilMethod = "<script>alert(1)</script> A&B 50% my_vo | x, \"q\"\nline2";
const std::string kEvilSequence = "seq_<b>1</b>,\"2\"|%&";
const std::string kEvilReason = "crash: <img onerror=x> 100% & \"quoted\", a|b\nsecond line";

TEST(Escaping, EachFormatNeutralisesItsSpecialCharacters) {
  EXPECT_EQ(EscapeHtml("<a href=\"x\">&'"), "&lt;a href=&quot;x&quot;&gt;&amp;&#39;");
  EXPECT_EQ(EscapeLatex("50% a_b & #1 $x$ {y} ~ ^ \\"),
            "50\\% a\\_b \\& \\#1 \\$x\\$ \\{y\\} \\textasciitilde{} \\textasciicircum{} \\textbackslash{}");
  EXPECT_EQ(EscapeLatex("a\nb"), "a b");
  EXPECT_EQ(EscapeMarkdown("a|b_c*d\ne<f>"), "a\\|b\\_c\\*d<br>e&lt;f&gt;");
  EXPECT_EQ(EscapeCsv("plain"), "plain");
  EXPECT_EQ(EscapeCsv("a,b"), "\"a,b\"");
  EXPECT_EQ(EscapeCsv("say \"hi\""), "\"say \"\"hi\"\"\"");
  EXPECT_EQ(EscapeCsv("two\nlines"), "\"two\nlines\"");
  EXPECT_EQ(FormatFull(0.1), "0.1");
  EXPECT_EQ(std::stod(FormatFull(1.0 / 3.0)), 1.0 / 3.0);
  EXPECT_EQ(FormatFixed(104.845, 2), "104.84");  // printf rounding of the binary value
}

// RFC 4648 section 10's test vectors, and bytes above 0x7f.
TEST(Escaping, Base64IsRfc4648) {
  const std::pair<const char*, const char*> vectors[] = {{"", ""},         {"f", "Zg=="},         {"fo", "Zm8="},
                                                         {"foo", "Zm9v"}, {"foob", "Zm9vYg=="}, {"fooba", "Zm9vYmE="},
                                                         {"foobar", "Zm9vYmFy"}};
  for (const auto& [plain, encoded] : vectors) EXPECT_EQ(EncodeBase64(std::string_view(plain)), encoded) << plain;
  EXPECT_EQ(EncodeBase64(std::vector<std::uint8_t>{0xff, 0xd8, 0xff, 0xd9}), "/9j/2Q==");
}

class EvilNames : public ::testing::Test {
 protected:
  void SetUp() override {
    db_ = testing::MakeTempDir("report_evil") / "evil.db";
    ResultsStore store(db_);
    const std::int64_t run = store.BeginRun(testing::DemoRun(kEvilMethod, "data_set&<x>", "none"));
    const Trajectory gt = RandomDrive(1200, 3);
    testing::StoreScored(store, run, kEvilSequence, gt, NoisyEstimate(gt, 4), Alignment::kNone,
                         {{"weather", "rain & <fog>"}});
    SequenceRecord failed;
    failed.run_id = run;
    failed.sequence_id = "bad|seq,2";
    failed.status = SequenceStatus::kFailed;
    failed.reason = kEvilReason;
    store.RecordSequence(failed, {}, {}, {});
    store.FinishRun(run, "finished");
  }
  std::string Render(Format format) {
    ResultsStore store(db_);
    ReportOptions options;
    options.sequences = true;
    options.by_tags = {"weather"};
    return reports::Render(BuildReport(store, options, format == Format::kHtml), format);
  }
  fs::path db_;
};

TEST_F(EvilNames, HtmlHasNoLiveMarkupFromData) {
  const std::string html = Render(Format::kHtml);
  EXPECT_THAT(html, Not(HasSubstr("<script>alert")));
  EXPECT_THAT(html, Not(HasSubstr("<img onerror")));
  EXPECT_THAT(html, Not(HasSubstr("<b>1</b>")));
  EXPECT_THAT(html, HasSubstr("&lt;script&gt;alert(1)&lt;/script&gt; A&amp;B 50% my_vo | x, &quot;q&quot;"));
  EXPECT_THAT(html, HasSubstr("crash: &lt;img onerror=x&gt; 100% &amp; &quot;quoted&quot;"));
  EXPECT_THAT(html, HasSubstr("rain &amp; &lt;fog&gt;"));
  // Exactly one <script> element: ours.
  std::size_t scripts = 0;
  for (std::size_t p = html.find("<script"); p != std::string::npos; p = html.find("<script", p + 1)) ++scripts;
  EXPECT_EQ(scripts, 1u);
}

TEST_F(EvilNames, MarkdownCellsStayInTheirColumns) {
  const std::string md = Render(Format::kMarkdown);
  EXPECT_THAT(md, Not(HasSubstr("<script>")));
  EXPECT_THAT(md, HasSubstr("&lt;script&gt;alert(1)&lt;/script&gt; A&amp;B 50% my\\_vo \\| x, \"q\"<br>line2"));
  EXPECT_THAT(md, HasSubstr("crash: &lt;img onerror=x&gt; 100% &amp; \"quoted\", a\\|b<br>second line"));
  // Every table line has as many unescaped pipes as its header.
  std::size_t pos = 0;
  std::size_t expected = 0;
  while (pos < md.size()) {
    const std::size_t end = md.find('\n', pos);
    const std::string line = md.substr(pos, end - pos);
    pos = end == std::string::npos ? md.size() : end + 1;
    if (line.empty() || line[0] != '|') {
      expected = 0;
      continue;
    }
    std::size_t pipes = 0;
    for (std::size_t i = 0; i < line.size(); ++i) {
      if (line[i] == '\\') ++i;
      else if (line[i] == '|') ++pipes;
    }
    if (expected == 0) expected = pipes;
    EXPECT_EQ(pipes, expected) << line;
  }
}

TEST_F(EvilNames, LatexEscapesSpecialCharacters) {
  const std::string tex = Render(Format::kLatex);
  EXPECT_THAT(tex, HasSubstr("\\textless{}script\\textgreater{}alert(1)\\textless{}/script\\textgreater{} A\\&B 50\\% "
                             "my\\_vo \\textbar{} x, \\textquotedbl{}q\\textquotedbl{} line2"));
  EXPECT_THAT(tex, HasSubstr("seq\\_\\textless{}b\\textgreater{}1"));
  EXPECT_THAT(tex, HasSubstr("crash: \\textless{}img onerror=x\\textgreater{} 100\\% \\&"));
  // Provenance goes below each fragment as comment lines, which LaTeX does not
  // typeset, so names stay raw there; a name's newline must not end the comment.
  std::istringstream lines(tex);
  for (std::string line; std::getline(lines, line);) {
    if (line.starts_with("% ")) continue;
    EXPECT_THAT(line, Not(HasSubstr(" 50% "))) << "an unescaped % outside a comment line";
    EXPECT_THAT(line, Not(HasSubstr("my_vo"))) << "a raw name outside a comment line";
  }
}

TEST_F(EvilNames, CsvQuotesFieldsAndJsonKeepsStringsExact) {
  const std::string csv = Render(Format::kCsv);
  EXPECT_THAT(csv, HasSubstr(",\"<script>alert(1)</script> A&B 50% my_vo | x, \"\"q\"\"\nline2\","));
  EXPECT_THAT(csv, HasSubstr(",\"bad|seq,2\","));
  EXPECT_THAT(csv, HasSubstr("\"crash: <img onerror=x> 100% & \"\"quoted\"\", a|b\nsecond line\""));
  const nlohmann::json j = nlohmann::json::parse(Render(Format::kJson));
  EXPECT_EQ(j["leaderboard"][0]["method"], kEvilMethod);
  bool reason = false;
  for (const auto& s : j["sequences"]) reason = reason || s["reason"] == kEvilReason;
  EXPECT_TRUE(reason);
}

}  // namespace
}  // namespace vo::reports
