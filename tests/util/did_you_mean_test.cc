#include "util/did_you_mean.h"

#include <gtest/gtest.h>

namespace vo {
namespace {

TEST(EditDistance, CountsInsertionsDeletionsSubstitutionsAndTranspositions) {
  EXPECT_EQ(EditDistance("classical", "classical"), 0u);
  EXPECT_EQ(EditDistance("clasical", "classical"), 1u);  // insertion
  EXPECT_EQ(EditDistance("synth_day_0", "synth_day_00"), 1u);
  EXPECT_EQ(EditDistance("sim3", "smi3"), 1u);           // adjacent transposition
  EXPECT_EQ(EditDistance("kitten", "sitting"), 3u);
  EXPECT_EQ(EditDistance("", "abc"), 3u);
  EXPECT_EQ(EditDistance("Sim3", "sim3"), 0u);           // case folds
  EXPECT_EQ(EditDistance("per_frame_scale", "per-frame-scale"), 0u);
}

TEST(ClosestNames, SuggestsTyposAndPrefixesClosestFirst) {
  const std::vector<std::string> options = {"--align", "--align-frames", "--align-origin", "--protocol"};
  EXPECT_EQ(ClosestNames("--alignment", options), (std::vector<std::string>{"--align"}));
  EXPECT_EQ(ClosestNames("--protocl", options), (std::vector<std::string>{"--protocol"}));
  const std::vector<std::string> methods = {"oracle", "classical", "xvo", "zerovo", "tartanvo"};
  EXPECT_EQ(ClosestNames("clasical", methods), (std::vector<std::string>{"classical"}));
  EXPECT_EQ(ClosestNames("zervo", methods), (std::vector<std::string>{"zerovo"}));
  EXPECT_TRUE(ClosestNames("qqqqqq", methods).empty());
  EXPECT_TRUE(ClosestNames("", methods).empty());
  // No more than asked for.
  EXPECT_EQ(ClosestNames("a", {"b", "c", "d", "e"}, 2).size(), 2u);
}

TEST(DidYouMean, Wording) {
  EXPECT_EQ(DidYouMean("clasical", {"oracle", "classical"}), "did you mean 'classical'?");
  EXPECT_EQ(DidYouMean("--alignment", {"--align"}, false), "did you mean --align?");
  EXPECT_EQ(DidYouMean("ab", {"ac", "ad"}), "did you mean 'ac' or 'ad'?");
  EXPECT_EQ(DidYouMean("zzzzzz", {"oracle"}), "");
  EXPECT_EQ(JoinAlternatives({"a", "b", "c"}), "a, b or c");
  EXPECT_EQ(JoinAlternatives({"a", "b"}, "and"), "a and b");
  EXPECT_EQ(UnknownNameMessage("metric", "ATX", {"ate", "t_err"}),
            "unknown metric 'ATX'; expected ate or t_err; did you mean 'ate'?");
}

}  // namespace
}  // namespace vo
