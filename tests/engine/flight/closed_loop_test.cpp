// The paper's scenario in closed loop (MODEL.md section 7) with bldc motors, for the simplified
// model (20), model (13) without friction and wind (C, G) and the full model (C, G, D, W):
// hover, velocity tracking, no crash; and Table I, e_k = int_0^25 (w_k^(20) - w_k^(variant))^2 dt.
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <tuple>

#include <gtest/gtest.h>

#include "recorder.hpp"
#include "support/tolerance.hpp"

namespace quadmc::flight {
namespace {

using test::tol;
using testing::Recorder;
namespace tl = test::tolerance;

// Paper's Table I as printed (reference/paper.json "table1", rows "e1 * 10^-3", "e2 * 10^-3").
constexpr RotorArray kPaperE1{9.32, 20.87, 9.53, 20.58};
constexpr RotorArray kPaperE2{621.81, 620.95, 621.95, 621.44};

struct FlightRun {
  Outcome outcome;
  Recorder rec;
};

// The three variants of one vehicle, flown once per test suite. Table I is the paper study's
// (studies/paper-table1.json flies the paper's raw-difference PDD2); the default filtered
// derivative is flown too (docs/controller.md sections 6 and 8).
std::map<std::string, FlightRun>& runs(const Inertia& inertia, const std::string& key,
                                       DerivativeKind derivative = DerivativeKind::raw) {
  static std::map<std::string, std::map<std::string, FlightRun>> cache;
  auto& r = cache[key];
  if (r.empty()) {
    FlightConfig cfg;
    cfg.vehicle.inertia = inertia;
    cfg.controller.derivative = derivative;
    const std::pair<const char*, Factors> variants[] = {{"simplified", testing::simplified()},
                                                        {"no_friction", testing::no_friction()},
                                                        {"full", testing::full()}};
    for (const auto& [name, f] : variants) {
      FlightRun& run = r[name];
      run.outcome = testing::fly_recorded(cfg, f, run.rec);
    }
  }
  return r;
}
std::map<std::string, FlightRun>& paper_runs() {
  return runs(Inertia{}, "paper");
}
std::map<std::string, FlightRun>& remapped_runs() {
  return runs(Inertia{0.081, 0.142, 0.081}, "remapped");
}
std::map<std::string, FlightRun>& filtered_runs() {
  return runs(Inertia{}, "paper, filtered", DerivativeKind::filtered);
}

// e_k by the trapezoidal rule over the common 1 ms grid, including t = 0 (both at rest).
RotorArray table_error(const Recorder& base, const Recorder& variant) {
  RotorArray e{};
  const std::size_t n = base.samples.size();
  EXPECT_EQ(variant.samples.size(), n);
  for (std::size_t i = 0; i < n; ++i) {
    const double dt = base.samples[i].t - (i == 0 ? 0.0 : base.samples[i - 1].t);
    for (int k = 0; k < kRotors; ++k) {
      const double d1 = base.samples[i].w[k] - variant.samples[i].w[k];
      const double d0 = i == 0 ? 0.0 : base.samples[i - 1].w[k] - variant.samples[i - 1].w[k];
      e[k] += 0.5 * dt * (d0 * d0 + d1 * d1);
    }
  }
  return e;
}

class ClosedLoop : public ::testing::TestWithParam<std::tuple<const char*, DerivativeKind>> {};

TEST_P(ClosedLoop, PaperScenarioHoverTrackNoCrash) {
  const auto [variant, derivative] = GetParam();
  const FlightRun& run =
      (derivative == DerivativeKind::raw ? paper_runs() : filtered_runs()).at(variant);
  const std::string name =
      std::string(variant) + (derivative == DerivativeKind::raw ? " raw" : " filtered");
  ASSERT_EQ(run.outcome.status, Status::ok) << run.outcome.message;
  ASSERT_EQ(run.rec.samples.size(), 25000u);
  double sq = 0.0;
  long n = 0;
  double min_y_airborne = 1e9;
  bool lifted = false;
  for (const auto& s : run.rec.samples) {
    // Hovering at 1 m by t = 5 s, within 2 cm over the last second of the hover phase.
    if (s.t >= 4.0 && s.t <= 5.0) {
      ASSERT_NEAR(s.position.y(), 1.0, tl::kHoverAltitude) << name << " t = " << s.t;
    }
    if (s.t > 6.0) {
      sq += (s.velocity_inertial - s.desired).squaredNorm();
      ++n;
    }
    lifted = lifted || s.position.y() > 0.0;
    if (lifted) min_y_airborne = std::min(min_y_airborne, s.position.y());
  }
  const double rms = std::sqrt(sq / static_cast<double>(n));
  std::printf("[ tracking ] %-22s RMS |V - V_d| over t in (6, 25] s = %.4f m/s\n", name.c_str(),
              rms);
  EXPECT_LT(rms, tl::kTrackingRms) << name;
  EXPECT_GT(min_y_airborne, 0.0);  // never touched down again
}

INSTANTIATE_TEST_SUITE_P(Variants, ClosedLoop,
                         ::testing::Combine(::testing::Values("simplified", "no_friction", "full"),
                                            ::testing::Values(DerivativeKind::raw,
                                                              DerivativeKind::filtered)));

void print_table(const char* title, const RotorArray& e1, const RotorArray& e2) {
  std::printf("[ Table I ] %s: e_k = int_0^25 (w_k^(20) - w_k^(variant))^2 dt  [rad^2/s]\n", title);
  std::printf("[ Table I ] %-22s %10s %10s %10s %10s\n", "", "rotor 1", "rotor 2", "rotor 3",
              "rotor 4");
  auto row = [](const char* name, const RotorArray& v) {
    std::printf("[ Table I ] %-22s %10.2f %10.2f %10.2f %10.2f\n", name, v[0], v[1], v[2], v[3]);
  };
  row("e1 (C,G) ours", e1);
  row("e1 paper (printed)", kPaperE1);
  row("e2 (C,G,D,W) ours", e2);
  row("e2 paper (printed)", kPaperE2);
  std::printf(
      "[ Table I ] e2/e1 ours: %.1f %.1f %.1f %.1f; e1(2,4)/e1(1,3) ours %.2f, paper %.2f\n",
      e2[0] / e1[0], e2[1] / e1[1], e2[2] / e1[2], e2[3] / e1[3], (e1[1] + e1[3]) / (e1[0] + e1[2]),
      (kPaperE1[1] + kPaperE1[3]) / (kPaperE1[0] + kPaperE1[2]));
}

void check_table(std::map<std::string, FlightRun>& r, const char* title) {
  for (const auto& [name, run] : r) ASSERT_EQ(run.outcome.status, Status::ok) << name;
  const RotorArray e1 = table_error(r.at("simplified").rec, r.at("no_friction").rec);
  const RotorArray e2 = table_error(r.at("simplified").rec, r.at("full").rec);
  print_table(title, e1, e2);
  for (int k = 0; k < kRotors; ++k) {
    EXPECT_GT(e1[k], 0.0) << "rotor " << k + 1;  // the factors do change the flight
    EXPECT_GT(e2[k], e1[k]) << "rotor " << k + 1;
  }
}

TEST(TableI, FullModelDiffersMoreThanNoFrictionPaperInertia) {
  check_table(paper_runs(), "paper inertia Ixx=Iyy=0.081, Izz=0.142");
}

TEST(TableI, FullModelDiffersMoreThanNoFrictionRemappedInertia) {
  check_table(remapped_runs(), "remapped inertia Ixx=Izz=0.081, Iyy=0.142");
}

TEST(TableI, FullModelDiffersMoreThanNoFrictionFilteredDerivative) {
  check_table(filtered_runs(), "paper inertia, filtered derivative (default controller)");
}

}  // namespace
}  // namespace quadmc::flight
