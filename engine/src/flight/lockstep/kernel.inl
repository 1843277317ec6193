// The lockstep RK4 kernel, written once for B lanes and included by one translation unit per
// instruction set (QUADMC_ISA = sse2, avx2, avx512; the flags are in engine/CMakeLists.txt).
//
// Bit-identity with the scalar path (model::step, model::derivative, model::rotation_of) by
// construction: every lane performs the scalar code's IEEE operations in the scalar code's
// order, including the association Eigen 3.4 uses for its small products and reductions (checked
// by tests/engine/flight/lockstep/kernel_test.cpp against the scalar functions):
//   3x3 R * v: rows 0 and 1 ((a0 + a1) + a2), row 2 (a0 + (a1 + a2)) (the packet and the scalar
//   remainder); R^T * v, dot and norm of 3-vectors: (a0 + a1) + a2; the norm of the state's
//   quaternion segment [w, x, y, z]: (w^2 + y^2) + (x^2 + z^2); Quaterniond::normalized() over the
//   coefficients [x, y, z, w]: (x^2 + z^2) + (y^2 + w^2). Where the model divides by a
//   configuration constant, |q|, |v_w| or the step's quaternion norm, both paths multiply by the
//   reciprocal (numerics 5); the constants' reciprocals are worked out once (Consts).
// No FMA (-ffp-contract=off everywhere, and no -mfma), elementwise + - * / and sqrt are IEEE
// correctly rounded on every width. The transcendental functions here, the wind profile's and the
// Dryden scales' pow, the Euler angles' atan2 and the Dryden filter's exp and expm1, are
// model::pow, atan2, exp and expm1 (quadmc/model/pow.hpp, atan2.hpp, exp.hpp), the scalar path's
// own functions, whose lanes compute the same operations at every width; the closed forms of the
// filter's noise series (turbulence::moment_integrals, rare) are the scalar path's function, called
// lane by lane.
// Branches of the scalar code are bit-mask selects. Every configuration value is a lane of its own
// (Consts), so lanes of different samples share a batch.
//
// No inline symbol shared with other translation units is instantiated here: one built with
// AVX-512 could be picked by the linker for the baseline code. The lane type and every function
// live in the instruction set's own namespace, model::pow, atan2 and exp have internal linkage;
// besides them only GCC's vector extensions, the builtins sqrt and memcpy, and the out-of-line
// turbulence::moment_integrals are used (atan2.hpp and exp.hpp call glibc for special values).

#include "kernel.hpp"
#include "quadmc/model/atan2.hpp"
#include "quadmc/model/dryden_altitude.hpp"
#include "quadmc/model/dryden_series.hpp"
#include "quadmc/model/exp.hpp"
#include "quadmc/model/pow.hpp"

#ifndef QUADMC_ISA
#error "define QUADMC_ISA (sse2, avx2, avx512) before including kernel.inl"
#endif

namespace quadmc::flight::lockstep::QUADMC_ISA {
namespace {

#define QL [[gnu::always_inline]] inline

// The lane types are GCC vector extensions, in chunks of the instruction set's register width,
// so every operation below is one vector instruction per chunk, whatever the vectoriser would
// have made of a loop over an array. With plain arrays it left the motors' selects scalar (their
// divisions moved under per-lane branches), and at SSE2 every mask built from `?:`: step<4> at
// AVX2 took 1.8x the instructions it takes now (docs/performance.md, session 9). Elementwise
// + - * / and the compares are IEEE operations per element, as in the scalar code. Chunks, not
// one vector of B lanes: GCC lowers compares and selects wider than a register lane by lane.
#if defined(__AVX512F__)
inline constexpr int kRegisterLanes = 8;
#elif defined(__AVX__)
inline constexpr int kRegisterLanes = 4;
#else
inline constexpr int kRegisterLanes = 2;
#endif

template <class T, int B>
struct Chunked {
  static constexpr int N = B < kRegisterLanes ? B : kRegisterLanes;  // lanes per chunk
  static constexpr int C = B / N;                                    // chunks
  typedef T V __attribute__((vector_size(8 * N)));
  V c[C];
  QL T get(int i) const { return c[i / N][i % N]; }
  QL void set(int i, T a) { c[i / N][i % N] = a; }
};
template <int B>
using L = Chunked<double, B>;
template <int B>
using M = Chunked<long long, B>;  // lane mask: all ones or zero

// r.c[j] = f(a.c[j], ...) for every chunk.
#define QL_CHUNKS(R, expr)                       \
  R r;                                           \
  for (int j = 0; j < r.C; ++j) r.c[j] = (expr); \
  return r

template <int B>
QL L<B> bc(double a) {
  L<B> r;
  for (int i = 0; i < B; ++i) r.set(i, a);
  return r;
}

#define QL_BINARY(op)                                 \
  template <int B>                                    \
  QL L<B> operator op(const L<B>& a, const L<B>& b) { \
    QL_CHUNKS(L<B>, a.c[j] op b.c[j]);                \
  }                                                   \
  template <int B>                                    \
  QL L<B> operator op(double a, const L<B>& b) {      \
    return bc<B>(a) op b;                             \
  }                                                   \
  template <int B>                                    \
  QL L<B> operator op(const L<B>& a, double b) {      \
    return a op bc<B>(b);                             \
  }
QL_BINARY(+)
QL_BINARY(-)
QL_BINARY(*)
QL_BINARY(/)
#undef QL_BINARY

// A compare of vectors gives -1 (all ones) or 0 per element, as a vector of long long.
#define QL_COMPARE(name, op)                   \
  template <int B>                             \
  QL M<B> name(const L<B>& a, const L<B>& b) { \
    QL_CHUNKS(M<B>, a.c[j] op b.c[j]);         \
  }                                            \
  template <int B>                             \
  QL M<B> name(const L<B>& a, double b) {      \
    return name(a, bc<B>(b));                  \
  }
QL_COMPARE(lt, <)
QL_COMPARE(le, <=)
QL_COMPARE(gt, >)
QL_COMPARE(ge, >=)
QL_COMPARE(eq, ==)
#undef QL_COMPARE

template <int B>
QL M<B> operator&(const M<B>& a, const M<B>& b) {
  QL_CHUNKS(M<B>, a.c[j] & b.c[j]);
}
template <int B>
QL M<B> operator|(const M<B>& a, const M<B>& b) {
  QL_CHUNKS(M<B>, a.c[j] | b.c[j]);
}
template <int B>
QL M<B> operator~(const M<B>& a) {
  QL_CHUNKS(M<B>, ~a.c[j]);
}

template <int B>
QL L<B> operator-(const L<B>& a) {
  QL_CHUNKS(L<B>, -a.c[j]);
}

// The bits of a lane vector as 64-bit integers, and back.
template <int B>
QL M<B> bits(const L<B>& a) {
  QL_CHUNKS(M<B>, reinterpret_cast<typename M<B>::V>(a.c[j]));
}
template <int B>
QL L<B> from_bits(const M<B>& b) {
  QL_CHUNKS(L<B>, reinterpret_cast<typename L<B>::V>(b.c[j]));
}

// m ? a : b, lane by lane, by bit masks: both sides are always computed and no lane branches.
template <int B>
QL L<B> sel(const M<B>& m, const L<B>& a, const L<B>& b) {
  return from_bits<B>((bits(a) & m) | (bits(b) & ~m));
}
template <int B>
QL L<B> sel(const M<B>& m, double a, const L<B>& b) {
  return sel(m, bc<B>(a), b);
}

// sqrt per lane, correctly rounded (-fno-math-errno: sqrtpd, no call).
template <int B>
QL L<B> sqrt(const L<B>& a) {
  L<B> r;
  for (int i = 0; i < B; ++i) r.set(i, __builtin_sqrt(a.get(i)));
  return r;
}
// fabs per lane: the sign bit cleared.
template <int B>
QL L<B> abs(const L<B>& a) {
  M<B> magnitude;
  for (int i = 0; i < B; ++i) magnitude.set(i, 0x7fffffffffffffffLL);
  return from_bits<B>(bits(a) & magnitude);
}

// std::max(a, 0.0) and std::min(a, 1.0) as libstdc++ writes them: (a < b) ? b : a, (b < a) ? b : a.
template <int B>
QL L<B> max0(const L<B>& a) {
  return sel(lt(a, 0.0), 0.0, a);
}
template <int B>
QL L<B> min1(const L<B>& a) {
  return sel(lt(bc<B>(1.0), a), 1.0, a);
}
// std::clamp(a, 0.0, hi): (a < 0) ? 0 : (hi < a) ? hi : a.
template <int B>
QL L<B> clamp0(const L<B>& a, const L<B>& hi) {
  return sel(lt(a, 0.0), 0.0, sel(lt(hi, a), hi, a));
}

template <int B>
struct Rot {
  L<B> r[3][3];
};

// model::rotation_of(Quaterniond(w, x, y, z)): Eigen's toRotationMatrix() of q * (1 / |q|).
template <int B>
QL Rot<B> rotation(const L<B>& w0, const L<B>& x0, const L<B>& y0, const L<B>& z0) {
  const L<B> n2 = (x0 * x0 + z0 * z0) + (y0 * y0 + w0 * w0);
  const M<B> pos = gt(n2, 0.0);
  const L<B> s = 1.0 / sqrt(n2);
  const L<B> w = sel(pos, w0 * s, w0), x = sel(pos, x0 * s, x0), y = sel(pos, y0 * s, y0),
             z = sel(pos, z0 * s, z0);
  const L<B> tx = 2.0 * x, ty = 2.0 * y, tz = 2.0 * z;
  const L<B> twx = tx * w, twy = ty * w, twz = tz * w;
  const L<B> txx = tx * x, txy = ty * x, txz = tz * x;
  const L<B> tyy = ty * y, tyz = tz * y, tzz = tz * z;
  Rot<B> R;
  R.r[0][0] = 1.0 - (tyy + tzz);
  R.r[0][1] = txy - twz;
  R.r[0][2] = txz + twy;
  R.r[1][0] = txy + twz;
  R.r[1][1] = 1.0 - (txx + tzz);
  R.r[1][2] = tyz - twx;
  R.r[2][0] = txz - twy;
  R.r[2][1] = tyz + twx;
  R.r[2][2] = 1.0 - (txx + tyy);
  return R;
}

template <int B>
struct Lanes {
  L<B> x[17];
};

// The lanes' constants (Consts, one value per lane), loaded once per step.
template <int B>
struct KL {
  L<B> mass, gravity, thrust_coeff, arm_thrust, drag_torque_coeff, rotor_inertia;
  L<B> inertia[3], drag[3], inv_mass, inv_rotor_inertia, inv_inertia[3];
  L<B> back_emf, inv_resistance, torque_constant, inv_torque_constant, speed_kp, speed_kd,
      voltage_max, kr, inv_bldc_den, ff_coeff;
  L<B> pressure_coeff, area_base, area_lateral, direction[3], profile_ref_altitude,
      profile_exponent;
};

template <int B>
QL void load(const double* p, L<B>& a) {
  __builtin_memcpy(a.c, p, sizeof a.c);
}

template <int B>
QL KL<B> lanes_of(const Consts& k) {
  KL<B> c;
#define QL_LOAD(name) load(k.name, c.name)
  QL_LOAD(mass);
  QL_LOAD(gravity);
  QL_LOAD(thrust_coeff);
  QL_LOAD(arm_thrust);
  QL_LOAD(drag_torque_coeff);
  QL_LOAD(rotor_inertia);
  QL_LOAD(inv_mass);
  QL_LOAD(inv_rotor_inertia);
  for (int i = 0; i < 3; ++i) {
    QL_LOAD(inertia[i]);
    QL_LOAD(inv_inertia[i]);
    QL_LOAD(drag[i]);
    QL_LOAD(direction[i]);
  }
  QL_LOAD(back_emf);
  QL_LOAD(inv_resistance);
  QL_LOAD(torque_constant);
  QL_LOAD(inv_torque_constant);
  QL_LOAD(speed_kp);
  QL_LOAD(speed_kd);
  QL_LOAD(voltage_max);
  QL_LOAD(kr);
  QL_LOAD(inv_bldc_den);
  QL_LOAD(ff_coeff);
  QL_LOAD(pressure_coeff);
  QL_LOAD(area_base);
  QL_LOAD(area_lateral);
  QL_LOAD(profile_ref_altitude);
  QL_LOAD(profile_exponent);
#undef QL_LOAD
  return c;
}

// MeanWind::profile_factor: (y / y0)^p, 0 at y <= 0.
template <int B>
QL L<B> profile_factor(const L<B>& y, const L<B>& y0, const L<B>& p) {
  double ratio[B], exponent[B], power[B];
  store(ratio, y / y0);
  store(exponent, p);
  model::pow_lanes<B>(ratio, exponent, power);
  L<B> r;
  load(power, r);
  return sel(le(y, 0.0), 0.0, r);
}

template <int B>
struct MotorLanes {
  L<B> voltage, current, accel;
};

// One rotor's motor (motor.cpp): model::bldc, or model::ideal, at rotor speed w and command wc.
template <int B>
QL MotorLanes<B> motor(const Consts& k, const KL<B>& c, const L<B>& w, const L<B>& wc) {
  if (k.ideal) {
    const L<B> w2 = (c.drag_torque_coeff * w) * w;
    return {c.back_emf * w + ((c.ff_coeff * w) * w) * c.inv_torque_constant,
            w2 * c.inv_torque_constant, bc<B>(0.0)};
  }
  const L<B> ff = k.feedforward ? c.back_emf * wc + ((c.ff_coeff * wc) * wc) * c.inv_torque_constant
                                : bc<B>(0.0);
  const L<B> u0 = ff + c.speed_kp * (wc - w);
  const L<B> drag = (c.drag_torque_coeff * w) * abs(w);
  const L<B> wd = (c.kr * (u0 - c.back_emf * w) - drag) * c.inv_bldc_den;
  const L<B> U = u0 - c.speed_kd * wd;
  const M<B> in_range = ge(U, 0.0) & le(U, c.voltage_max);
  const L<B> volt = sel(in_range, U, clamp0(U, c.voltage_max));
  const L<B> amp = (volt - c.back_emf * w) * c.inv_resistance;
  return {volt, amp, sel(in_range, wd, (c.torque_constant * amp - drag) * c.inv_rotor_inertia)};
}

// model::derivative (dynamics.cpp) for B lanes; `gust` is every lane's MeanWind::gust_speed(t).
// `profile_at`: the wind profile factor of every lane's altitude when known (else worked out).
template <int B>
QL void derivative(const Consts& k, const KL<B>& c, const L<B>* f, const L<B>& gust,
                   const Lanes<B>& s, const L<B>* cmd, const L<B>* turb, const L<B>* profile_at,
                   Lanes<B>& d) {
  const L<B>* x = s.x;
  const L<B>&C = f[0], &G = f[1], &D = f[2], &W = f[3], &Rr = f[4];
  const L<B>&qw = x[6], &qx = x[7], &qy = x[8], &qz = x[9];
  const Rot<B> Rm = rotation(qw, qx, qy, qz);
  const auto& R = Rm.r;
  const L<B>* V = x + 3;
  const L<B>* Om = x + 10;
  const L<B>* w = x + 13;

  // Motors: only the rotor accelerations are needed here.
  L<B> w_dot[4];
  for (int r = 0; r < 4; ++r) w_dot[r] = motor(k, c, w[r], cmd[r]).accel;

  // Forces, body frame.
  const L<B>& m = c.mass;
  const L<B> mg = -m * c.gravity;
  L<B> F_G[3];
  for (int i = 0; i < 3; ++i) F_G[i] = (R[0][i] * 0.0 + R[1][i] * mg) + R[2][i] * 0.0;
  const L<B> thrust = c.thrust_coeff * (((w[0] * w[0] + w[1] * w[1]) + w[2] * w[2]) + w[3] * w[3]);
  L<B> F_drag[3];
  for (int i = 0; i < 3; ++i) F_drag[i] = -((c.drag[i] * abs(V[i])) * V[i]);
  // Ambient wind: gust * profile * e_w + turbulence; profile (y/y0)^p, 0 at y <= 0.
  L<B> profile;
  if (profile_at) {
    profile = *profile_at;
  } else {
    profile = profile_factor(x[1], c.profile_ref_altitude, c.profile_exponent);
  }
  const L<B> gp = gust * profile;
  L<B> vw[3];
  for (int i = 0; i < 3; ++i) vw[i] = gp * c.direction[i] + turb[i];
  // wind_force_inertial with n = R e_y.
  const L<B> speed = sqrt((vw[0] * vw[0] + vw[1] * vw[1]) + vw[2] * vw[2]);
  const M<B> calm = eq(speed, 0.0);
  const L<B> inv_speed = 1.0 / speed;
  const L<B> e0 = vw[0] * inv_speed, e1 = vw[1] * inv_speed, e2 = vw[2] * inv_speed;
  const L<B> cw = min1(abs((R[0][1] * e0 + R[1][1] * e1) + R[2][1] * e2));
  const L<B> area = c.area_base * cw + c.area_lateral * sqrt(1.0 - cw * cw);
  const L<B> scale = (c.pressure_coeff * area) * speed;
  L<B> fw[3];
  for (int i = 0; i < 3; ++i) fw[i] = sel(calm, 0.0, scale * vw[i]);
  L<B> F[3];
  for (int i = 0; i < 3; ++i) {
    const L<B> F_wind = (R[0][i] * fw[0] + R[1][i] * fw[1]) + R[2][i] * fw[2];
    const L<B> F_T = i == 1 ? thrust : bc<B>(0.0);
    F[i] = ((F_G[i] + F_T) + D * F_drag[i]) + W * F_wind;
  }

  // Torques, body frame (rotors.cpp).
  const L<B> Wr = ((w[0] - w[1]) + w[2]) - w[3];
  const L<B> Wr_dot = ((w_dot[0] - w_dot[1]) + w_dot[2]) - w_dot[3];
  const L<B> s1 = w[0] * w[0], s2 = w[1] * w[1], s3 = w[2] * w[2], s4 = w[3] * w[3];
  const L<B> rt[3] = {c.arm_thrust * (s4 - s2), c.drag_torque_coeff * (((s2 + s4) - s1) - s3),
                      c.arm_thrust * (s3 - s1)};
  const L<B> hr = c.rotor_inertia * Wr;
  const L<B> gy[3] = {hr * Om[2], bc<B>(0.0), (-hr) * Om[0]};
  const L<B> ac[3] = {bc<B>(0.0), (-c.rotor_inertia) * Wr_dot, bc<B>(0.0)};
  L<B> Mt[3];
  for (int i = 0; i < 3; ++i) Mt[i] = (rt[i] + G * gy[i]) + Rr * ac[i];

  L<B>* dx = d.x;
  dx[0] = (R[0][0] * V[0] + R[0][1] * V[1]) + R[0][2] * V[2];
  dx[1] = (R[1][0] * V[0] + R[1][1] * V[1]) + R[1][2] * V[2];
  dx[2] = R[2][0] * V[0] + (R[2][1] * V[1] + R[2][2] * V[2]);
  const L<B> mV[3] = {m * V[0], m * V[1], m * V[2]};
  const L<B> cv[3] = {Om[1] * mV[2] - Om[2] * mV[1], Om[2] * mV[0] - Om[0] * mV[2],
                      Om[0] * mV[1] - Om[1] * mV[0]};
  for (int i = 0; i < 3; ++i) dx[3 + i] = (F[i] + C * (-cv[i])) * c.inv_mass;
  // quaternion_derivative of the unnormalised q.
  const L<B> qc[3] = {qy * Om[2] - qz * Om[1], qz * Om[0] - qx * Om[2], qx * Om[1] - qy * Om[0]};
  dx[6] = -0.5 * ((qx * Om[0] + qy * Om[1]) + qz * Om[2]);
  for (int i = 0; i < 3; ++i) dx[7 + i] = 0.5 * (qw * Om[i] + qc[i]);
  const L<B> IOm[3] = {c.inertia[0] * Om[0], c.inertia[1] * Om[1], c.inertia[2] * Om[2]};
  const L<B> ci[3] = {Om[1] * IOm[2] - Om[2] * IOm[1], Om[2] * IOm[0] - Om[0] * IOm[2],
                      Om[0] * IOm[1] - Om[1] * IOm[0]};
  for (int i = 0; i < 3; ++i) dx[10 + i] = (Mt[i] + C * (-ci[i])) * c.inv_inertia[i];
  for (int r = 0; r < 4; ++r) dx[13 + r] = w_dot[r];
}

template <int B>
QL void store(double* p, const L<B>& a) {
  __builtin_memcpy(p, a.c, sizeof a.c);
}

// model::step with RK4 (integrator.hpp rk4_step, then normalize_attitude and w >= 0), and the
// new state's rotation.
template <int B>
[[gnu::flatten]] void step(const Consts& k, const StepIO& io) {
  Lanes<B> x, k1, k2, k3, k4, tmp;
  L<B> cmd[4], turb[3], f[5], profile, gust[3];
  const KL<B> c = lanes_of<B>(k);
  for (int i = 0; i < 17; ++i) load(io.x + i * B, x.x[i]);
  for (int i = 0; i < 4; ++i) load(io.command + i * B, cmd[i]);
  for (int i = 0; i < 3; ++i) load(io.turbulence + i * B, turb[i]);
  for (int i = 0; i < 5; ++i) load(io.factors + i * B, f[i]);
  load(io.profile, profile);
  for (int i = 0; i < 3; ++i) load(io.gust + i * B, gust[i]);
  const double h = io.h;
  const double hh = 0.5 * h;
  derivative(k, c, f, gust[0], x, cmd, turb, &profile, k1);
  for (int i = 0; i < 17; ++i) tmp.x[i] = x.x[i] + hh * k1.x[i];
  derivative(k, c, f, gust[1], tmp, cmd, turb, static_cast<const L<B>*>(nullptr), k2);
  for (int i = 0; i < 17; ++i) tmp.x[i] = x.x[i] + hh * k2.x[i];
  derivative(k, c, f, gust[1], tmp, cmd, turb, static_cast<const L<B>*>(nullptr), k3);
  for (int i = 0; i < 17; ++i) tmp.x[i] = x.x[i] + h * k3.x[i];
  derivative(k, c, f, gust[2], tmp, cmd, turb, static_cast<const L<B>*>(nullptr), k4);
  const double h6 = h / 6.0;
  for (int i = 0; i < 17; ++i)
    x.x[i] = x.x[i] + h6 * (((k1.x[i] + 2.0 * k2.x[i]) + 2.0 * k3.x[i]) + k4.x[i]);
  // normalize_attitude: |q| over [w, x, y, z] as Eigen reduces a 4-segment, q /= (w < 0 ? -n : n).
  L<B>* q = x.x + 6;
  const L<B> n = sqrt((q[0] * q[0] + q[2] * q[2]) + (q[1] * q[1] + q[3] * q[3]));
  const L<B> dn = sel(lt(q[0], 0.0), -n, n);
  const L<B> inv_dn = 1.0 / dn;
  for (int i = 0; i < 4; ++i) q[i] = q[i] * inv_dn;
  for (int r = 0; r < 4; ++r) x.x[13 + r] = max0(x.x[13 + r]);
  const Rot<B> R = rotation(q[0], q[1], q[2], q[3]);
  for (int i = 0; i < 17; ++i) store(io.x + i * B, x.x[i]);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) store(io.rotation + (3 * i + j) * B, R.r[i][j]);
  // The sample's inertial velocity, R v (Eigen's R * v, the header of this file).
  const L<B>* V = x.x + 3;
  store(io.velocity_inertial + 0 * B, (R.r[0][0] * V[0] + R.r[0][1] * V[1]) + R.r[0][2] * V[2]);
  store(io.velocity_inertial + 1 * B, (R.r[1][0] * V[0] + R.r[1][1] * V[1]) + R.r[1][2] * V[2]);
  store(io.velocity_inertial + 2 * B, R.r[2][0] * V[0] + (R.r[2][1] * V[1] + R.r[2][2] * V[2]));
  // model::euler_from_rotation of the new rotation, for the observers' sample and the
  // controller's next measurement.
  {
    double r[5][B];
    store(r[0], R.r[1][0]);
    store(r[1], R.r[1][2]);
    store(r[2], R.r[1][1]);
    store(r[3], R.r[2][0]);
    store(r[4], R.r[0][0]);
    model::euler_lanes<B>(r[0], r[1], r[2], r[3], r[4], io.euler, io.euler + B, io.euler + 2 * B);
  }
  // check_divergence's quick pass (divergence.cpp): a finite state, |V|^2, |Omega|^2 and |xi|^2
  // under quick_limit_sq, and R(1, 1) >= 0. A lane that passes would get Status::ok; for any
  // other the caller runs check_divergence itself.
  M<B> fine = ge(R.r[1][1], 0.0);
  for (int i = 0; i < 17; ++i) fine = fine & eq(x.x[i] - x.x[i], 0.0);  // inf - inf, NaN: NaN
  const int vector_at[3] = {3, 10, 0};                                  // V, Omega, xi
  for (int v = 0; v < 3; ++v) {
    const L<B>* a = x.x + vector_at[v];
    L<B> limit_sq;
    load(io.limit_sq + v * B, limit_sq);
    fine = fine & lt((a[0] * a[0] + a[1] * a[1]) + a[2] * a[2], limit_sq);
  }
  store(io.fine, sel(fine, 1.0, bc<B>(0.0)));
  // model::motor_outputs at the new state, for the observers' sample.
  for (int r = 0; r < 4; ++r) {
    const MotorLanes<B> out = motor(k, c, x.x[13 + r], cmd[r]);
    store(io.motor + r * B, out.voltage);
    store(io.motor + (4 + r) * B, out.current);
  }
}

template <int B>
void profile(const Consts& k, const double* y, double* out) {
  L<B> yl, y0, p;
  load(y, yl);
  load(k.profile_ref_altitude, y0);
  load(k.profile_exponent, p);
  store(out, profile_factor(yl, y0, p));
}

// turbulence::moment_integrals' series for B lanes of x [B]: every lane performs the scalar
// loop's operations, in its order, until its own stop (later iterations leave it unchanged).
// Lanes with x >= kSeriesBelow (or NaN) take the closed forms there: the caller redoes them.
template <int B>
void moments(const double* xp, double* i0p, double* i1p, double* i2p) {
  namespace ts = model::turbulence;
  L<B> x, term = bc<B>(1.0), i0 = bc<B>(0.0), i1 = i0, i2 = i0;
  load(xp, x);
  M<B> on;
  for (int i = 0; i < B; ++i) on.set(i, -1);
  for (int k = 0; k < ts::kSeriesTerms; ++k) {
    const double* inv = ts::kSeriesInverse.v;  // 1 / n
    const L<B> tx = term * x, txx = tx * x;
    i0 = sel(on, i0 + tx * inv[k + 1], i0);
    i1 = sel(on, i1 + txx * inv[k + 2], i1);
    i2 = sel(on, i2 + (txx * x) * inv[k + 3], i2);
    term = sel(on, term * ((-2.0 * x) * inv[k + 1]), term);
    const M<B> tiny = lt(abs(term), ts::kSeriesTermTiny);
    on = on & ~tiny;
    bool any = false;
    for (int i = 0; i < B; ++i) any = any || on.get(i) != 0;
    if (!any) break;
  }
  store(i0p, i0);
  store(i1p, i1);
  store(i2p, i2);
}

// The Dryden filter of B lanes (see TurbulenceIO): turbulence.cpp's scales(a, p, airspeed),
// step(s, sc, dt, normals) and inertial(s, sc, e_w), operation by operation, with model::exp and
// expm1 at the kernel's width (exp.hpp). tau_v is tau_u (scales() sets both from Luv), so step()'s
// second exp and expm1 (tau_v != tau_u, only when NaN) would repeat the first ones' operations and
// bits.
template <int B>
void turbulence(const Consts& k, const TurbulenceIO& io) {
  namespace tb = model::turbulence;
  L<B> R[3][3], V[3], gust, profile, dir[3], min_airspeed, alt[5], n[4], st[4];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) load(io.rotation + (3 * i + j) * B, R[i][j]);
  for (int i = 0; i < 3; ++i) load(io.x + (3 + i) * B, V[i]);
  load(io.gust, gust);
  load(io.profile, profile);
  for (int i = 0; i < 3; ++i) load(k.direction[i], dir[i]);
  load(k.min_airspeed, min_airspeed);
  for (int i = 0; i < 4; ++i) {
    load(io.normals + i * B, n[i]);
    load(io.state + i * B, st[i]);
  }
  // scales()' memo: the altitude in feet (altitude_ft: std::max, then std::clamp), and where it
  // moved the altitude scales afresh (altitude_scales: the base's two powers by model::pow at this
  // width, then altitude_scales_of); elsewhere the memo's.
  for (int i = 0; i < 5; ++i) load(io.altitude + i * B, alt[i]);
  {
    L<B> y, min_altitude, sigma_w0;
    load(io.x + 1 * B, y);  // idx::position + 1
    load(k.min_altitude, min_altitude);
    load(k.sigma_w, sigma_w0);
    const L<B> h =
        clamp0(sel(lt(y, min_altitude), min_altitude, y) / tb::kFoot, bc<B>(tb::kMaxAltitudeFt));
    double base[B], exponent[2][B], power[2][B];
    store(base, tb::kAltitudeBase[0] + tb::kAltitudeBase[1] * h);
    for (int e = 0; e < 2; ++e) {
      for (int i = 0; i < B; ++i) exponent[e][i] = tb::kAltitudeExponents[e];
      model::pow_lanes<B>(base, exponent[e], power[e]);
    }
    L<B> p0, p1;
    load(power[0], p0);
    load(power[1], p1);
    const L<B> fresh[5] = {h, h * tb::kFoot, h / p0 * tb::kFoot, sigma_w0, sigma_w0 / p1};
    const M<B> kept = eq(alt[0], h);
    for (int i = 0; i < 5; ++i) {
      alt[i] = sel(kept, alt[i], fresh[i]);
      store(io.altitude + i * B, alt[i]);
    }
  }
  const L<B>&Lw = alt[1], &Luv = alt[2], &sigma_w = alt[3], &sigma_uv = alt[4];
  // The airspeed: |R v - mean wind|, Eigen's R * v and norm (the header of this file).
  const L<B> gp = gust * profile;
  const L<B> rel[3] = {((R[0][0] * V[0] + R[0][1] * V[1]) + R[0][2] * V[2]) - gp * dir[0],
                       ((R[1][0] * V[0] + R[1][1] * V[1]) + R[1][2] * V[2]) - gp * dir[1],
                       (R[2][0] * V[0] + (R[2][1] * V[1] + R[2][2] * V[2])) - gp * dir[2]};
  const L<B> airspeed = sqrt((rel[0] * rel[0] + rel[1] * rel[1]) + rel[2] * rel[2]);
  // scales(): V = std::max(airspeed, min_airspeed), tau = L / V.
  const L<B> speed = sel(lt(airspeed, min_airspeed), min_airspeed, airspeed);
  const L<B> tau_u = Luv / speed, tau_w = Lw / speed;
  // step(): first order, the exact OU update.
  const double dt = io.dt;
  const L<B> arg_a = (-dt) / tau_u, arg_b = (-2.0 * dt) / tau_u;
  const L<B> x = dt / tau_w, arg_w = -x;
  double a_in[2 * B], a_out[2 * B], e_in[B], e_out[B];  // both exps in one call
  store(a_in, arg_a);
  store(a_in + B, arg_w);
  store(e_in, arg_b);
  model::exp_lanes<2 * B>(a_in, a_out);
  model::expm1_lanes<B>(e_in, e_out);
  L<B> au, em, aw;
  load(a_out, au);
  load(a_out + B, aw);
  load(e_out, em);
  const L<B> bu = sqrt(-em);
  const L<B> u = au * st[0] + bu * n[0], v = au * st[1] + bu * n[1];
  // Second order: the noise covariance's series (its closed forms where x >= kSeriesBelow).
  double xs[B], m[3][B];
  store(xs, x);
  moments<B>(xs, m[0], m[1], m[2]);
  for (int i = 0; i < B; ++i)
    if (!(xs[i] < model::turbulence::kSeriesBelow))
      model::turbulence::moment_integrals(xs[i], m[0][i], m[1][i], m[2][i]);
  L<B> i0, i1, i2;
  load(m[0], i0);
  load(m[1], i1);
  load(m[2], i2);
  const L<B> l11 = sqrt(i2);
  const L<B> l21 = i1 / l11;
  const L<B> l22 = sqrt(max0(i0 - l21 * l21));
  const L<B> w1 = aw * (st[2] + x * st[3]) + l11 * n[2];
  const L<B> w2 = (aw * st[3] + l21 * n[2]) + l22 * n[3];
  store(io.state + 0 * B, u);
  store(io.state + 1 * B, v);
  store(io.state + 2 * B, w1);
  store(io.state + 3 * B, w2);
  // components() and inertial(): c0 e_w + c1 (e_w.z, 0, -e_w.x) + c2 e_y.
  const double sqrt3 = __builtin_sqrt(3.0);
  const L<B> c0 = sigma_uv * u, c1 = sigma_uv * v;
  const L<B> c2 = sigma_w * ((1.0 - sqrt3) * w1 + sqrt3 * w2);
  store(io.turbulence + 0 * B, (c0 * dir[0] + c1 * dir[2]) + c2 * 0.0);
  store(io.turbulence + 1 * B, (c0 * dir[1] + c1 * 0.0) + c2 * 1.0);
  store(io.turbulence + 2 * B, (c0 * dir[2] + c1 * (-dir[0])) + c2 * 0.0);
}

#undef QL_CHUNKS
#undef QL

}  // namespace

Kernel kernel(int lanes) {
  switch (lanes) {
    case 1:
      return {&step<1>, &profile<1>, &moments<1>, &turbulence<1>};
    case 2:
      return {&step<2>, &profile<2>, &moments<2>, &turbulence<2>};
    case 4:
      return {&step<4>, &profile<4>, &moments<4>, &turbulence<4>};
    case 8:
      return {&step<8>, &profile<8>, &moments<8>, &turbulence<8>};
    default:
      return {};
  }
}

}  // namespace quadmc::flight::lockstep::QUADMC_ISA
