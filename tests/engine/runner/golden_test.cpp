// Regression against the committed golden metrics of the paper study (results/paper-table1/):
// a fresh `quadmc run studies/paper-table1.json` must give the same statuses exactly and the same
// metrics to round-off (tolerance kGoldenRelative, see tests/support/tolerance.hpp). Any change
// of physics, controller, integrator or metric shows here; when it is intended, regenerate with
//   QUADMC_UPDATE_GOLDEN=1 <build>/tests/test_runner --gtest_filter='Golden.*'
// and commit the new CSV with the reason.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "quadmc/io/results.hpp"
#include "quadmc/study/study.hpp"
#include "support/tolerance.hpp"

namespace quadmc::runner {
namespace {
namespace fs = std::filesystem;

const fs::path kGolden = fs::path(QUADMC_SOURCE_DIR) / "results/paper-table1/metrics.csv";

std::string csv_of(const io::Results& r) {
  std::ostringstream os;
  os << "run_id,sample_id,variant,status";
  for (const auto& m : r.metric_specs) os << "," << m.name;
  os << "\n";
  char buf[40];
  for (std::uint64_t k = 0; k < r.run_count(); ++k) {
    os << r.run_id[k] << "," << r.sample_id[k] << "," << r.variants[r.variant_id[k]].name << ","
       << r.status_names.at(r.status[k]);
    for (const auto& col : r.metrics) {
      std::snprintf(buf, sizeof buf, "%.17g", col[k]);  // round-trips every double
      os << "," << buf;
    }
    os << "\n";
  }
  return os.str();
}

std::vector<std::vector<std::string>> parse_csv(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream is(text);
  std::string line;
  while (std::getline(is, line)) {
    std::vector<std::string> cells;
    std::istringstream ls(line);
    std::string c;
    while (std::getline(ls, c, ',')) cells.push_back(c);
    rows.push_back(cells);
  }
  return rows;
}

// Which derivative each shipped study flies (docs/controller.md section 8): the paper study keeps
// the paper's raw differences so Table I is reproduced; every other study flies the default
// filtered derivative.
TEST(Golden, PaperStudyFliesTheRawDerivativeTheOthersTheFilteredOne) {
  const fs::path studies = fs::path(QUADMC_SOURCE_DIR) / "studies";
  int seen = 0;
  for (const auto& entry : fs::directory_iterator(studies)) {
    if (entry.path().extension() != ".json") continue;
    const study::Study s = study::load_study(entry.path());
    const bool paper = entry.path().stem() == "paper-table1";
    EXPECT_EQ(s.base.controller.derivative, paper ? DerivativeKind::raw : DerivativeKind::filtered)
        << entry.path();
    ++seen;
  }
  EXPECT_GE(seen, 6);
}

TEST(Golden, PaperStudyMatchesTheCommittedMetrics) {
  const fs::path dir = fs::path(QUADMC_BINARY_DIR) / "test-scratch" / "golden";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path out = dir / "paper-table1.h5";
  const std::string cmd = std::string(QUADMC_CLI) + " run '" + QUADMC_SOURCE_DIR +
                          "/studies/paper-table1.json' -o '" + out.string() +
                          "' --progress none > '" + (dir / "log").string() + "' 2>&1";
  const int rc = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(rc) && WEXITSTATUS(rc) <= 1) << cmd;
  const std::string fresh = csv_of(io::read_results(out));

  const char* update = std::getenv("QUADMC_UPDATE_GOLDEN");
  if (update && std::string(update) == "1") {
    std::ofstream(kGolden) << fresh;
    GTEST_SKIP() << "golden metrics rewritten: " << kGolden;
  }
  std::ifstream is(kGolden);
  ASSERT_TRUE(is) << "no golden file " << kGolden << " (QUADMC_UPDATE_GOLDEN=1 writes it)";
  std::stringstream ss;
  ss << is.rdbuf();
  const auto want = parse_csv(ss.str()), got = parse_csv(fresh);
  ASSERT_EQ(want.size(), got.size());
  ASSERT_EQ(want[0], got[0]) << "metric columns changed";
  const double rel = quadmc::test::tol(quadmc::test::tolerance::kGoldenRelative);
  for (std::size_t r = 1; r < want.size(); ++r) {
    ASSERT_EQ(want[r].size(), got[r].size());
    for (std::size_t c = 0; c < 4; ++c) EXPECT_EQ(want[r][c], got[r][c]) << "row " << r;
    for (std::size_t c = 4; c < want[r].size(); ++c) {
      const double a = std::strtod(want[r][c].c_str(), nullptr);
      const double b = std::strtod(got[r][c].c_str(), nullptr);
      if (std::isnan(a) || std::isnan(b)) {
        EXPECT_EQ(std::isnan(a), std::isnan(b)) << want[0][c] << " of " << want[r][2];
        continue;
      }
      EXPECT_LE(std::abs(a - b), rel * std::max(std::abs(a), std::abs(b)))
          << want[0][c] << " of " << want[r][2] << ": golden " << want[r][c] << ", now "
          << got[r][c];
    }
  }
}

}  // namespace
}  // namespace quadmc::runner
