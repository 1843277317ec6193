#include "quadmc/study/study.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <thread>

#include "quadmc/random/stream.hpp"

namespace quadmc::study {
namespace {

using nlohmann::json;

std::vector<Issue> issues_of(const json& j, const ParseOptions& o = {}) {
  try {
    (void)parse_study(j, o);
  } catch (const ValidationError& e) {
    return e.issues;
  }
  return {};
}

bool mentions(const std::vector<Issue>& issues, const std::string& pointer,
              const std::string& text = "") {
  for (const auto& i : issues)
    if (i.pointer == pointer && i.message.find(text) != std::string::npos) return true;
  return false;
}

TEST(Study, MinimalStudyTakesTheDefaults) {
  const Study s = parse_study(json{{"name", "m"}});
  EXPECT_EQ(s.sample_count(), 1u);
  ASSERT_EQ(s.variants.size(), 1u);
  EXPECT_EQ(s.variants[0].name, "simplified");
  EXPECT_EQ(s.reference_variant, 0u);
  EXPECT_EQ(s.run_count(), 1u);
  EXPECT_EQ(config::to_json(s.base), config::to_json(FlightConfig{}));
  EXPECT_EQ(s.outputs.trajectory_decimation, 10);
  EXPECT_EQ(s.outputs.run_time_limit_s, 60.0);
  EXPECT_EQ(config::to_json(config_for_sample(s, 0)), config::to_json(FlightConfig{}));
  EXPECT_THROW((void)sample_values(s, 1), std::out_of_range);
}

// Grid: Cartesian product, first listed parameter slowest; every grid point gets every design
// row: sample = grid_index * rows + row.
TEST(Study, SampleIndexOrderIsGridMajorFirstParameterSlowest) {
  const Study s = parse_study(json{
      {"name", "order"},
      {"seed", 5},
      {"parameters",
       {{{"pointer", "/wind/gusts/1/peak"}, {"grid", {1.0, 2.0, 3.0}}},
        {{"pointer", "/vehicle/mass"}, {"uniform", {{"lower", 0.9}, {"upper", 1.1}}}},
        {{"pointer", "/wind/direction"}, {"grid", {{"start", 0.0}, {"stop", 1.0}, {"count", 2}}}}}},
      {"sampling", {{"samples", 4}}}});
  EXPECT_EQ(s.grid_points(), 6u);
  EXPECT_EQ(s.design_rows(), 4u);
  ASSERT_EQ(s.sample_count(), 24u);
  EXPECT_EQ(s.parameters[0].name, "wind.gusts.1.peak");
  for (std::uint64_t k = 0; k < 24; ++k) {
    const auto v = sample_values(s, k);
    const std::uint64_t g = k / 4;
    EXPECT_EQ(v[0], 1.0 + static_cast<double>(g / 2)) << k;
    EXPECT_EQ(v[2], static_cast<double>(g % 2)) << k;
    // The random design: one uniform per random parameter from the sample's own stream.
    random::Stream st(5, k, random::Purpose::parameters);
    EXPECT_EQ(v[1], 0.9 + (1.1 - 0.9) * st.uniform_open()) << k;
    const auto cfg = config_for_sample(s, k);
    EXPECT_EQ(cfg.wind.gusts[1].peak, v[0]);
    EXPECT_EQ(cfg.vehicle.mass, v[1]);
    EXPECT_EQ(cfg.wind.direction, v[2]);
    EXPECT_EQ(cfg.wind.gusts[0].peak, FlightConfig{}.wind.gusts[0].peak);
  }
}

TEST(Study, SampleValuesArePureAndIndependentOfCallOrder) {
  const json j{{"name", "pure"},
               {"seed", 11},
               {"parameters",
                {{{"pointer", "/vehicle/inertia/Izz"},
                  {"normal", {{"mean", 0.142}, {"sd", 0.01}, {"lower", 0.1}}}},
                 {{"pointer", "/wind/direction"}, {"uniform", {{"lower", -3.0}, {"upper", 3.0}}}}}},
               {"sampling", {{"design", "lhs"}, {"samples", 50}}}};
  const Study a = parse_study(j), b = parse_study(j);
  std::vector<std::vector<double>> forward, backward(50);
  for (std::uint64_t k = 0; k < 50; ++k) forward.push_back(sample_values(a, k));
  for (std::uint64_t k = 50; k-- > 0;) backward[k] = sample_values(b, k);
  EXPECT_EQ(forward, backward);
  json j2 = j;
  j2["seed"] = 12;
  const Study other_seed = parse_study(j2);
  EXPECT_NE(sample_values(other_seed, 0), forward[0]);
}

// Samples computed by several threads in interleaved order equal the serial ones bit for bit
// (the design state is shared read-only; each sample builds its own streams).
TEST(Study, SampleValuesAreIdenticalSerialAndThreaded) {
  for (const char* design : {"random", "lhs", "sobol", "saltelli", "morris"}) {
    const Study s = parse_study(json{
        {"name", "threads"},
        {"seed", 3},
        {"parameters",
         {{{"pointer", "/wind/gusts/1/peak"}, {"uniform", {{"lower", 1.0}, {"upper", 5.0}}}},
          {{"pointer", "/vehicle/mass"}, {"normal", {{"mean", 1.0}, {"sd", 0.1}, {"lower", 0.5}}}},
          {{"pointer", "/wind/direction"}, {"grid", {0.0, 1.0}}}}},
        {"sampling", {{"design", design}, {"samples", 64}}}});
    const std::uint64_t n = s.sample_count();
    std::vector<std::vector<double>> serial(n), threaded(n);
    for (std::uint64_t k = 0; k < n; ++k) serial[k] = sample_values(s, k);
    std::vector<std::thread> pool;
    for (unsigned t = 0; t < 4; ++t)
      pool.emplace_back([&, t] {
        for (std::uint64_t k = n - 1 - t; k < n; k -= std::min<std::uint64_t>(4, k + 1))
          threaded[k] = sample_values(s, k);
      });
    for (auto& th : pool) th.join();
    EXPECT_EQ(threaded, serial) << design;
  }
}

TEST(Study, CanonicalFormRoundTrips) {
  const json j{
      {"$schema", "../schemas/study.schema.json"},
      {"name", "rt"},
      {"seed", 18446744073709551615ull},
      {"base", {{"wind", {{"direction", 0.5}}}}},
      {"parameters",
       {{{"name", "peak"},
         {"pointer", "/wind/gusts/1/peak"},
         {"grid", {{"start", 1.0}, {"stop", 2.0}, {"count", 3}}}},
        {{"pointer", "/vehicle/mass"},
         {"normal", {{"mean", 1.0}, {"sd", 0.05}, {"lower", 0.8}, {"upper", 1.2}}}},
        {{"pointer", "/motor/model"},
         {"choice", {{"values", {"bldc", "ideal"}}, {"weights", {3, 1}}}}},
        {{"pointer", "/vehicle/rotor_inertia"}, {"lognormal", {{"mu", -9.5}, {"sigma", 0.1}}}}}},
      {"sampling", {{"design", "sobol"}, {"samples", 8}}},
      {"factors", {{"full_factorial", {"gyro", "drag"}}, {"reference", "gyro"}}},
      {"outputs", {{"trajectory_samples", {3, 0}}}}};
  const Study s = parse_study(j);
  const Study r = parse_study(json::parse(s.canonical.dump()));
  EXPECT_EQ(r.canonical, s.canonical);
  EXPECT_EQ(r.canonical.dump(), s.canonical.dump());
  EXPECT_FALSE(s.canonical.contains("$schema"));
  EXPECT_EQ(r.seed, s.seed);
  EXPECT_EQ(r.reference_variant, 1u);
  ASSERT_EQ(r.sample_count(), s.sample_count());
  for (std::uint64_t k = 0; k < s.sample_count(); ++k) {
    EXPECT_EQ(sample_values(r, k), sample_values(s, k));
    EXPECT_EQ(config::to_json(config_for_sample(r, k)), config::to_json(config_for_sample(s, k)));
  }
  EXPECT_EQ(s.canonical["parameters"][0]["grid"], json({1.0, 1.5, 2.0}));
  EXPECT_EQ(s.canonical["base"]["wind"]["direction"], 0.5);
  EXPECT_EQ(s.canonical["outputs"]["trajectory_samples"], json({0, 3}));
}

TEST(Study, ChoicesOverStringsAndObjectsReportTheIndex) {
  const Study s =
      parse_study(json{{"name", "choice"},
                       {"parameters",
                        {{{"pointer", "/motor/model"}, {"grid", {"bldc", "ideal"}}},
                         {{"name", "inertia_layout"},
                          {"pointer", "/vehicle/inertia"},
                          {"grid",
                           {{{"Ixx", 0.081}, {"Iyy", 0.081}, {"Izz", 0.142}},
                            {{"Ixx", 0.081}, {"Iyy", 0.142}, {"Izz", 0.081}}}}},
                         {{"pointer", "/integrator/kind"},
                          {"choice", {{"values", {"rk4", "dopri5"}}, {"weights", {0, 1}}}}}}}});
  ASSERT_EQ(s.sample_count(), 4u);
  EXPECT_EQ(sample_values(s, 3), (std::vector<double>{1, 1, 1}));
  const auto c = config_for_sample(s, 3);
  EXPECT_EQ(c.motor.model, MotorModel::ideal);
  EXPECT_EQ(c.vehicle.inertia.Iyy, 0.142);
  EXPECT_EQ(c.vehicle.inertia.Izz, 0.081);
  EXPECT_EQ(c.integrator.kind, IntegratorKind::dopri5);  // weight 0 on rk4
  EXPECT_EQ(config_for_sample(s, 0).vehicle.inertia.Izz, 0.142);
  // A numeric choice reports the chosen value itself.
  const Study n = parse_study(json::parse(R"({"name": "n", "sampling": {"samples": 20},
      "parameters": [{"pointer": "/wind/direction", "choice": {"values": [1.5, -0.5]}}]})"));
  std::set<double> seen;
  for (std::uint64_t k = 0; k < 20; ++k) {
    const double v = sample_values(n, k)[0];
    seen.insert(v);
    EXPECT_EQ(config_for_sample(n, k).wind.direction, v);
  }
  EXPECT_EQ(seen, (std::set<double>{-0.5, 1.5}));
}

TEST(Study, EveryErrorIsReportedAtOnceWithItsPointer) {
  const auto issues = issues_of(
      json{{"nme", "x"},
           {"seed", -1},
           {"base", {{"vehicle", {{"mass", 0.0}}}}},
           {"parameters",
            {{{"pointer", "/vehicle/inertia/Ixy"}, {"uniform", {{"lower", 0.0}, {"upper", 1.0}}}},
             {{"pointer", "/wind/direction"}, {"uniform", {{"lower", 2.0}, {"upper", 1.0}}}},
             {{"pointer", "/wind/max_speed"}, {"normal", {{"mean", 5.0}, {"sd", -1.0}}}},
             {{"pointer", "/motor/model"}, {"uniform", {{"lower", 0.0}, {"upper", 1.0}}}},
             {{"pointer", "/wind/profile_exponent"}, {"grid", json::array()}},
             {{"pointer", "/wind/initial_speed"},
              {"choice", {{"values", {1.0, 2.0}}, {"weights", {0, 0}}}}}}},
           {"sampling", {{"design", "halton"}, {"samples", 0}}},
           {"factors", {{"full_factorial", {"gyro", "frition"}}}},
           {"outputs", {{"trajectory_decimation", 0}}}});
  EXPECT_TRUE(mentions(issues, "/nme", "did you mean \"name\""));
  EXPECT_TRUE(mentions(issues, "/name", "missing"));
  EXPECT_TRUE(mentions(issues, "/seed", "unsigned"));
  EXPECT_TRUE(mentions(issues, "/base/vehicle/mass", "> 0"));
  EXPECT_TRUE(mentions(issues, "/parameters/0/pointer", "did you mean \"/vehicle/inertia/Ixx\""));
  EXPECT_TRUE(mentions(issues, "/parameters/1/uniform/upper", "upper > lower"));
  EXPECT_TRUE(mentions(issues, "/parameters/2/normal/sd", "sd >= 0"));
  EXPECT_TRUE(mentions(issues, "/parameters/3/pointer", "numeric parameter"));
  EXPECT_TRUE(mentions(issues, "/parameters/4/grid", "non-empty"));
  EXPECT_TRUE(mentions(issues, "/parameters/5/choice/weights", "sum > 0"));
  EXPECT_TRUE(mentions(issues, "/sampling/design", "\"sobol\""));
  EXPECT_TRUE(mentions(issues, "/sampling/samples", ">= 1"));
  EXPECT_TRUE(mentions(issues, "/factors/full_factorial/1", "did you mean \"friction\"") ||
              mentions(issues, "/factors/full_factorial/1", "factor name"));
  EXPECT_TRUE(mentions(issues, "/outputs/trajectory_decimation", ">= 1"));
  EXPECT_GE(issues.size(), 14u);
}

TEST(Study, ParametersMustKeepTheConfigPhysical) {
  // An untruncated normal reaches negative mass; truncation or a lognormal fixes it.
  auto issues = issues_of(json{
      {"name", "p"},
      {"parameters", {{{"pointer", "/vehicle/mass"}, {"normal", {{"mean", 1.0}, {"sd", 0.5}}}}}}});
  EXPECT_TRUE(mentions(issues, "/parameters/0/normal", "/vehicle/mass"));
  EXPECT_TRUE(issues_of(json{{"name", "p"},
                             {"parameters",
                              {{{"pointer", "/vehicle/mass"},
                                {"normal", {{"mean", 1.0}, {"sd", 0.05}, {"lower", 0.2}}}}}}})
                  .empty());
  // ... but not one that practically reaches masses the rotors cannot lift: the 1 - 1e-9
  // quantile of normal(1, 0.5) is 4 kg, above the 1.85 kg the paper's rotors hover at 12 V.
  EXPECT_TRUE(
      mentions(issues_of(json{{"name", "p"},
                              {"parameters",
                               {{{"pointer", "/vehicle/mass"},
                                 {"normal", {{"mean", 1.0}, {"sd", 0.5}, {"lower", 0.2}}}}}}}),
               "/parameters/0/normal", "cannot hover"));
  // A grid value that breaks dt <= control period names the offending grid entry.
  issues = issues_of(
      json{{"name", "p"},
           {"parameters", {{{"pointer", "/integrator/dt"}, {"grid", {0.001, 0.002, 0.02}}}}}});
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_EQ(issues[0].pointer, "/parameters/0/grid/2");
  // Overlapping targets and duplicate names.
  issues = issues_of(json::parse(R"({"name": "p", "parameters": [
      {"name": "a", "pointer": "/vehicle/inertia", "grid": [{}]},
      {"name": "a", "pointer": "/vehicle/inertia/Izz", "grid": [0.1]}]})"));
  EXPECT_TRUE(mentions(issues, "/parameters/1/pointer", "overlaps"));
  EXPECT_TRUE(mentions(issues, "/parameters/1/name", "again"));
  // Grid values must have the target's type.
  issues = issues_of(json::parse(
      R"({"name": "p", "parameters": [{"pointer": "/motor/model", "grid": ["bldc", 3]}]})"));
  EXPECT_TRUE(mentions(issues, "/parameters/0/grid/1", "a string"));
}

TEST(Study, ScrambleIsOnlyForSobolDesignsAndAppearsInTheCanonicalFormWhenOn) {
  const json j =
      json::parse(R"({"name": "s", "sampling": {"design": "sobol", "samples": 4, "scramble": true},
      "parameters": [{"pointer": "/wind/direction", "uniform": {"lower": 0, "upper": 1}}]})");
  const Study s = parse_study(j);
  EXPECT_EQ(s.canonical["sampling"]["scramble"], true);
  EXPECT_EQ(parse_study(s.canonical).canonical, s.canonical);
  EXPECT_NE(sample_values(s, 0)[0], 0.5);  // unscrambled row 0 would be the point 0.5
  json plain = j;
  plain["sampling"].erase("scramble");
  EXPECT_FALSE(parse_study(plain).canonical["sampling"].contains("scramble"));
  EXPECT_EQ(sample_values(parse_study(plain), 0)[0], 0.5);
  json lhs = j;
  lhs["sampling"]["design"] = "lhs";
  const auto issues = issues_of(lhs);
  EXPECT_TRUE(mentions(issues, "/sampling/scramble", "only with sobol or saltelli"));
}

TEST(Study, LargeStudiesNeedAnExplicitFlag) {
  const json j{{"name", "big"},
               {"sampling", {{"samples", 30000}}},
               {"factors", {{"full_factorial", {"gyro", "drag"}}}}};
  const auto issues = issues_of(j);
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_EQ(issues[0].pointer, "/sampling/samples");
  EXPECT_NE(issues[0].message.find("120000 runs"), std::string::npos);
  EXPECT_EQ(parse_study(j, {100000, true}).run_count(), 120000u);
  json allowed = j;
  allowed["sampling"]["allow_large"] = true;
  EXPECT_EQ(parse_study(allowed).run_count(), 120000u);
  EXPECT_EQ(parse_study(j, {200000, false}).run_count(), 120000u);
  // Accepted by a flag: the canonical form says so, and rebuilds with default options.
  const Study flagged = parse_study(j, {100000, true});
  EXPECT_EQ(flagged.canonical["sampling"]["allow_large"], true);
  EXPECT_EQ(parse_study(flagged.canonical).run_count(), 120000u);
}

TEST(Study, OutputsAreValidatedAgainstTheSampleCount) {
  const auto issues = issues_of(json{
      {"name", "o"},
      {"sampling", {{"samples", 3}}},
      {"outputs",
       {{"trajectory_samples", {0, 3}}, {"metrics", {"rms", "rms"}}, {"run_time_limit_s", 0}}}});
  EXPECT_TRUE(mentions(issues, "/outputs/trajectory_samples/1", "below the sample count 3"));
  EXPECT_TRUE(mentions(issues, "/outputs/metrics/1", "once"));
  EXPECT_TRUE(mentions(issues, "/outputs/run_time_limit_s", "> 0"));
}

TEST(Study, MalformedJsonReportsLineAndColumn) {
  try {
    (void)parse_json_text("{\n  \"name\": \"x\",\n  \"seed\": 1,,\n}");
    FAIL();
  } catch (const ValidationError& e) {
    ASSERT_EQ(e.issues.size(), 1u);
    EXPECT_NE(e.issues[0].message.find("line 3, column 13"), std::string::npos)
        << e.issues[0].message;
  }
  const auto path = std::filesystem::temp_directory_path() / "quadmc_study_test_bad.json";
  std::ofstream(path) << "{\"name\": \"x\" \"seed\": 1}";
  EXPECT_THROW((void)load_study(path), ValidationError);
  std::filesystem::remove(path);
  EXPECT_THROW((void)load_study("/nonexistent/study.json"), ValidationError);
}

}  // namespace
}  // namespace quadmc::study
