#include "hand_loop.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace quadmc::bench {
namespace {

struct P {
  double m, g, Ixx, Iyy, Izz, l, b, d, Jr, A[3];
  double r, h, alpha, beta, Aq, p, y0, vmax, v0, dir_c, dir_s;
  const std::vector<GustStep>* gusts;
  double R, ke, kM, Umax, kp, wcmd[4], uff[4];
};

double gust(const P& p, double t) {
  double speed = std::clamp(p.v0, 0.0, p.vmax), prev_v0 = speed;
  const GustStep* prev = nullptr;
  auto step = [](const GustStep& s, double v0, double tt) {
    if (tt >= s.start + s.duration) return s.peak;
    return v0 +
           0.5 * (s.peak - v0) * (1.0 - std::cos(std::numbers::pi * (tt - s.start) / s.duration));
  };
  for (const auto& s : *p.gusts) {
    if (t < s.start) break;
    const double v0 = prev ? std::clamp(step(*prev, prev_v0, s.start), 0.0, p.vmax) : speed;
    speed = std::clamp(step(s, v0, t), 0.0, p.vmax);
    prev = &s;
    prev_v0 = v0;
  }
  return speed;
}

// x: pos[3] vel[3] q[4] om[3] w[4]
void rhs(const P& p, double t, const double* x, double* dx) {
  const double qw = x[6], qx = x[7], qy = x[8], qz = x[9];
  const double n2 = qw * qw + qx * qx + qy * qy + qz * qz, s = 2.0 / n2;
  const double R[9] = {
      1 - s * (qy * qy + qz * qz), s * (qx * qy - qz * qw),     s * (qx * qz + qy * qw),
      s * (qx * qy + qz * qw),     1 - s * (qx * qx + qz * qz), s * (qy * qz - qx * qw),
      s * (qx * qz - qy * qw),     s * (qy * qz + qx * qw),     1 - s * (qx * qx + qy * qy)};
  const double* V = x + 3;
  const double* O = x + 10;
  const double* w = x + 13;
  double wdot[4], sumw2 = 0;
  for (int k = 0; k < 4; ++k) {
    const double kr = p.kM / p.R;
    double U = p.uff[k] + p.kp * (p.wcmd[k] - w[k]);
    U = std::clamp(U, 0.0, p.Umax);
    wdot[k] = (kr * (U - p.ke * w[k]) - p.d * w[k] * std::abs(w[k])) / p.Jr;
    sumw2 += w[k] * w[k];
  }
  // Forces in the body frame: gravity R^T [0,-mg,0], thrust, drag, wind R^T F_w.
  double F[3] = {-p.m * p.g * R[3], p.b * sumw2 - p.m * p.g * R[4], -p.m * p.g * R[5]};
  for (int i = 0; i < 3; ++i) F[i] -= p.A[i] * std::abs(V[i]) * V[i];
  const double y = x[1];
  const double prof = y > 0 ? std::pow(y / p.y0, p.p) : 0.0;
  const double sp = gust(p, t) * prof;
  if (sp > 0) {
    const double e[3] = {p.dir_c, 0.0, -p.dir_s};
    const double c = std::min(std::abs(R[1] * e[0] + R[4] * e[1] + R[7] * e[2]), 1.0);
    const double Se = p.beta * std::numbers::pi * p.r * p.r * c +
                      p.alpha * std::numbers::pi * p.r * p.h * std::sqrt(1 - c * c);
    const double f = p.Aq * Se * sp * sp;
    for (int i = 0; i < 3; ++i) F[i] += f * (R[0 + i] * e[0] + R[3 + i] * e[1] + R[6 + i] * e[2]);
  }
  // Centripetal -Om x (mV).
  F[0] -= p.m * (O[1] * V[2] - O[2] * V[1]);
  F[1] -= p.m * (O[2] * V[0] - O[0] * V[2]);
  F[2] -= p.m * (O[0] * V[1] - O[1] * V[0]);
  const double Wr = w[0] - w[1] + w[2] - w[3];
  const double M[3] = {p.b * p.l * (w[3] * w[3] - w[1] * w[1]) + p.Jr * Wr * O[2] -
                           (p.Iyy - p.Izz) * O[1] * O[2] * -1.0,
                       p.d * (w[1] * w[1] + w[3] * w[3] - w[0] * w[0] - w[2] * w[2]) -
                           (p.Ixx - p.Izz) * O[0] * O[2] * -1.0,
                       p.b * p.l * (w[2] * w[2] - w[0] * w[0]) - p.Jr * Wr * O[0] -
                           (p.Iyy - p.Ixx) * O[0] * O[1] * -1.0};
  for (int i = 0; i < 3; ++i) dx[i] = R[3 * i] * V[0] + R[3 * i + 1] * V[1] + R[3 * i + 2] * V[2];
  for (int i = 0; i < 3; ++i) dx[3 + i] = F[i] / p.m;
  dx[6] = 0.5 * (-qx * O[0] - qy * O[1] - qz * O[2]);
  dx[7] = 0.5 * (qw * O[0] + qy * O[2] - qz * O[1]);
  dx[8] = 0.5 * (qw * O[1] + qz * O[0] - qx * O[2]);
  dx[9] = 0.5 * (qw * O[2] + qx * O[1] - qy * O[0]);
  dx[10] = M[0] / p.Ixx;
  dx[11] = M[1] / p.Iyy;
  dx[12] = M[2] / p.Izz;
  for (int k = 0; k < 4; ++k) dx[13 + k] = wdot[k];
}

}  // namespace

double hand_loop(const FlightConfig& cfg, long steps) {
  const auto& v = cfg.vehicle;
  const auto& mo = cfg.motor;
  P p{v.mass,
      v.gravity,
      v.inertia.Ixx,
      v.inertia.Iyy,
      v.inertia.Izz,
      v.arm_length,
      v.thrust_coeff,
      v.drag_torque_coeff,
      v.rotor_inertia,
      {v.drag_coeff[0], v.drag_coeff[1], v.drag_coeff[2]},
      v.body_radius,
      v.body_height,
      v.fill_lateral,
      v.fill_base,
      cfg.wind.pressure_coeff,
      cfg.wind.profile_exponent,
      cfg.wind.profile_ref_altitude,
      cfg.wind.max_speed,
      cfg.wind.initial_speed,
      std::cos(cfg.wind.direction),
      std::sin(cfg.wind.direction),
      &cfg.wind.gusts,
      mo.resistance,
      mo.back_emf,
      mo.torque_constant,
      mo.voltage_max,
      mo.speed_kp,
      {},
      {}};
  const double wh = std::sqrt(v.mass * v.gravity / (4 * v.thrust_coeff));
  for (int k = 0; k < 4; ++k) {
    p.wcmd[k] = wh;  // hover: the state stays bounded (wind and drag balance)
    p.uff[k] = mo.back_emf * p.wcmd[k] +
               mo.resistance * v.drag_torque_coeff * p.wcmd[k] * p.wcmd[k] / mo.torque_constant;
  }
  double x[17] = {0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, wh, wh, wh, wh};
  const double h = cfg.integrator.dt;
  double k1[17], k2[17], k3[17], k4[17], xt[17];
  double t = 0;
  for (long i = 0; i < steps; ++i) {
    rhs(p, t, x, k1);
    for (int j = 0; j < 17; ++j) xt[j] = x[j] + 0.5 * h * k1[j];
    rhs(p, t + 0.5 * h, xt, k2);
    for (int j = 0; j < 17; ++j) xt[j] = x[j] + 0.5 * h * k2[j];
    rhs(p, t + 0.5 * h, xt, k3);
    for (int j = 0; j < 17; ++j) xt[j] = x[j] + h * k3[j];
    rhs(p, t + h, xt, k4);
    for (int j = 0; j < 17; ++j) x[j] += h / 6.0 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j]);
    const double n = std::sqrt(x[6] * x[6] + x[7] * x[7] + x[8] * x[8] + x[9] * x[9]);
    for (int j = 6; j < 10; ++j) x[j] /= n;
    t += h;
  }
  double sum = 0;
  for (double xi : x) sum += xi;
  return sum;
}

}  // namespace quadmc::bench
