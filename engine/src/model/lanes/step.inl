// The state projected back onto its constraints after an integrator step: the quaternion
// renormalised with qw >= 0 (|q| over [w, x, y, z] as Eigen reduces a 4-segment, q divided by
// w < 0 ? -n : n, as a product with the reciprocal) and the rotor speeds clipped at 0.
template <int B>
QUADMC_LANE void project(StateLanes<B>& x) {
  Real<B>* q = x.x + 6;
  const Real<B> n = sqrt((q[0] * q[0] + q[2] * q[2]) + (q[1] * q[1] + q[3] * q[3]));
  const Real<B> dn = sel(lt(q[0], 0.0), -n, n);
  const Real<B> inv_dn = 1.0 / dn;
  for (int i = 0; i < 4; ++i) q[i] = q[i] * inv_dn;
  for (int r = 0; r < 4; ++r) x.x[13 + r] = max0(x.x[13 + r]);
}

// check_divergence's quick pass (divergence.cpp): a finite state, |V|^2, |Omega|^2 and |xi|^2
// under quick_limit_sq, and R(1, 1) >= 0. A lane that passes would get Status::ok; for any
// other the caller runs check_divergence itself.
template <int B>
QUADMC_LANE Real<B> quick_pass(const StateLanes<B>& x, const Rot<B>& R, const double* limit_sq) {
  Mask<B> fine = ge(R.r[1][1], 0.0);
  for (int i = 0; i < 17; ++i) fine = fine & eq(x.x[i] - x.x[i], 0.0);  // inf - inf, NaN: NaN
  const int vector_at[3] = {3, 10, 0};                                  // V, Omega, xi
  for (int v = 0; v < 3; ++v) {
    const Real<B>* a = x.x + vector_at[v];
    Real<B> limit;
    load(limit_sq + v * B, limit);
    fine = fine & lt((a[0] * a[0] + a[1] * a[1]) + a[2] * a[2], limit);
  }
  return sel(fine, 1.0, bc<B>(0.0));
}

// What the loop reads after a step, from the projected state x: the state, its rotation, the
// inertial velocity R v (as Eigen multiplies, lane.inl), the Euler angles, the quick divergence
// pass and the motors' voltages and currents at the new state.
template <int B>
QUADMC_LANE void report(const Consts& k, const ConstLanes<B>& c, const StateLanes<B>& x,
                        const Held<B>& u, const StepIO& io) {
  const Real<B>* q = x.x + 6;
  const Rot<B> R = rotation(q[0], q[1], q[2], q[3]);
  for (int i = 0; i < 17; ++i) store(io.x + i * B, x.x[i]);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) store(io.rotation + (3 * i + j) * B, R.r[i][j]);
  const Real<B>* V = x.x + 3;
  store(io.velocity_inertial + 0 * B, (R.r[0][0] * V[0] + R.r[0][1] * V[1]) + R.r[0][2] * V[2]);
  store(io.velocity_inertial + 1 * B, (R.r[1][0] * V[0] + R.r[1][1] * V[1]) + R.r[1][2] * V[2]);
  store(io.velocity_inertial + 2 * B, R.r[2][0] * V[0] + (R.r[2][1] * V[1] + R.r[2][2] * V[2]));
  double r[5][B];
  store(r[0], R.r[1][0]);
  store(r[1], R.r[1][2]);
  store(r[2], R.r[1][1]);
  store(r[3], R.r[2][0]);
  store(r[4], R.r[0][0]);
  model::euler_lanes<B>(r[0], r[1], r[2], r[3], r[4], io.euler, io.euler + B, io.euler + 2 * B);
  store(io.fine, quick_pass(x, R, io.limit_sq));
  for (int m = 0; m < 4; ++m) {
    const MotorLanes<B> out = motor(k, c, x.x[13 + m], u.command[m]);
    store(io.motor + m * B, out.voltage);
    store(io.motor + (4 + m) * B, out.current);
  }
}

// One classical RK4 step (the stages' times t, t + h/2, t + h/2, t + h; the sum
// x + h/6 (k1 + 2 k2 + 2 k3 + k4) as Eigen associates it), projected and reported.
template <int B>
[[gnu::flatten]] void step(const Consts& k, const StepIO& io) {
  StateLanes<B> x, k1, k2, k3, k4, tmp;
  Real<B> profile, gust[3];
  const ConstLanes<B> c = lanes_of<B>(k);
  const Held<B> u = held_of<B>(io.command, io.turbulence, io.factors);
  for (int i = 0; i < 17; ++i) load(io.x + i * B, x.x[i]);
  load(io.profile, profile);
  for (int i = 0; i < 3; ++i) load(io.gust + i * B, gust[i]);
  const double h = io.h;
  const double hh = 0.5 * h;
  derivative(k, c, u, gust[0], x, &profile, k1);
  for (int i = 0; i < 17; ++i) tmp.x[i] = x.x[i] + hh * k1.x[i];
  derivative(k, c, u, gust[1], tmp, static_cast<const Real<B>*>(nullptr), k2);
  for (int i = 0; i < 17; ++i) tmp.x[i] = x.x[i] + hh * k2.x[i];
  derivative(k, c, u, gust[1], tmp, static_cast<const Real<B>*>(nullptr), k3);
  for (int i = 0; i < 17; ++i) tmp.x[i] = x.x[i] + h * k3.x[i];
  derivative(k, c, u, gust[2], tmp, static_cast<const Real<B>*>(nullptr), k4);
  const double h6 = h / 6.0;
  for (int i = 0; i < 17; ++i)
    x.x[i] = x.x[i] + h6 * (((k1.x[i] + 2.0 * k2.x[i]) + 2.0 * k3.x[i]) + k4.x[i]);
  project(x);
  report(k, c, x, u, io);
}

// The state an integrator of its own left in io.x (dopri5), projected and reported as step does.
template <int B>
void finish(const Consts& k, const StepIO& io) {
  StateLanes<B> x;
  const ConstLanes<B> c = lanes_of<B>(k);
  const Held<B> u = held_of<B>(io.command, io.turbulence, io.factors);
  for (int i = 0; i < 17; ++i) load(io.x + i * B, x.x[i]);
  project(x);
  report(k, c, x, u, io);
}

// The right-hand side on its own (RhsIO).
template <int B>
void rhs(const Consts& k, const RhsIO& io) {
  StateLanes<B> x, d;
  Real<B> gust;
  const ConstLanes<B> c = lanes_of<B>(k);
  const Held<B> u = held_of<B>(io.command, io.turbulence, io.factors);
  for (int i = 0; i < 17; ++i) load(io.x + i * B, x.x[i]);
  load(io.gust, gust);
  RhsOutputs<B> out;
  derivative(k, c, u, gust, x, static_cast<const Real<B>*>(nullptr), d,
             io.outputs ? &out : nullptr);
  for (int i = 0; i < 17; ++i) store(io.dx + i * B, d.x[i]);
  if (!io.outputs) return;
  const Real<B>* q[5] = {out.force, out.torque, out.wind, out.voltage, out.current};
  const int n[5] = {3, 3, 3, 4, 4};
  double* o = io.outputs;
  for (int g = 0; g < 5; ++g)
    for (int i = 0; i < n[g]; ++i, o += B) store(o, q[g][i]);
}

// The motors on their own (MotorIO).
template <int B>
void motors(const Consts& k, const MotorIO& io) {
  const ConstLanes<B> c = lanes_of<B>(k);
  Real<B> w, wc;
  load(io.speed, w);
  load(io.command, wc);
  const MotorLanes<B> p = motor(k, c, w, wc);
  store(io.voltage, p.voltage);
  store(io.current, p.current);
  store(io.accel, p.accel);
  store(io.saturated, sel(p.saturated, 1.0, bc<B>(0.0)));
}

template <int B>
void profile(const Consts& k, const double* y, double* out) {
  Real<B> yl, y0, p;
  load(y, yl);
  load(k.profile_ref_altitude, y0);
  load(k.profile_exponent, p);
  store(out, profile_factor(yl, y0, p));
}
