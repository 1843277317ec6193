// Text a study file may hold that JSON allows but a double does not (found by the fuzz target,
// tests/fuzz/regressions/number-overflow-406): a ValidationError with the position, never
// nlohmann's bare out_of_range.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "quadmc/study/study.hpp"

namespace quadmc::study {
namespace {

std::string message_of(const std::string& text) {
  try {
    (void)parse_json_text(text);
  } catch (const ValidationError& e) {
    return e.what();
  }
  return "";
}

TEST(JsonText, NumberBeyondADoubleIsAValidationErrorWithItsPosition) {
  const std::string m = message_of("{\n  \"name\": \"x\",\n  \"seed\": 1e400\n}");
  EXPECT_NE(m.find("at line 3, column 11"), std::string::npos) << m;
  EXPECT_NE(m.find("outside the range of a double"), std::string::npos) << m;
  EXPECT_NE(m.find("1e400"), std::string::npos) << m;
}

TEST(JsonText, TheFuzzersOverflowInputIsAValidationError) {
  std::ifstream in(std::string(QUADMC_SOURCE_DIR) + "/tests/fuzz/regressions/number-overflow-406",
                   std::ios::binary);
  ASSERT_TRUE(in);
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_NE(message_of(ss.str()).find("outside the range of a double"), std::string::npos);
}

}  // namespace
}  // namespace quadmc::study
