// Reading a study file: every failure is a ValidationError (file-level pointer "") that says what
// is wrong and where, never a bare library exception.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "quadmc/study/study.hpp"

namespace quadmc::study {
namespace {

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ValidationError& e) {
    return e.issues.size() == 1 ? e.issues[0].pointer + "|" + e.issues[0].message : e.what();
  } catch (const std::exception& e) {
    return std::string("bare exception: ") + e.what();
  }
  return "no error";
}

TEST(StudyLoad, ADirectoryIsNotAStudyFile) {
  const auto dir = std::filesystem::temp_directory_path();
  EXPECT_EQ(message_of([&] { (void)load_study(dir); }),
            "|is a directory, expected a study file (JSON), e.g. studies/smoke.json");
}

TEST(StudyLoad, AMissingFileSaysSo) {
  EXPECT_NE(message_of([] { (void)load_study("/nonexistent/study.json"); }).find("cannot be read"),
            std::string::npos);
}

// 1e400 overflows a double: nlohmann throws out_of_range.406 without a position; we give the line
// and column of the literal.
TEST(StudyLoad, ANumberOutsideTheDoubleRangeGivesItsLineAndColumn) {
  const std::string m =
      message_of([] { (void)parse_json_text("{\"name\": \"x\",\n  \"seed\": 1e400}"); });
  EXPECT_EQ(m,
            "|malformed JSON at line 2, column 11: number 1e400 is outside the range of a "
            "double (about 1.8e308); expected a finite number");
  // The literal inside a longer one is not taken for it.
  const std::string n = message_of([] { (void)parse_json_text("[11e400, 1e400]"); });
  EXPECT_NE(n.find("line 1, column 2: number 11e400"), std::string::npos) << n;
}

TEST(StudyLoad, MalformedJsonGivesItsLineAndColumn) {
  const std::string m = message_of([] { (void)parse_json_text("{\n  \"name\": }"); });
  EXPECT_EQ(m.rfind("|malformed JSON at line 2, column 11", 0), 0u) << m;
}

}  // namespace
}  // namespace quadmc::study
