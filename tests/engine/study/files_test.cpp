// The shipped studies (studies/*.json) and the bad files (tests/data/studies/) against the
// engine's validator; tests/scripts/test_schema.py checks the same files against the schema.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>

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
    // First and last samples give physically valid configs.
    EXPECT_NO_THROW((void)config_for_sample(s, 0));
    EXPECT_NO_THROW((void)config_for_sample(s, s.sample_count() - 1));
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
