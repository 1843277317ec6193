// issues.cpp: how validation issues are printed, JSON pointer escapes, the nearest valid key and
// the brief form of a value in a message.
#include <gtest/gtest.h>

#include "quadmc/config/json.hpp"

namespace quadmc::config {
namespace {

TEST(Issues, FormattedOnePerLineWithTheirPointer) {
  const std::vector<Issue> issues{{"/vehicle/mass", "found -1"}, {"", "not an object"}};
  EXPECT_EQ(format_issues(issues), "/vehicle/mass: found -1\n(root): not an object");
  EXPECT_EQ(format_issues({}), "");
  const ValidationError e(issues);
  EXPECT_STREQ(e.what(), "/vehicle/mass: found -1\n(root): not an object");
  ASSERT_EQ(e.issues.size(), 2u);
  EXPECT_EQ(e.issues[1].message, "not an object");
}

TEST(Issues, PointerTokensEscapeTildeThenSlash) {
  // RFC 6901: ~ is ~0 and / is ~1.
  EXPECT_EQ(escape_pointer_token("a/b~c"), "a~1b~0c");
  EXPECT_EQ(escape_pointer_token("~1"), "~01");
  EXPECT_EQ(escape_pointer_token("//"), "~1~1");
  EXPECT_EQ(escape_pointer_token("plain"), "plain");
}

TEST(Issues, TheClosestKeyIsTheLeastEditDistanceFirstOnTies) {
  const std::vector<std::string> keys{"mass", "arm_length", "inertia", "gravity"};
  EXPECT_EQ(closest_key("mas", keys), "mass");               // one insertion
  EXPECT_EQ(closest_key("masss", keys), "mass");             // one deletion
  EXPECT_EQ(closest_key("arm_lenght", keys), "arm_length");  // two substitutions
  EXPECT_EQ(closest_key("inertial", keys), "inertia");
  EXPECT_EQ(closest_key("gravityx", {"gravity", "gravityxyz"}), "gravity");  // 1 vs 2 insertions
  EXPECT_EQ(closest_key("ab", {"xb", "ax"}), "xb");            // a tie: the first listed
  EXPECT_EQ(closest_key("abc", {"abcdef", "xyz"}), "abcdef");  // 3 insertions, 3 substitutions
  EXPECT_EQ(closest_key("x", {}), "");
}

TEST(Issues, BriefValuesAreCutAtSixtyCharacters) {
  EXPECT_EQ(brief(nlohmann::json(1.5)), "1.5");
  EXPECT_EQ(brief(nlohmann::json("abc")), "\"abc\"");
  const std::string long_text(100, 'x');
  const std::string b = brief(nlohmann::json(long_text));
  EXPECT_EQ(b.size(), 60u);
  EXPECT_EQ(b.substr(0, 4), "\"xxx");
  EXPECT_EQ(b.substr(57), "...");
  EXPECT_EQ(brief(nlohmann::json(std::string(58, 'y'))).size(), 60u);  // 60 with quotes: whole
}

}  // namespace
}  // namespace quadmc::config
