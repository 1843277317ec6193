// Regression against committed golden metrics: a fresh `quadmc run` of each golden study must give
// the same statuses exactly and the same metrics to round-off (kGoldenRelative, see
// tests/support/tolerance.hpp; QUADMC_TOL_SCALE can tighten it, never loosen it), and, on the
// toolchain that wrote the golden file (toolchain.txt beside it), the same bits.
//   results/paper-table1/     studies/paper-table1.json (turbulence off, the paper's case)
//   results/paper-turbulence/ tests/engine/runner/data/paper-turbulence.json (turbulence on)
// Any change of physics, controller, integrator or metric shows here; when it is intended,
// regenerate every golden file with
//   QUADMC_UPDATE_GOLDEN=1 <build>/tests/test_runner --gtest_filter='Golden.*'
// and commit the new CSVs (and toolchain.txt) with the reason.
#include <gnu/libc-version.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "quadmc/io/results.hpp"
#include "quadmc/study/study.hpp"
#include "support/tolerance.hpp"

namespace quadmc::runner {
namespace {
namespace fs = std::filesystem;

struct GoldenCase {
  const char* name;
  fs::path study;
  fs::path dir;  // metrics.csv, toolchain.txt
};
const fs::path kSource(QUADMC_SOURCE_DIR);
const GoldenCase kPaper{"paper-table1", kSource / "studies/paper-table1.json",
                        kSource / "results/paper-table1"};
const GoldenCase kTurbulence{"paper-turbulence",
                             kSource / "tests/engine/runner/data/paper-turbulence.json",
                             kSource / "results/paper-turbulence"};

bool updating() {
  const char* update = std::getenv("QUADMC_UPDATE_GOLDEN");
  return update && std::string(update) == "1";
}

// What decides the last bits: the compiler (and its flags, fixed by CMakeLists.txt), the C
// library's libm, the architecture.
std::string toolchain() {
  std::ostringstream os;
  os << "compiler " << __VERSION__ << "\nglibc " << gnu_get_libc_version() << "\narch "
#if defined(__x86_64__)
     << "x86_64"
#elif defined(__aarch64__)
     << "aarch64"
#else
     << "other"
#endif
     << "\n";
  return os.str();
}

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

std::string slurp(const fs::path& p) {
  std::ifstream is(p);
  std::stringstream ss;
  ss << is.rdbuf();
  return ss.str();
}

// The fresh CSV of a golden study, run once per test process (or rewritten in update mode).
const std::string& fresh_csv(const GoldenCase& g) {
  static std::map<std::string, std::string> cache;
  auto it = cache.find(g.name);
  if (it != cache.end()) return it->second;
  // One folder per process: ctest runs the Matches and BitExact tests of a case at once, and two
  // runs on one output are refused (the output lock), as they must be.
  const fs::path dir = fs::path(QUADMC_BINARY_DIR) / "test-scratch" / "golden" /
                       (std::string(g.name) + "-" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path out = dir / "results.h5";
  // QUADMC_TEST_CLI: another quadmc build (scripts/test runs these against the link-time optimised
  // build/release binary too: LTO must not change a bit).
  const char* other = std::getenv("QUADMC_TEST_CLI");
  const std::string cli = other && *other ? other : QUADMC_CLI;
  const std::string cmd = cli + " run '" + g.study.string() + "' -o '" + out.string() +
                          "' --progress none > '" + (dir / "log").string() + "' 2>&1";
  const int rc = std::system(cmd.c_str());
  EXPECT_TRUE(WIFEXITED(rc) && WEXITSTATUS(rc) <= 1) << cmd << "\n" << slurp(dir / "log");
  std::string csv = fs::exists(out) ? csv_of(io::read_results(out)) : std::string();
  if (updating() && !csv.empty()) {
    fs::create_directories(g.dir);
    std::ofstream(g.dir / "metrics.csv") << csv;
    std::ofstream(g.dir / "toolchain.txt") << toolchain();
  }
  return cache[g.name] = csv;
}

void expect_matches_golden(const GoldenCase& g) {
  const std::string& fresh = fresh_csv(g);
  ASSERT_FALSE(fresh.empty()) << g.name << ": the run wrote no results";
  if (updating()) GTEST_SKIP() << "golden metrics rewritten: " << g.dir / "metrics.csv";
  std::ifstream is(g.dir / "metrics.csv");
  ASSERT_TRUE(is) << "no golden file " << g.dir / "metrics.csv"
                  << " (QUADMC_UPDATE_GOLDEN=1 writes it)";
  std::stringstream ss;
  ss << is.rdbuf();
  const auto want = parse_csv(ss.str()), got = parse_csv(fresh);
  ASSERT_EQ(want.size(), got.size());
  ASSERT_EQ(want[0], got[0]) << "metric columns changed";
  const double rel = quadmc::test::tol_strict(quadmc::test::tolerance::kGoldenRelative);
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
          << want[0][c] << " of row " << r << " (" << want[r][2] << "): golden " << want[r][c]
          << ", now " << got[r][c];
    }
  }
}

// The engine is bit-for-bit reproducible on one toolchain (-ffp-contract=off, no -march=native):
// where the golden file was written, every printed digit must agree, so a change far below
// kGoldenRelative (a reordered sum, a changed constant in the last bits) is seen too.
void expect_bit_exact(const GoldenCase& g) {
  const std::string& fresh = fresh_csv(g);
  ASSERT_FALSE(fresh.empty()) << g.name << ": the run wrote no results";
  if (updating()) GTEST_SKIP() << "golden metrics rewritten: " << g.dir / "metrics.csv";
  const fs::path stamp = g.dir / "toolchain.txt";
  ASSERT_TRUE(fs::exists(stamp)) << stamp << " missing (QUADMC_UPDATE_GOLDEN=1 writes it)";
  if (slurp(stamp) != toolchain())
    GTEST_SKIP() << "golden written by another toolchain:\n"
                 << slurp(stamp) << "this one:\n"
                 << toolchain() << "(the 1e-9 comparison still runs)";
  const auto want = parse_csv(slurp(g.dir / "metrics.csv")), got = parse_csv(fresh);
  ASSERT_EQ(want.size(), got.size());
  for (std::size_t r = 0; r < want.size(); ++r)
    for (std::size_t c = 0; c < want[r].size() && c < got[r].size(); ++c)
      EXPECT_EQ(want[r][c], got[r][c]) << want[0][c] << " of row " << r;
}

TEST(Golden, PaperStudyMatchesTheCommittedMetrics) {
  expect_matches_golden(kPaper);
}
TEST(Golden, PaperStudyIsBitExactOnItsToolchain) {
  expect_bit_exact(kPaper);
}
TEST(Golden, TurbulentStudyMatchesTheCommittedMetrics) {
  expect_matches_golden(kTurbulence);
}
TEST(Golden, TurbulentStudyIsBitExactOnItsToolchain) {
  expect_bit_exact(kTurbulence);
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

}  // namespace
}  // namespace quadmc::runner
