// The discretisation argument of docs/controller.md section 5, checked: the sampled closed loop of
// one horizontal axis -- triple integrator, first-order rotor speed loop (A1's linearised pole at
// hover), zero-order hold at the control rate, backward differences for e' and e'' -- is stable
// with the default poles, and its slowest mode stays near the design. At 10 Hz it is not.
#include <complex>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Dense>
#include <unsupported/Eigen/MatrixFunctions>

#include "quadmc/control/gains.hpp"
#include "quadmc/model/motor.hpp"

namespace quadmc::control {
namespace {

using Mat6 = Eigen::Matrix<double, 6, 6>;

// Eigenvalues z of the sampled loop, state [V, V', V'', dw, V_{n-1}, V_{n-2}].
Eigen::Matrix<std::complex<double>, 6, 1> sampled_poles(const Controller& c, bool pitch) {
  const Vehicle v;
  const Motor m;
  const Gains g = derive_gains(c, v);
  const HoverLinearisation h = linearise_hover(v);
  const double pm = -model::speed_loop_pole(m, v, h.hover_speed);  // 1/s
  const PDD2Gains& K = pitch ? g.velocity_x : g.velocity_z;
  const double k = pitch ? h.k_x : h.k_z;
  const double T = g.period;
  // Continuous plant with the held command as an extra state: V''' = k dw, dw' = pm (u - dw).
  Eigen::Matrix<double, 5, 5> M = Eigen::Matrix<double, 5, 5>::Zero();
  M(0, 1) = 1.0;
  M(1, 2) = 1.0;
  M(2, 3) = k;
  M(3, 3) = -pm;
  M(3, 4) = pm;
  const Eigen::Matrix<double, 5, 5> E = (M * T).exp();  // exact ZOH discretisation
  const Eigen::Matrix4d Phi = E.topLeftCorner<4, 4>();
  const Eigen::Vector4d Gam = E.topRightCorner<4, 1>();
  // u_n = Kp e_n + Kd (e_n - e_{n-1})/T + Kdd (e_n - 2 e_{n-1} + e_{n-2})/T^2, e = -V.
  const double c0 = -(K.kp + K.kd / T + K.kdd / (T * T));
  const double c1 = K.kd / T + 2.0 * K.kdd / (T * T);
  const double c2 = -K.kdd / (T * T);
  Mat6 A = Mat6::Zero();
  A.topLeftCorner<4, 4>() = Phi;
  A.block<4, 1>(0, 0) += c0 * Gam;
  A.block<4, 1>(0, 4) += c1 * Gam;
  A.block<4, 1>(0, 5) += c2 * Gam;
  A(4, 0) = 1.0;
  A(5, 4) = 1.0;
  return Eigen::EigenSolver<Mat6>(A).eigenvalues();
}

double slowest_decay_rate(const Controller& c, bool pitch) {
  double slowest = 1e300;
  for (const std::complex<double>& z : sampled_poles(c, pitch)) {
    slowest = std::min(slowest, -std::log(std::abs(z)) * c.rate_hz);  // -Re(s), s = ln z / T
  }
  return slowest;
}

TEST(Discretisation, DefaultPolesAreStableAtTheControlRate) {
  const Controller c;
  for (const bool pitch : {true, false}) {
    const double rate = slowest_decay_rate(c, pitch);
    // Stable, and the slowest mode decays at least at 2 rad/s (design: 3): the motor lag and the
    // 10 ms hold with backward differences leave the dominant dynamics close to the design.
    EXPECT_GT(rate, 2.0) << (pitch ? "pitch" : "roll");
    EXPECT_LT(rate, 3.5) << (pitch ? "pitch" : "roll");
  }
}

TEST(Discretisation, TooSlowARateDestabilisesTheSameDesign) {
  Controller c;
  c.rate_hz = 10.0;  // the second difference then lags by 100 ms
  EXPECT_LT(slowest_decay_rate(c, true), 0.0);
}

// ---- Stability evidence of docs/controller.md section 5: every channel's sampled-data loop ------
// Plant linearised about hover with the motor speed loop as its first-order pole (voltage limit
// inactive), discretised exactly under the zero-order hold at the control rate; the controller
// exactly as control::update computes it (differences or the filter, at the control rate).
// Closed-loop eigenvalues, and gain / phase margins of the loop broken at the rotor-speed command.
namespace margins {

using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;

struct Loop {
  Mat A;                      // continuous plant, motor included
  Vec B;                      // command input (into the motor)
  Mat C;                      // measured outputs
  Mat Ac, Bc;                 // controller: xc+ = Ac xc + Bc y
  Eigen::RowVectorXd Cc, Dc;  // u = Cc xc + Dc y
  double T = 0.01;
};

struct Result {
  double spectral_radius = 0.0;
  double phase_margin_deg = 1e9, crossover = 0.0;   // smallest over the gain crossovers
  double gain_margin_db = 1e9, gm_frequency = 0.0;  // smallest gain increase to instability
  double gain_reduction_db = -1e9;  // conditionally stable loops: largest gain decrease (< 0 dB)
};

// Open loop from the command entering the plant to the controller's command, ZOH-discretised.
void open_loop(const Loop& l, Mat& Aol, Vec& Bol, Eigen::RowVectorXd& Col) {
  const int n = static_cast<int>(l.A.rows()), nc = static_cast<int>(l.Ac.rows());
  Mat M = Mat::Zero(n + 1, n + 1);
  M.topLeftCorner(n, n) = l.A;
  M.topRightCorner(n, 1) = l.B;
  const Mat E = (M * l.T).exp();
  Aol = Mat::Zero(n + nc, n + nc);
  Aol.topLeftCorner(n, n) = E.topLeftCorner(n, n);
  Aol.bottomRightCorner(nc, nc) = l.Ac;
  Aol.bottomLeftCorner(nc, n) = l.Bc * l.C;
  Bol = Vec::Zero(n + nc);
  Bol.head(n) = E.topRightCorner(n, 1);
  Col.resize(n + nc);
  Col.head(n) = l.Dc * l.C;
  Col.tail(nc) = l.Cc;
}

Result analyse(const Loop& l) {
  Mat Aol;
  Vec Bol;
  Eigen::RowVectorXd Col;
  open_loop(l, Aol, Bol, Col);
  Result r;
  const Mat Acl = Aol + Bol * Col;  // u = Col x closes the loop
  const Eigen::VectorXcd poles = Eigen::EigenSolver<Mat>(Acl).eigenvalues();
  for (const std::complex<double>& z : poles)
    r.spectral_radius = std::max(r.spectral_radius, std::abs(z));
  // L(e^{j w T}) = -Col (zI - Aol)^-1 Bol (negative feedback), on a dense log grid to Nyquist.
  const int N = static_cast<int>(Aol.rows());
  const Eigen::MatrixXcd I = Eigen::MatrixXcd::Identity(N, N);
  auto L = [&](double w) {
    const std::complex<double> z = std::exp(std::complex<double>(0.0, w * l.T));
    const Eigen::VectorXcd x = (z * I - Aol.cast<std::complex<double>>())
                                   .partialPivLu()
                                   .solve(Bol.cast<std::complex<double>>());
    return -(Col.cast<std::complex<double>>() * x)(0);
  };
  const double w_max = std::numbers::pi / l.T * 0.9999;
  const int K = 20000;
  std::complex<double> prev = L(0.01);
  double w_prev = 0.01;
  for (int i = 1; i <= K; ++i) {
    const double w = 0.01 * std::pow(w_max / 0.01, static_cast<double>(i) / K);
    const std::complex<double> cur = L(w);
    if ((std::abs(prev) - 1.0) * (std::abs(cur) - 1.0) <= 0.0) {  // gain crossover
      const double pm = 180.0 + std::arg(cur) * 180.0 / std::numbers::pi;
      const double pm_wrapped = pm > 180.0 ? pm - 360.0 : pm;
      if (pm_wrapped < r.phase_margin_deg) {
        r.phase_margin_deg = pm_wrapped;
        r.crossover = w;
      }
    }
    if (prev.imag() * cur.imag() <= 0.0 && cur.real() < 0.0) {  // phase crossover at -180 deg
      const double gm = -20.0 * std::log10(std::abs(cur));
      if (gm > 0.0 && gm < r.gain_margin_db) {
        r.gain_margin_db = gm;
        r.gm_frequency = w;
      }
      if (gm < 0.0) r.gain_reduction_db = std::max(r.gain_reduction_db, gm);
    }
    prev = cur;
    w_prev = w;
  }
  (void)w_prev;
  return r;
}

struct Channel {
  const char* name;
  Loop loop;
};

// Horizontal axis: V''' = k dw with the motor, measured V, the PDD2 with `c.derivative`.
Loop horizontal(const Controller& c, bool pitch) {
  const Vehicle v;
  const Motor m;
  const Gains g = resolve_gains(c, v);
  const HoverLinearisation h = linearise_hover(v);
  const double pm = -model::speed_loop_pole(m, v, h.hover_speed);
  const PDD2Gains& K = pitch ? g.velocity_x : g.velocity_z;
  const double T = g.period;
  Loop l;
  l.T = T;
  l.A = Mat::Zero(4, 4);
  l.A(0, 1) = 1.0;
  l.A(1, 2) = 1.0;
  l.A(2, 3) = pitch ? h.k_x : h.k_z;
  l.A(3, 3) = -pm;
  l.B = Vec::Zero(4);
  l.B(3) = pm;
  l.C = Mat::Zero(1, 4);
  l.C(0, 0) = 1.0;
  if (g.derivative == DerivativeKind::raw) {
    l.Ac = Mat::Zero(2, 2);
    l.Ac(1, 0) = 1.0;
    l.Bc = Mat::Zero(2, 1);
    l.Bc(0, 0) = 1.0;
    l.Cc.resize(2);
    l.Cc << K.kd / T + 2.0 * K.kdd / (T * T), -K.kdd / (T * T);
    l.Dc.resize(1);
    l.Dc << -(K.kp + K.kd / T + K.kdd / (T * T));
    return l;
  }
  // xc = [f, f', V_{n-1}]; x_n = P xc + g1 V; u = -(Kp V + Kd f'_n + Kdd (wf^2 (V - f_n) -
  // 2 zeta wf f'_n)) = -((Kp + Kdd wf^2) V + cf . x_n).
  const DerivativeFilter& f = g.filter;
  const double w = f.cutoff;
  Mat P = Mat::Zero(2, 3);
  P.leftCols(2) = f.phi;
  P.col(2) = f.g0 - f.g1;
  const Eigen::RowVector2d cf(-K.kdd * w * w, K.kd - 2.0 * f.damping * w * K.kdd);
  l.Ac = Mat::Zero(3, 3);
  l.Ac.topRows(2) = P;
  l.Bc = Mat::Zero(3, 1);
  l.Bc.topRows(2) = f.g1;
  l.Bc(2, 0) = 1.0;
  l.Cc = -cf * P;
  l.Dc.resize(1);
  l.Dc << -(K.kp + K.kdd * w * w + cf.dot(f.g1));
  return l;
}

// Hover: y' = V_y, V_y' = k_y dw with the motor; altitude PD (backward difference) -> V_y P.
Loop vertical(const Controller& c) {
  const Vehicle v;
  const Motor m;
  const Gains g = resolve_gains(c, v);
  const HoverLinearisation h = linearise_hover(v);
  const double pm = -model::speed_loop_pole(m, v, h.hover_speed);
  const double T = g.period, kpv = g.velocity_y.kp, kpa = g.altitude.kp, kda = g.altitude.kd;
  Loop l;
  l.T = T;
  l.A = Mat::Zero(3, 3);
  l.A(0, 1) = 1.0;
  l.A(1, 2) = h.k_y;
  l.A(2, 2) = -pm;
  l.B = Vec::Zero(3);
  l.B(2) = pm;
  l.C = Mat::Identity(2, 3);  // y, V_y
  l.Ac = Mat::Zero(1, 1);
  l.Bc = Mat::Zero(1, 2);
  l.Bc(0, 0) = 1.0;  // remembers y
  l.Cc.resize(1);
  l.Cc << kpv * kda / T;
  l.Dc.resize(2);
  l.Dc << -kpv * (kpa + kda / T), -kpv;
  return l;
}

// Yaw: psi'' = k_yaw dw_yaw with the motor; PD with the backward difference.
Loop yaw(const Controller& c) {
  const Vehicle v;
  const Motor m;
  const Gains g = resolve_gains(c, v);
  const HoverLinearisation h = linearise_hover(v);
  const double pm = -model::speed_loop_pole(m, v, h.hover_speed);
  const double T = g.period;
  Loop l;
  l.T = T;
  l.A = Mat::Zero(3, 3);
  l.A(0, 1) = 1.0;
  l.A(1, 2) = h.k_yaw;
  l.A(2, 2) = -pm;
  l.B = Vec::Zero(3);
  l.B(2) = pm;
  l.C = Mat::Zero(1, 3);
  l.C(0, 0) = 1.0;
  l.Ac = Mat::Zero(1, 1);
  l.Bc = Mat::Ones(1, 1);
  l.Cc.resize(1);
  l.Cc << g.yaw.kd / T;
  l.Dc.resize(1);
  l.Dc << -(g.yaw.kp + g.yaw.kd / T);
  return l;
}

std::vector<Channel> channels(const Controller& c) {
  return {{"x (pitch)", horizontal(c, true)},
          {"z (roll)", horizontal(c, false)},
          {"vertical + altitude", vertical(c)},
          {"yaw", yaw(c)}};
}

}  // namespace margins

// The defaults (filtered derivative): every channel stable with margins a flight control engineer
// accepts (phase >= 30 deg, gain >= 6 dB); the table is printed for docs/controller.md.
TEST(SampledLoop, DefaultControllerIsStableWithMarginsInEveryChannel) {
  for (const DerivativeKind kind : {DerivativeKind::filtered, DerivativeKind::raw}) {
    Controller c;
    c.derivative = kind;
    for (const margins::Channel& ch : margins::channels(c)) {
      const margins::Result r = margins::analyse(ch.loop);
      std::printf(
          "| %s | %s | %.4f | %.1f deg at %.1f rad/s | +%.1f dB at %.1f rad/s | %s |\n",
          kind == DerivativeKind::raw ? "raw" : "filtered", ch.name, r.spectral_radius,
          r.phase_margin_deg, r.crossover, r.gain_margin_db, r.gm_frequency,
          r.gain_reduction_db > -1e8 ? (std::to_string(r.gain_reduction_db) + " dB").c_str() : "-");
      EXPECT_LT(r.spectral_radius, 1.0) << ch.name;
      EXPECT_GE(r.phase_margin_deg, 30.0) << ch.name;
      EXPECT_GE(r.gain_margin_db, 6.0) << ch.name;
    }
  }
}

// The margin computation is not vacuous: a cutoff far too low for the design (10 rad/s, below the
// ~12 rad/s crossover) leaves the horizontal loop unstable, and the margins say so.
TEST(SampledLoop, TooLowADerivativeCutoffDestabilisesTheHorizontalLoop) {
  Controller c;
  c.derivative_cutoff = 10.0;
  const margins::Result r = margins::analyse(margins::horizontal(c, true));
  EXPECT_GT(r.spectral_radius, 1.0);
  EXPECT_LT(r.phase_margin_deg, 0.0);
}

}  // namespace
}  // namespace quadmc::control
