#include "quadmc/config/json.hpp"

#include <gtest/gtest.h>

#include <functional>

#include "field_count.hpp"

namespace quadmc::config {
namespace {

using nlohmann::json;

std::vector<Issue> issues_of(const json& j) {
  std::vector<Issue> issues;
  const auto cfg = read_flight_config(j, issues);
  if (issues.empty()) check(cfg, issues);
  return issues;
}

bool mentions(const std::vector<Issue>& issues, const std::string& pointer,
              const std::string& text = "") {
  for (const auto& i : issues)
    if (i.pointer == pointer && i.message.find(text) != std::string::npos) return true;
  return false;
}

// Every struct of params.hpp has exactly as many JSON keys as C++ members: a field added to
// params.hpp but not to the serializer's field lists fails here.
TEST(ConfigJson, EveryFieldOfEveryStructIsSerialized) {
  const json j = to_json(FlightConfig{});
  using test::field_count;
  EXPECT_EQ(j.size(), field_count<FlightConfig>());
  EXPECT_EQ(j["vehicle"].size(), field_count<Vehicle>());
  EXPECT_EQ(j["vehicle"]["inertia"].size(), field_count<Inertia>());
  EXPECT_EQ(j["motor"].size(), field_count<Motor>());
  EXPECT_EQ(j["wind"].size(), field_count<Wind>());
  EXPECT_EQ(j["wind"]["gusts"][0].size(), field_count<GustStep>());
  EXPECT_EQ(j["wind"]["turbulence"].size(), field_count<Turbulence>());
  EXPECT_EQ(j["controller"].size(), field_count<Controller>());
  EXPECT_EQ(j["controller"]["yaw"].size(), field_count<PDD2Gains>());
  EXPECT_EQ(j["scenario"].size(), field_count<Scenario>());
  EXPECT_EQ(j["scenario"]["velocity"][0].size(), field_count<AxisCommand>());
  EXPECT_EQ(j["scenario"]["velocity"][0]["sines"][0].size(), field_count<Sinusoid>());
  EXPECT_EQ(j["integrator"].size(), field_count<Integrator>());
  EXPECT_EQ(j["metrics"].size(), field_count<MetricWindows>());
  EXPECT_EQ(to_json(Factors{}).size(), field_count<Factors>());
  EXPECT_EQ(to_json(Factors{}).size(), kFactorNames.size());
}

// Visit every leaf of a JSON document with its pointer.
void leaves(json& j, const std::string& ptr,
            const std::function<void(json&, const std::string&)>& f) {
  if (j.is_object()) {
    for (auto& [k, v] : j.items()) leaves(v, ptr + "/" + k, f);
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i) leaves(j[i], ptr + "/" + std::to_string(i), f);
  } else {
    f(j, ptr);
  }
}

// Change every numeric leaf and every boolean, read back, write again: nothing is dropped or
// read into the wrong field (each leaf gets a distinct value).
TEST(ConfigJson, EveryLeafIsReadBackIntoItsOwnField) {
  json j = to_json(FlightConfig{});
  int n = 0;
  leaves(j, "", [&](json& v, const std::string&) {
    if (v.is_number())
      v = 1000.0 + (++n) * 0.5;  // positive and distinct
    else if (v.is_boolean())
      v = !v.get<bool>();
  });
  j["integrator"]["dt"] = 1e-3;  // keep the step compatible with the control rate
  j["controller"]["rate_hz"] = 100.0;
  std::vector<Issue> issues;
  const FlightConfig cfg = read_flight_config(j, issues);
  EXPECT_TRUE(issues.empty()) << format_issues(issues);
  EXPECT_EQ(to_json(cfg), j);
  EXPECT_GT(n, 60);
}

TEST(ConfigJson, DefaultRoundTripIsExact) {
  const json j = to_json(FlightConfig{});
  EXPECT_EQ(to_json(from_json(j)), j);
  EXPECT_EQ(to_json(from_json(json::parse(j.dump()))), j);  // through text: doubles round-trip
  EXPECT_EQ(to_json(from_json(json::object())), j);         // empty = defaults
  EXPECT_EQ(j["motor"]["model"], "bldc");
  EXPECT_EQ(j["integrator"]["kind"], "rk4");
}

TEST(ConfigJson, PartialOverridesKeepTheRestOfTheBase) {
  FlightConfig base;
  base.vehicle.mass = 2.0;
  const auto cfg = from_json(
      json{{"vehicle", {{"inertia", {{"Izz", 0.2}}}}}, {"motor", {{"model", "ideal"}}}}, base);
  EXPECT_EQ(cfg.vehicle.mass, 2.0);
  EXPECT_EQ(cfg.vehicle.inertia.Izz, 0.2);
  EXPECT_EQ(cfg.vehicle.inertia.Ixx, Inertia{}.Ixx);
  EXPECT_EQ(cfg.motor.model, MotorModel::ideal);
  // A list replaces the base list; omitted element fields take the element's defaults.
  const auto g = from_json(json{{"wind", {{"gusts", {{{"peak", 3.0}}}}}}});
  ASSERT_EQ(g.wind.gusts.size(), 1u);
  EXPECT_EQ(g.wind.gusts[0].peak, 3.0);
  EXPECT_EQ(g.wind.gusts[0].duration, GustStep{}.duration);
}

TEST(ConfigJson, UnknownKeysAreErrorsWithTheClosestValidKey) {
  const auto issues = issues_of(json{{"vehicle", {{"mas", 1.0}, {"inertia", {{"Izx", 1.0}}}}},
                                     {"integrater", json::object()}});
  EXPECT_EQ(issues.size(), 3u);
  EXPECT_TRUE(mentions(issues, "/vehicle/mas", "did you mean \"mass\""));
  EXPECT_TRUE(mentions(issues, "/vehicle/inertia/Izx", "\"Izx\""));
  EXPECT_TRUE(mentions(issues, "/integrater", "did you mean \"integrator\""));
}

TEST(ConfigJson, WrongTypesNameTheValueAndWhatWasExpected) {
  const auto issues = issues_of(json{{"vehicle", {{"mass", "heavy"}, {"drag_coeff", {1, 2}}}},
                                     {"motor", {{"model", "brushed"}}},
                                     {"wind", {{"turbulence", {{"enabled", 1}}}}}});
  EXPECT_EQ(issues.size(), 4u) << format_issues(issues);
  EXPECT_TRUE(mentions(issues, "/vehicle/mass", "found \"heavy\" (a string), expected a number"));
  EXPECT_TRUE(mentions(issues, "/vehicle/drag_coeff", "expected an array of 3 values"));
  EXPECT_TRUE(mentions(issues, "/motor/model", "one of \"bldc\", \"ideal\""));
  EXPECT_TRUE(mentions(issues, "/wind/turbulence/enabled", "true or false"));
}

TEST(ConfigJson, PhysicalRangesAreChecked) {
  auto issues = issues_of(
      json{{"vehicle", {{"mass", -1.0}, {"arm_length", 0.0}, {"inertia", {{"Iyy", 0.0}}}}},
           {"integrator", {{"dt", 0.0}}}});
  EXPECT_TRUE(mentions(issues, "/vehicle/mass", "found -1.0, expected a finite number > 0"));
  EXPECT_TRUE(mentions(issues, "/vehicle/arm_length", "> 0"));
  EXPECT_TRUE(mentions(issues, "/vehicle/inertia/Iyy", "> 0"));
  EXPECT_TRUE(mentions(issues, "/integrator/dt", "> 0"));
  // Step longer than the 10 ms control period.
  issues = issues_of(json{{"integrator", {{"dt", 0.02}}}});
  EXPECT_TRUE(mentions(issues, "/integrator/dt", "no longer than the control period"));
  // Period not an integer multiple of the step.
  issues = issues_of(json{{"integrator", {{"dt", 0.003}}}});
  EXPECT_TRUE(mentions(issues, "/integrator/dt", "integer multiple"));
  // Accepted: 2.5 ms step at 100 Hz (4 steps per period) and 1 ms at 250 Hz.
  EXPECT_TRUE(issues_of(json{{"integrator", {{"dt", 0.0025}}}}).empty());
  EXPECT_TRUE(issues_of(json{{"integrator", {{"dt", 0.001}}}, {"controller", {{"rate_hz", 250.0}}}})
                  .empty());
}

TEST(ConfigJson, GustStepsMustBeInTimeOrderWithNonNegativeSpeeds) {
  const json gusts = json::array({json{{"start", 5.0}, {"peak", 1.0}, {"duration", 1.0}},
                                  json{{"start", 2.0}, {"peak", -1.0}, {"duration", 1.0}}});
  const auto issues = issues_of(json{{"wind", {{"gusts", gusts}, {"initial_speed", -0.5}}}});
  EXPECT_TRUE(mentions(issues, "/wind/gusts/1/start", "no earlier than the previous step's 5.0"));
  EXPECT_TRUE(mentions(issues, "/wind/gusts/1/peak", ">= 0"));
  EXPECT_TRUE(mentions(issues, "/wind/initial_speed", ">= 0"));
  EXPECT_FALSE(mentions(issues, "/wind/gusts/0/start"));
}

TEST(ConfigJson, FromJsonThrowsWithEveryIssue) {
  try {
    (void)from_json(json{{"vehicle", {{"mass", "x"}, {"arm_lenght", 1}}}});
    FAIL() << "expected ValidationError";
  } catch (const ValidationError& e) {
    EXPECT_EQ(e.issues.size(), 2u);
    EXPECT_NE(std::string(e.what()).find("/vehicle/mass: "), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("/vehicle/arm_lenght: "), std::string::npos);
  }
}

TEST(ConfigJson, FactorsRoundTripAndRejectUnknownToggles) {
  Factors f;
  f.drag = true;
  f.rotor_inertia = true;
  EXPECT_EQ(factors_from_json(to_json(f)), f);
  std::vector<Issue> issues;
  (void)read_factors(json{{"gyros", true}}, issues, "/factors/variants/x");
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_EQ(issues[0].pointer, "/factors/variants/x/gyros");
  EXPECT_NE(issues[0].message.find("did you mean \"gyro\""), std::string::npos);
}

TEST(ConfigJson, HelpersEscapeAndSuggest) {
  EXPECT_EQ(escape_pointer_token("a/b~c"), "a~1b~0c");
  EXPECT_EQ(closest_key("centripetel", {"gyro", "centripetal", "drag"}), "centripetal");
  EXPECT_EQ(closest_key("x", {}), "");
}

}  // namespace
}  // namespace quadmc::config
