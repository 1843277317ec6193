// The discretisation argument of docs/controller.md section 5, checked: the sampled closed loop of
// one horizontal axis -- triple integrator, first-order rotor speed loop (A1's linearised pole at
// hover), zero-order hold at the control rate, backward differences for e' and e'' -- is stable
// with the default poles, and its slowest mode stays near the design. At 10 Hz it is not.
#include <complex>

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

}  // namespace
}  // namespace quadmc::control
