// The shipped studies (studies/*.json) and the bad files (tests/data/studies/) against the
// engine's validator; tests/scripts/test_schema.py checks the same files against the schema.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>

#include "quadmc/config/json.hpp"
#include "quadmc/study/study.hpp"

namespace quadmc::study {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const fs::path kRoot = QUADMC_SOURCE_DIR;

std::vector<fs::path> json_files(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".json" && e.path().filename() != "index.json")
      out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

TEST(StudyFiles, EveryShippedStudyIsValidAndRoundTrips) {
  const auto files = json_files(kRoot / "studies");
  ASSERT_GE(files.size(), 6u);
  for (const auto& f : files) {
    SCOPED_TRACE(f.string());
    Study s;
    ASSERT_NO_THROW(s = load_study(f)) << [&] {
      try {
        (void)load_study(f);
      } catch (const std::exception& e) {
        return std::string(e.what());
      }
      return std::string();
    }();
    EXPECT_EQ(s.name, f.stem().string());  // file name = study name
    const Study r = parse_study(json::parse(s.canonical.dump()));
    EXPECT_EQ(r.canonical.dump(), s.canonical.dump());
    EXPECT_EQ(r.run_count(), s.run_count());
  }
}

// How many values a grid parameter of the file takes (a list, or {start, stop, count}).
std::uint64_t grid_size(const json& grid) {
  return grid.is_array() ? grid.size() : grid["count"].get<std::uint64_t>();
}

// What the file says each study is: its sample count (the design's rows times every grid's
// values), its variants, and a value in every sample's config at each parameter's pointer that
// lies in the parameter's distribution.
TEST(StudyFiles, EveryShippedStudyIsWhatItsFileSays) {
  for (const auto& f : json_files(kRoot / "studies")) {
    SCOPED_TRACE(f.string());
    const json j = json::parse(std::ifstream(f));
    const Study s = load_study(f);
    std::uint64_t grid_points = 1, dispersed = 0;
    for (const auto& p : j["parameters"])
      if (p.contains("grid"))
        grid_points *= grid_size(p["grid"]);
      else
        ++dispersed;
    const auto& sampling = j["sampling"];
    // Saltelli: N (k + 2) rows; Morris: r trajectories of k + 1 points.
    const std::uint64_t rows =
        sampling["samples"].get<std::uint64_t>() * (sampling["design"] == "saltelli" ? dispersed + 2
                                                    : sampling["design"] == "morris" ? dispersed + 1
                                                                                     : 1);
    EXPECT_EQ(s.sample_count(), rows * grid_points);
    const json& factors = j["factors"];
    const std::size_t variants =
        factors.contains("full_factorial")  ? std::size_t{1} << factors["full_factorial"].size()
        : factors.contains("one_at_a_time") ? factors["one_at_a_time"].size() + 1
                                            : factors["variants"].size();
    EXPECT_EQ(s.variants.size(), variants);
    EXPECT_EQ(s.run_count(), s.sample_count() * variants);
    ASSERT_EQ(s.parameters.size(), j["parameters"].size());
    for (std::uint64_t k = 0; k < s.sample_count(); ++k) {
      const auto values = sample_values(s, k);
      const json cfg = config::to_json(config_for_sample(s, k));
      for (std::size_t i = 0; i < s.parameters.size(); ++i) {
        const json& p = j["parameters"][i];
        const json& at = cfg.at(json::json_pointer(p["pointer"].get<std::string>()));
        const double v = values[i];
        if (p.contains("choice")) {  // the value's index; the config holds the chosen value
          const json& options = p["choice"].is_array() ? p["choice"] : p["choice"]["values"];
          ASSERT_LT(v, static_cast<double>(options.size()));
          EXPECT_EQ(at, options[static_cast<std::size_t>(v)]) << p["name"] << " sample " << k;
          continue;
        }
        EXPECT_EQ(at.get<double>(), v) << p["name"] << " sample " << k;
        if (p.contains("grid") && p["grid"].is_array()) {
          const auto& g = p["grid"];
          EXPECT_NE(std::find(g.begin(), g.end(), json(v)), g.end()) << p["name"] << " " << v;
        } else if (p.contains("grid")) {
          EXPECT_GE(v, p["grid"]["start"].get<double>());
          EXPECT_LE(v, p["grid"]["stop"].get<double>());
        } else {
          const json& d = p.contains("uniform")  ? p["uniform"]
                          : p.contains("normal") ? p["normal"]
                                                 : p["lognormal"];
          const double lower = d.value("lower", p.contains("lognormal") ? 0.0 : -HUGE_VAL);
          EXPECT_GE(v, lower) << p["name"];
          EXPECT_LE(v, d.value("upper", HUGE_VAL)) << p["name"];
        }
      }
    }
  }
}

TEST(StudyFiles, ThePaperStudyIsTheTableOneCase) {
  const Study s = load_study(kRoot / "studies/paper-table1.json");
  EXPECT_EQ(s.sample_count(), 1u);
  ASSERT_EQ(s.variants.size(), 3u);
  // In the order written (variant ids 0, 1, 2), kept by the canonical form for reruns.
  EXPECT_EQ(s.variants[0].name, "simplified");
  EXPECT_EQ(s.variants[1].name, "no_friction");
  EXPECT_EQ(s.variants[2].name, "full");
  EXPECT_EQ(s.canonical["factors"]["order"], json({"simplified", "no_friction", "full"}));
  const Study again = parse_study(s.canonical);
  EXPECT_EQ(again.variants[2].name, "full");
  EXPECT_EQ(again.canonical.dump(), s.canonical.dump());
  EXPECT_EQ(s.reference_variant, 0u);
  EXPECT_EQ(s.variants[s.reference_variant].factors, Factors{});
  const Factors no_friction = s.variants[s.variant_index("no_friction")].factors;
  EXPECT_TRUE(no_friction.gyro && no_friction.centripetal && !no_friction.drag &&
              !no_friction.wind);
  const Factors full = s.variants[s.variant_index("full")].factors;
  EXPECT_TRUE(full.gyro && full.centripetal && full.drag && full.wind && !full.rotor_inertia);
  EXPECT_EQ(s.outputs.trajectory_samples, std::vector<std::uint64_t>{0});
  // The paper's defaults, with the paper's raw-difference PDD2 (docs/controller.md section 8).
  FlightConfig paper;
  paper.controller.derivative = DerivativeKind::raw;
  EXPECT_EQ(config::to_json(s.base), config::to_json(paper));
}

TEST(StudyFiles, InertiaSweepFliesBothLayoutsAtEveryRotorInertia) {
  const Study s = load_study(kRoot / "studies/inertia-sweep.json");
  std::set<std::pair<std::pair<double, double>, double>> seen;
  for (std::uint64_t k = 0; k < s.sample_count(); ++k) {
    const auto c = config_for_sample(s, k);
    EXPECT_EQ(c.vehicle.inertia.Ixx, 0.081);
    seen.insert({{c.vehicle.inertia.Iyy, c.vehicle.inertia.Izz}, c.vehicle.rotor_inertia});
  }
  EXPECT_EQ(seen.size(), 6u);  // 2 layouts x 3 rotor inertias, each exactly once
  EXPECT_EQ(s.sample_count(), 6u);
}

TEST(StudyFiles, EveryBadFileIsRejectedWithTheExpectedPointer) {
  const fs::path dir = kRoot / "tests/data/studies";
  const json index = json::parse(std::ifstream(dir / "index.json"));
  const auto files = json_files(dir);
  ASSERT_EQ(files.size(), index["files"].size()) << "every bad file needs an index entry";
  for (const auto& f : files) {
    SCOPED_TRACE(f.string());
    const auto& want = index["files"].at(f.filename().string());
    try {
      (void)load_study(f);
      ADD_FAILURE() << "accepted";
    } catch (const ValidationError& e) {
      bool found = false;
      for (const auto& i : e.issues)
        found = found || (i.pointer == want["pointer"].get<std::string>() &&
                          i.message.find(want["message"].get<std::string>()) != std::string::npos);
      EXPECT_TRUE(found) << e.what();
      // The pointer appears in the printed message too (what() lists "pointer: message").
      EXPECT_NE(std::string(e.what()).find(want["pointer"].get<std::string>() + ": "),
                std::string::npos);
    }
  }
}

}  // namespace
}  // namespace quadmc::study
