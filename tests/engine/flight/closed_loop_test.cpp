// The paper's scenario in closed loop (MODEL.md section 7) with bldc motors, for the simplified
// model (20), model (13) without friction and wind (C, G) and the full model (C, G, D, W):
// hover, velocity tracking, no crash; and Table I, e_k = int_0^25 (w_k^(20) - w_k^(variant))^2 dt.
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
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

// The rotor-speed difference d = w^(20) - w^(variant) split as docs/model.md ("Table I") does:
// collective c = (d1+d2+d3+d4)/4, pitch p = (d1-d3)/2, roll r = (d4-d2)/2, yaw y =
// (d1-d2+d3-d4)/4, so that d1 = c+y+p, d3 = c+y-p, d2 = c-y-r, d4 = c-y+r. Each part's
// integral of its square (trapezoid, as e_k), and the integral of (c+y)^2 and (c-y)^2.
struct Parts {
  double collective = 0, pitch = 0, roll = 0, yaw = 0, front_back = 0, left_right = 0;
};
Parts table_parts(const Recorder& base, const Recorder& variant) {
  Parts e;
  auto parts_at = [&](std::size_t i) {
    RotorArray d;
    for (int k = 0; k < kRotors; ++k) d[k] = base.samples[i].w[k] - variant.samples[i].w[k];
    const double c = (d[0] + d[1] + d[2] + d[3]) / 4, y = (d[0] - d[1] + d[2] - d[3]) / 4;
    return std::array<double, 6>{c, (d[0] - d[2]) / 2, (d[3] - d[1]) / 2, y, c + y, c - y};
  };
  for (std::size_t i = 0; i < base.samples.size(); ++i) {
    const double dt = base.samples[i].t - (i == 0 ? 0.0 : base.samples[i - 1].t);
    const auto p1 = parts_at(i);
    const auto p0 = i == 0 ? std::array<double, 6>{} : parts_at(i - 1);
    double* out[] = {&e.collective, &e.pitch, &e.roll, &e.yaw, &e.front_back, &e.left_right};
    for (int j = 0; j < 6; ++j) *out[j] += 0.5 * dt * (p0[j] * p0[j] + p1[j] * p1[j]);
  }
  return e;
}

// What docs/model.md ("Table I") prints for one vehicle: e1 and e2 per rotor (2 decimals) and
// the parts of the decomposition it quotes (NaN: not quoted), each with its last digit's unit.
struct Printed {
  double value, unit;
};
struct Documented {
  std::array<Printed, 4> e1, e2;
  Printed e1_collective, e1_pitch, e1_roll, e2_collective, e2_pitch, e2_roll, e2_yaw;
};
constexpr double kNotQuoted = std::numeric_limits<double>::quiet_NaN();
constexpr Printed kNone{kNotQuoted, 1.0};
constexpr Printed c2(double v) {
  return {v, 0.01};
}

// A value docs/model.md prints rounded lies within half a unit of its last digit.
void expect_printed(double ours, Printed p, const std::string& what) {
  if (std::isnan(p.value)) return;
  EXPECT_NEAR(ours, p.value, tl::kPrintedHalfUnit * p.unit) << what;
}

void check_table(std::map<std::string, FlightRun>& r, const char* title, const Documented& doc) {
  for (const auto& [name, run] : r) ASSERT_EQ(run.outcome.status, Status::ok) << name;
  const Recorder &base = r.at("simplified").rec, &cg = r.at("no_friction").rec,
                 &full = r.at("full").rec;
  const RotorArray e1 = table_error(base, cg), e2 = table_error(base, full);
  print_table(title, e1, e2);
  const std::pair<const char*, const RotorArray*> rows[] = {{"e1", &e1}, {"e2", &e2}};
  for (int k = 0; k < kRotors; ++k) {
    EXPECT_GT(e1[k], 0.0) << "rotor " << k + 1;  // the factors do change the flight
    EXPECT_GT(e2[k], e1[k]) << "rotor " << k + 1;
    expect_printed(e1[k], doc.e1[k], std::string(title) + ": e1 rotor " + std::to_string(k + 1));
    expect_printed(e2[k], doc.e2[k], std::string(title) + ": e2 rotor " + std::to_string(k + 1));
  }
  const Parts p1 = table_parts(base, cg), p2 = table_parts(base, full);
  for (const auto& [name, p] : {std::pair{"e1", p1}, std::pair{"e2", p2}})
    std::printf(
        "[ Table I ] %s parts: collective %.4g, pitch %.4g, roll %.4g, yaw %.4g [rad^2/s]\n", name,
        p.collective, p.pitch, p.roll, p.yaw);
  // The decomposition is exact: the rotor pairs' e are the parts' (and so is their sum,
  // sum_k e_k = 4 (E_c + E_y) + 2 (E_p + E_r)), to the trapezoid's round-off.
  for (int i = 0; i < 2; ++i) {
    const RotorArray& e = *rows[i].second;
    const Parts& p = i == 0 ? p1 : p2;
    const double scale = e[0] + e[1] + e[2] + e[3];
    EXPECT_NEAR(e[0] + e[2], 2 * (p.front_back + p.pitch), tl::kRoundOff * scale) << rows[i].first;
    EXPECT_NEAR(e[1] + e[3], 2 * (p.left_right + p.roll), tl::kRoundOff * scale) << rows[i].first;
    EXPECT_NEAR(scale, 4 * (p.collective + p.yaw) + 2 * (p.pitch + p.roll), tl::kRoundOff * scale)
        << rows[i].first;
  }
  const std::string t(title);
  expect_printed(p1.collective, doc.e1_collective, t + ": e1 collective part");
  expect_printed(p1.pitch, doc.e1_pitch, t + ": e1 pitch part");
  expect_printed(p1.roll, doc.e1_roll, t + ": e1 roll part");
  expect_printed(p2.collective, doc.e2_collective, t + ": e2 collective part");
  expect_printed(p2.pitch, doc.e2_pitch, t + ": e2 pitch part");
  expect_printed(p2.roll, doc.e2_roll, t + ": e2 roll part");
  expect_printed(p2.yaw, doc.e2_yaw, t + ": e2 yaw part");
  // docs/model.md's reading of the numbers: the collective part, the same for every rotor, is
  // most of e1 and of e2 (the simplified model's kinematic error answered by the vertical loop).
  EXPECT_GT(4 * p1.collective, 0.5 * (e1[0] + e1[1] + e1[2] + e1[3])) << title;
  EXPECT_GT(4 * p2.collective, 0.5 * (e2[0] + e2[1] + e2[2] + e2[3])) << title;
}

TEST(TableI, PaperInertiaIsWhatDocsModelMdPrints) {
  check_table(paper_runs(), "paper inertia Ixx=Iyy=0.081, Izz=0.142",
              {{c2(31.99), c2(27.64), c2(29.64), c2(31.64)},
               {c2(524.79), c2(469.05), c2(508.44), c2(487.31)},
               {24.7, 0.1},
               c2(4.59),
               c2(4.47),
               {432, 1},
               {80, 1},
               {28, 1},
               kNone});
}

TEST(TableI, RemappedInertiaIsWhatDocsModelMdPrints) {
  check_table(remapped_runs(), "remapped inertia Ixx=Izz=0.081, Iyy=0.142",
              {{c2(27.30), c2(28.77), c2(26.43), c2(32.20)},
               {c2(492.26), c2(490.85), c2(496.01), c2(513.73)},
               kNone,
               c2(1.69),
               c2(4.63),
               kNone,
               {26, 1},
               {28, 1},
               {38, 1}});
}

TEST(TableI, FilteredDerivativeIsWhatDocsModelMdPrints) {
  check_table(filtered_runs(), "paper inertia, filtered derivative (default controller)",
              {{c2(42.41), c2(54.09), c2(37.89), c2(57.52)},
               {c2(546.86), c2(500.36), c2(529.02), c2(514.32)},
               kNone,
               kNone,
               kNone,
               kNone,
               kNone,
               kNone,
               kNone});
}

}  // namespace
}  // namespace quadmc::flight
