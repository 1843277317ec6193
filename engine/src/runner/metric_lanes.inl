// The metrics' lanes as vectors, written once and included by one translation unit per
// instruction set (QUADMC_LANES_ISA = sse2, avx2, avx512; flags in engine/CMakeLists.txt), as the
// lockstep kernel is (src/flight/lockstep/kernel.inl): every lane performs the scalar code's IEEE
// operations in its order at every width (no FMA: -ffp-contract=off, and no -mfma), and a select
// is a bit-exact blend. Wide vectors need the unit's own instruction set: GCC 12 lowers a
// target_clones clone's vector compares lane by lane. No inline symbol shared with other units
// is instantiated here (the reference rows are looked up by the caller; wrap_angle is out of
// line; builtins, not <cmath>'s inline functions): one built for AVX-512 could be picked by the
// linker for baseline code.

#include <numbers>

#include "metric_lanes_body.hpp"

#ifndef QUADMC_LANES_ISA
#error "define QUADMC_LANES_ISA (sse2, avx2, avx512) before including metric_lanes.inl"
#endif

// The vectors never cross a function boundary (every helper is inlined): no ABI is involved (GCC
// warns at the end of the unit, so the warning is off for the whole file).
#pragma GCC diagnostic ignored "-Wpsabi"

namespace quadmc::runner::metric_lanes::QUADMC_LANES_ISA {
namespace {

constexpr double kNaN = __builtin_nan("");

#define QL [[gnu::always_inline]] inline

// The lanes as GCC vector extensions of B doubles: each operation below is one IEEE operation
// per lane, so width 1 (the scalar path) performs the same operations as every wider one.
template <int B>
struct Vec {
  typedef double D __attribute__((vector_size(8 * B)));
  typedef long long M __attribute__((vector_size(8 * B)));  // a compare's lanes: all ones or 0
};
template <int B>
using V = typename Vec<B>::D;
template <int B>
using M = typename Vec<B>::M;

// m ? a : b lane by lane, by bit masks (as the lockstep kernel selects: GCC 12 fails to lower
// some vector ?: in wide clones).
template <int B>
QL V<B> sel(const M<B>& m, const V<B>& a, const V<B>& b) {
  if constexpr (B == 1) {  // the scalar path: a branch-free select of doubles, not via integers
    V<B> r;
    r[0] = m[0] ? a[0] : b[0];
    return r;
  }
  return reinterpret_cast<V<B>>((reinterpret_cast<M<B>>(a) & m) | (reinterpret_cast<M<B>>(b) & ~m));
}

template <int B>
QL V<B> ld(const double* p) {
  V<B> v;
  __builtin_memcpy(&v, p, sizeof v);
  return v;
}
template <int B>
QL void put(double* p, const V<B>& v) {
  __builtin_memcpy(p, &v, sizeof v);
}
template <int B>
QL V<B> all(double a) {
  V<B> v;
  for (int l = 0; l < B; ++l) v[l] = a;
  return v;
}
// std::min(a, b) as libstdc++ writes it: (b < a) ? b : a.
template <int B>
QL V<B> vmin(const V<B>& a, const V<B>& b) {
  return sel<B>(b < a, b, a);
}

// One step's signals as vectors.
template <int B>
struct In {
  double t;
  V<B> position[3], velocity[3], euler[3], desired[3];
  V<B> w[4], cmd[4], voltage[4], current[4];
  V<B> cos_tilt, maneuvering, saturated;  // maneuvering 1 or 0; saturated 0 to 4 (exact)
};

template <int B>
QL void load(In<B>& in, const Signals& s) {
  in.t = s.t;
  for (int a = 0; a < 3; ++a) {
    in.position[a] = ld<B>(s.position + a * B);
    in.velocity[a] = ld<B>(s.velocity_inertial + a * B);
    in.euler[a] = ld<B>(s.euler + a * B);
    in.desired[a] = ld<B>(s.desired_velocity + a * B);
  }
  for (int k = 0; k < 4; ++k) {
    in.w[k] = ld<B>(s.rotor_speed + k * B);
    in.cmd[k] = ld<B>(s.rotor_speed_cmd + k * B);
    in.voltage[k] = ld<B>(s.motor_voltage + k * B);
    in.current[k] = ld<B>(s.motor_current + k * B);
  }
  in.cos_tilt = ld<B>(s.cos_tilt);
  for (int l = 0; l < B; ++l) {
    in.maneuvering[l] = s.maneuvering[l] ? 1.0 : 0.0;
    in.saturated[l] = static_cast<double>(s.voltage_saturated[l]);
  }
}

// Every lane's integrands, with the reference rows the caller looked up.
template <int B>
QL void integrands(const Setup<B>& c, const Step<B>& k, const In<B>& in, V<B> (&f)[kIntegrands]) {
  const V<B> matched = ld<B>(k.matched), missing = ld<B>(k.missing);
  const V<B> none = sel<B>(missing != 0.0, all<B>(kNaN), all<B>(0.0));
  if (k.any) {
    // The lanes' rows side by side; where every lane that has one has the same (the variants of
    // one sample share their reference), that row in every lane: a lane without a row gets
    // values the select below replaces.
    V<B> r[kReferenceStride];
    if (k.shared)
      for (std::size_t q = 1; q < kReferenceStride; ++q) r[q] = all<B>(k.shared[q]);
    else
      for (std::size_t q = 1; q < kReferenceStride; ++q)
        for (int l = 0; l < B; ++l) r[q][l] = k.row[l] ? k.row[l][q] : 0.0;
    for (int k = 0; k < 4; ++k) {
      const V<B> d = r[1 + k] - in.w[k];
      f[s_rotor1 + k] = d * d;
    }
    const V<B> px = in.position[0] - r[5], py = in.position[1] - r[6], pz = in.position[2] - r[7];
    const V<B> vx = in.velocity[0] - r[8], vy = in.velocity[1] - r[9], vz = in.velocity[2] - r[10];
    f[s_position_dev] = (px * px + py * py) + pz * pz;
    f[s_velocity_dev] = (vx * vx + vy * vy) + vz * vz;
    const V<B> dr = in.euler[0] - r[11], dq = in.euler[1] - r[12];
    f[s_roll_dev] = dr * dr;
    f[s_pitch_dev] = dq * dq;
    V<B> yaw = in.euler[2] - r[13];
    for (int l = 0; l < B; ++l)  // wrap_angle's libm call only where it is needed
      if (!(__builtin_fabs(yaw[l]) < std::numbers::pi)) yaw[l] = wrap_angle(yaw[l]);
    f[s_yaw_dev] = yaw * yaw;
    for (std::size_t j = s_rotor1; j <= s_yaw_dev; ++j) f[j] = sel<B>(matched != 0.0, f[j], none);
  } else {
    for (std::size_t j = s_rotor1; j <= s_yaw_dev; ++j) f[j] = none;
  }
  const V<B> ex = in.desired[0] - in.velocity[0], ey = in.desired[1] - in.velocity[1],
             ez = in.desired[2] - in.velocity[2];
  f[s_velocity_error] = (ex * ex + ey * ey) + ez * ez;
  const V<B> x = in.position[0], z = in.position[2];
  const V<B> dy = in.position[1] - ld<B>(c.hover_altitude);
  f[s_altitude_error] = dy * dy;
  f[s_position_error] = x * x + dy * dy + z * z;
  V<B> w2 = all<B>(0.0), p = all<B>(0.0);
  for (int k = 0; k < 4; ++k) {  // each lane's sum in the rotors' order
    w2 += in.w[k] * in.w[k];
    p += in.voltage[k] * in.current[k];
  }
  f[s_rotor_speed_sq] = w2;
  f[s_power] = p;
  f[s_saturation] = in.saturated / static_cast<double>(kRotorCount);
}

// on_start's and on_step's arithmetic after the caller's counting and row lookup (`k`).
template <int B>
QL void start_body(State<B>& st, const Setup<B>& c, const Signals& s, const Step<B>& k) {
  In<B> in;
  load(in, s);
  V<B> f[kIntegrands];
  integrands(c, k, in, f);
  for (std::size_t j = 0; j < kIntegrands; ++j) put<B>(st.f_prev[j], f[j]);
  const V<B> t = all<B>(in.t);
  put<B>(st.t_prev, t);
  put<B>(st.prev_maneuvering, in.maneuvering);
  put<B>(st.desired_position[1], ld<B>(c.hover_altitude));
  for (int a = 0; a < 3; ++a) {
    put<B>(st.vd_prev[a], in.desired[a]);
    put<B>(st.last_position[a], in.position[a]);
  }
  put<B>(st.last_yaw, in.euler[2]);
  put<B>(st.min_cos_tilt, sel<B>(t >= ld<B>(c.window_start), in.cos_tilt, all<B>(kNoTilt)));
}

template <int B>
QL void advance_body(State<B>& st, const Setup<B>& c, const Signals& s, const Step<B>& k) {
  In<B> in;
  load(in, s);
  V<B> f[kIntegrands];
  integrands(c, k, in, f);
  // The interval [t_prev, t] belongs to the windows of its left end. A sum that does not take
  // this interval keeps its bits (a select, not an added 0: -0 + 0 is +0).
  const V<B> t = all<B>(in.t);
  const V<B> t_prev = ld<B>(st.t_prev);
  const V<B> h = t - t_prev;
  const V<B> man = ld<B>(st.prev_maneuvering);
  const M<B> in_window = t_prev >= ld<B>(c.window_start);
  const M<B> in_hover = in_window & (man == 0.0) & (t_prev >= ld<B>(c.hover_start));
  const M<B> in_maneuver = in_window & (man != 0.0) & (t_prev >= ld<B>(c.maneuver_start));
  for (std::size_t j = 0; j < kIntegrands; ++j) {
    const M<B>& on = j == s_velocity_error                              ? in_maneuver
                     : (j == s_altitude_error || j == s_position_error) ? in_hover
                                                                        : in_window;
    const V<B> sum = ld<B>(st.sum[j]);
    put<B>(st.sum[j], sel<B>(on, sum + 0.5 * (ld<B>(st.f_prev[j]) + f[j]) * h, sum));
    put<B>(st.f_prev[j], f[j]);
  }
  const V<B> hover = ld<B>(st.hover_time), maneuver = ld<B>(st.maneuver_time),
             total = ld<B>(st.total_time);
  put<B>(st.hover_time, sel<B>(in_hover, hover + h, hover));
  put<B>(st.maneuver_time, sel<B>(in_maneuver, maneuver + h, maneuver));
  put<B>(st.total_time, sel<B>(in_window, total + h, total));
  // acos is decreasing: the largest tilt has the smallest cosine (one acos at the end). Samples
  // (not intervals) count from the window start on.
  const V<B> lowest = ld<B>(st.min_cos_tilt);
  put<B>(st.min_cos_tilt, sel<B>(t >= ld<B>(c.window_start), vmin<B>(lowest, in.cos_tilt), lowest));
  for (int a = 0; a < 3; ++a) {
    const V<B> dp = ld<B>(st.desired_position[a]);
    const V<B> moved = dp + 0.5 * (ld<B>(st.vd_prev[a]) + in.desired[a]) * h;
    put<B>(st.desired_position[a], sel<B>(man != 0.0, moved, dp));
    put<B>(st.vd_prev[a], in.desired[a]);
    put<B>(st.last_position[a], in.position[a]);
  }
  put<B>(st.t_prev, t);
  put<B>(st.prev_maneuvering, in.maneuvering);
  put<B>(st.last_yaw, in.euler[2]);
  // The sample after integrator step n = index - 1 carries the command of the update at step
  // n - n % ratio, made at the interval's left end; a new period begins when n % ratio == 0.
  // Only the updates (and periods) in the window count.
  for (int l = 0; l < B; ++l) {
    if (!in_window[l]) continue;
    if (k.period_start[l]) {
      if (st.updates[l] > 0) {
        st.saturated_updates[l] += st.period_saturated[l] ? 1 : 0;
        for (int k = 0; k < 4; ++k) {
          const double d = in.cmd[k][l] - st.last_command[k][l];
          st.command_jump_sq[l] += d * d;
        }
      }
      ++st.updates[l];
      st.period_saturated[l] = false;
      for (int k = 0; k < 4; ++k) st.last_command[k][l] = in.cmd[k][l];
    }
    st.period_saturated[l] = st.period_saturated[l] || in.saturated[l] > 0.0;
  }
}

}  // namespace

#define QL_ENTRY(B)                                                                   \
  void start(State<B>& st, const Setup<B>& c, const Signals& s, const Step<B>& k) {   \
    start_body(st, c, s, k);                                                          \
  }                                                                                   \
  void advance(State<B>& st, const Setup<B>& c, const Signals& s, const Step<B>& k) { \
    advance_body(st, c, s, k);                                                        \
  }
QL_ENTRY(1)
QL_ENTRY(2)
QL_ENTRY(4)
QL_ENTRY(8)
#undef QL_ENTRY

}  // namespace quadmc::runner::metric_lanes::QUADMC_LANES_ISA
