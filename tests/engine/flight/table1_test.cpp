// Table I beyond "e2 > e1": e1's rotor-speed differences are a small perturbation of
// a stable closed loop (|w^(C,G) - w^(20)| ~ 1 % of the hover speed), so the loop responds to the
// gyroscopic and the centripetal terms linearly, whatever the controller's gains: their separate
// responses add up to the response to both. A factor switch wired to the wrong term, applied
// twice or not at all breaks the sum. (The wind's response is not linear in the pressure
// coefficient -- measured e(A_q) / e(A_q / 2) = 6.4 -- so e2 has no such check.)
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "recorder.hpp"
#include "support/tolerance.hpp"

namespace quadmc::flight {
namespace {

namespace tl = test::tolerance;

// Rotor speeds of one flight at every step, as one flat vector (step-major, 4 per step).
std::vector<double> rotor_speeds(const FlightConfig& cfg, const Factors& f) {
  testing::Recorder rec(false);
  const Outcome o = testing::fly_recorded(cfg, f, rec);
  EXPECT_EQ(o.status, Status::ok) << o.message;
  std::vector<double> w;
  w.reserve(rec.samples.size() * kRotors);
  for (const auto& s : rec.samples)
    for (int k = 0; k < kRotors; ++k) w.push_back(s.w[k]);
  return w;
}

std::vector<double> minus(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> d(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) d[i] = a[i] - b[i];
  return d;
}
double dot(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

Factors with(bool gyro, bool centripetal, bool drag = false, bool wind = false) {
  Factors f;
  f.gyro = gyro;
  f.centripetal = centripetal;
  f.drag = drag;
  f.wind = wind;
  return f;
}

TEST(TableI, GyroscopicAndCentripetalResponsesAddUp) {
  const FlightConfig cfg;
  const auto base = rotor_speeds(cfg, with(false, false));
  const auto g = minus(rotor_speeds(cfg, with(true, false)), base);
  const auto c = minus(rotor_speeds(cfg, with(false, true)), base);
  const auto gc = minus(rotor_speeds(cfg, with(true, true)), base);
  ASSERT_EQ(g.size(), base.size());
  const double e_g = dot(g, g), e_c = dot(c, c), e_gc = dot(gc, gc);
  std::vector<double> sum(g.size());
  for (std::size_t i = 0; i < g.size(); ++i) sum[i] = g[i] + c[i];
  const auto resid = minus(gc, sum);
  const double rel = std::sqrt(dot(resid, resid) / e_gc);
  std::printf(
      "[ Table I ] |dw_G|^2 %.4g, |dw_C|^2 %.4g, |dw_CG|^2 %.4g (x dt = e); "
      "|dw_CG - dw_G - dw_C| / |dw_CG| = %.3g\n",
      e_g, e_c, e_gc, rel);
  // Each term moves the rotors by itself (the gyroscopic moment far less: J_r W_r is small).
  EXPECT_GT(e_g, 0.0);
  EXPECT_GT(e_c, 0.5 * e_gc);
  EXPECT_LT(rel, tl::kLinearResponse);
}

}  // namespace
}  // namespace quadmc::flight
