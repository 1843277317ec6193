
// turbulence::moment_integrals' series for B lanes of x [B]: every lane performs the scalar
// loop's operations, in its order, until its own stop (later iterations leave it unchanged).
// Lanes with x >= kSeriesBelow (or NaN) take the closed forms there: the caller redoes them.
template <int B>
void moments(const double* xp, double* i0p, double* i1p, double* i2p) {
  namespace ts = model::turbulence;
  Real<B> x, term = bc<B>(1.0), i0 = bc<B>(0.0), i1 = i0, i2 = i0;
  load(xp, x);
  Mask<B> on;
  for (int i = 0; i < B; ++i) on.set(i, -1);
  for (int k = 0; k < ts::kSeriesTerms; ++k) {
    const double* inv = ts::kSeriesInverse.v;  // 1 / n
    const Real<B> tx = term * x, txx = tx * x;
    i0 = sel(on, i0 + tx * inv[k + 1], i0);
    i1 = sel(on, i1 + txx * inv[k + 2], i1);
    i2 = sel(on, i2 + (txx * x) * inv[k + 3], i2);
    term = sel(on, term * ((-2.0 * x) * inv[k + 1]), term);
    const Mask<B> tiny = lt(abs(term), ts::kSeriesTermTiny);
    on = on & ~tiny;
    bool any = false;
    for (int i = 0; i < B; ++i) any = any || on.get(i) != 0;
    if (!any) break;
  }
  store(i0p, i0);
  store(i1p, i1);
  store(i2p, i2);
}

// scales()' memo: the altitude in feet (altitude_ft: std::max, then std::clamp), and where it
// moved the altitude scales afresh (altitude_scales: the base's two powers by model::pow at this
// width, then altitude_scales_of); elsewhere the memo's. alt: h_ft, Lw, Luv, sigma_w, sigma_uv.
template <int B>
QUADMC_LANE void altitude_scales(const Consts& k, const TurbulenceIO& io, Real<B>* alt) {
  namespace tb = model::turbulence;
  for (int i = 0; i < 5; ++i) load(io.altitude + i * B, alt[i]);
  Real<B> y, min_altitude, sigma_w0;
  load(io.x + 1 * B, y);  // idx::position + 1
  load(k.min_altitude, min_altitude);
  load(k.sigma_w, sigma_w0);
  const Real<B> h =
      clamp0(sel(lt(y, min_altitude), min_altitude, y) / tb::kFoot, bc<B>(tb::kMaxAltitudeFt));
  double base[B], exponent[2][B], power[2][B];
  store(base, tb::kAltitudeBase[0] + tb::kAltitudeBase[1] * h);
  for (int e = 0; e < 2; ++e) {
    for (int i = 0; i < B; ++i) exponent[e][i] = tb::kAltitudeExponents[e];
    model::pow_lanes<B>(base, exponent[e], power[e]);
  }
  Real<B> p0, p1;
  load(power[0], p0);
  load(power[1], p1);
  const Real<B> fresh[5] = {h, h * tb::kFoot, h / p0 * tb::kFoot, sigma_w0, sigma_w0 / p1};
  const Mask<B> kept = eq(alt[0], h);
  for (int i = 0; i < 5; ++i) {
    alt[i] = sel(kept, alt[i], fresh[i]);
    store(io.altitude + i * B, alt[i]);
  }
}

// The Dryden filter of B lanes (see TurbulenceIO): turbulence.cpp's scales(a, p, airspeed),
// step(s, sc, dt, normals) and inertial(s, sc, e_w), operation by operation, with model::exp and
// expm1 at the kernel's width (exp.hpp). tau_v is tau_u (scales() sets both from Luv), so step()'s
// second exp and expm1 (tau_v != tau_u, only when NaN) would repeat the first ones' operations and
// bits.
template <int B>
void turbulence(const Consts& k, const TurbulenceIO& io) {
  namespace tb = model::turbulence;
  Real<B> R[3][3], V[3], gust, profile, dir[3], min_airspeed, alt[5], n[4], st[4];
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
  altitude_scales<B>(k, io, alt);
  const Real<B>&Lw = alt[1], &Luv = alt[2], &sigma_w = alt[3], &sigma_uv = alt[4];
  // The airspeed: |R v - mean wind|, Eigen's R * v and norm (the header of this file).
  const Real<B> gp = gust * profile;
  const Real<B> rel[3] = {((R[0][0] * V[0] + R[0][1] * V[1]) + R[0][2] * V[2]) - gp * dir[0],
                          ((R[1][0] * V[0] + R[1][1] * V[1]) + R[1][2] * V[2]) - gp * dir[1],
                          (R[2][0] * V[0] + (R[2][1] * V[1] + R[2][2] * V[2])) - gp * dir[2]};
  const Real<B> airspeed = sqrt((rel[0] * rel[0] + rel[1] * rel[1]) + rel[2] * rel[2]);
  // scales(): V = std::max(airspeed, min_airspeed), tau = L / V.
  const Real<B> speed = sel(lt(airspeed, min_airspeed), min_airspeed, airspeed);
  const Real<B> tau_u = Luv / speed, tau_w = Lw / speed;
  // step(): first order, the exact OU update.
  const double dt = io.dt;
  const Real<B> arg_a = (-dt) / tau_u, arg_b = (-2.0 * dt) / tau_u;
  const Real<B> x = dt / tau_w, arg_w = -x;
  double a_in[2 * B], a_out[2 * B], e_in[B], e_out[B];  // both exps in one call
  store(a_in, arg_a);
  store(a_in + B, arg_w);
  store(e_in, arg_b);
  model::exp_lanes<2 * B>(a_in, a_out);
  model::expm1_lanes<B>(e_in, e_out);
  Real<B> au, em, aw;
  load(a_out, au);
  load(a_out + B, aw);
  load(e_out, em);
  const Real<B> bu = sqrt(-em);
  const Real<B> u = au * st[0] + bu * n[0], v = au * st[1] + bu * n[1];
  // Second order: the noise covariance's series (its closed forms where x >= kSeriesBelow).
  double xs[B], m[3][B];
  store(xs, x);
  moments<B>(xs, m[0], m[1], m[2]);
  for (int i = 0; i < B; ++i)
    if (!(xs[i] < model::turbulence::kSeriesBelow))
      model::turbulence::moment_integrals(xs[i], m[0][i], m[1][i], m[2][i]);
  Real<B> i0, i1, i2;
  load(m[0], i0);
  load(m[1], i1);
  load(m[2], i2);
  const Real<B> l11 = sqrt(i2);
  const Real<B> l21 = i1 / l11;
  const Real<B> l22 = sqrt(max0(i0 - l21 * l21));
  const Real<B> w1 = aw * (st[2] + x * st[3]) + l11 * n[2];
  const Real<B> w2 = (aw * st[3] + l21 * n[2]) + l22 * n[3];
  store(io.state + 0 * B, u);
  store(io.state + 1 * B, v);
  store(io.state + 2 * B, w1);
  store(io.state + 3 * B, w2);
  // components() and inertial(): c0 e_w + c1 (e_w.z, 0, -e_w.x) + c2 e_y.
  const double sqrt3 = __builtin_sqrt(3.0);
  const Real<B> c0 = sigma_uv * u, c1 = sigma_uv * v;
  const Real<B> c2 = sigma_w * ((1.0 - sqrt3) * w1 + sqrt3 * w2);
  store(io.turbulence + 0 * B, (c0 * dir[0] + c1 * dir[2]) + c2 * 0.0);
  store(io.turbulence + 1 * B, (c0 * dir[1] + c1 * 0.0) + c2 * 1.0);
  store(io.turbulence + 2 * B, (c0 * dir[2] + c1 * (-dir[0])) + c2 * 0.0);
}
