#include "quadmc/study/parameter.hpp"

#include <gtest/gtest.h>

#include "quadmc/study/study.hpp"

namespace quadmc::study {
namespace {

using nlohmann::json;

ParameterSpec only(const json& spec) {
  return parse_study(json{{"name", "p"}, {"parameters", {spec}}}).parameters.at(0);
}

TEST(Parameter, ReportedValueIsTheNumberOrTheIndex) {
  const auto g = only(json::parse(R"({"pointer": "/wind/direction", "grid": [0.5, 1.5]})"));
  EXPECT_FALSE(g.reports_index());
  EXPECT_EQ(g.json_value(1.5), json(1.5));
  const auto s = only(json::parse(R"({"pointer": "/motor/model", "grid": ["ideal", "bldc"]})"));
  EXPECT_TRUE(s.reports_index());
  EXPECT_EQ(s.json_value(1), json("bldc"));
  const auto i =
      only(json::parse(R"({"pointer": "/wind/direction", "integer": {"lower": -1, "upper": 1}})"));
  EXPECT_TRUE(i.json_value(1.0).is_number_integer());
}

TEST(Parameter, DescribeNamesTheDistributionAndItsParameters) {
  EXPECT_EQ(
      only(json::parse(
               R"({"pointer": "/vehicle/mass", "normal": {"mean": 1, "sd": 0.1, "lower": 0.5}})"))
          .describe(),
      "vehicle.mass (/vehicle/mass): normal(mean 1.0, sd 0.1) truncated to [0.5, inf] by "
      "inversion");
  EXPECT_EQ(
      only(
          json::parse(
              R"({"name": "g", "pointer": "/wind/gusts/1/peak", "grid": {"start": 1, "stop": 2, "count": 3}})"))
          .describe(),
      "g (/wind/gusts/1/peak): grid of 3 [1.0, 1.5, 2.0]");
  EXPECT_NE(
      only(json::parse(R"({"pointer": "/motor/model", "choice": {"values": ["bldc", "ideal"]}})"))
          .describe()
          .find("reported as the index"),
      std::string::npos);
  EXPECT_NE(
      only(json::parse(R"({"pointer": "/wind/direction", "lognormal": {"mu": 0, "sigma": 1}})"))
          .describe()
          .find("median 1.0"),
      std::string::npos);
}

TEST(Parameter, CanonicalFormIsExplicitAndReadsBack) {
  for (
      const char* text :
      {R"({"pointer": "/wind/direction", "uniform": {"lower": -1, "upper": 1}})",
       R"({"pointer": "/vehicle/mass", "normal": {"mean": 1, "sd": 0.1, "upper": 1.5, "lower": 0.5}})",
       R"({"pointer": "/wind/direction", "choice": {"values": [1, 2, 3]}})",
       R"({"pointer": "/wind/direction", "integer": {"lower": 0, "upper": 3}})",
       R"({"pointer": "/wind/direction", "grid": {"start": 0, "stop": 1, "count": 1}})"}) {
    const auto p = only(json::parse(text));
    const json c = p.to_json();
    EXPECT_EQ(c["pointer"], json(p.pointer));
    EXPECT_EQ(c.size(), 3u);  // name, pointer, one distribution
    EXPECT_EQ(only(c).to_json(), c) << text;
  }
  // Defaults made explicit: equal choice weights, a one-point grid at start.
  EXPECT_EQ(only(json::parse(R"({"pointer": "/wind/direction", "choice": {"values": [1, 2]}})"))
                .to_json()["choice"]["weights"],
            json({1.0, 1.0}));
  EXPECT_EQ(
      only(json::parse(
               R"({"pointer": "/wind/direction", "grid": {"start": 0.25, "stop": 1, "count": 1}})"))
          .to_json()["grid"],
      json({0.25}));
}

}  // namespace
}  // namespace quadmc::study
