template <int B>
struct Rot {
  Real<B> r[3][3];
};

// model::rotation_of(Quaterniond(w, x, y, z)): Eigen's toRotationMatrix() of q * (1 / |q|).
template <int B>
QUADMC_LANE Rot<B> rotation(const Real<B>& w0, const Real<B>& x0, const Real<B>& y0,
                            const Real<B>& z0) {
  const Real<B> n2 = (x0 * x0 + z0 * z0) + (y0 * y0 + w0 * w0);
  const Mask<B> pos = gt(n2, 0.0);
  const Real<B> s = 1.0 / sqrt(n2);
  const Real<B> w = sel(pos, w0 * s, w0), x = sel(pos, x0 * s, x0), y = sel(pos, y0 * s, y0),
                z = sel(pos, z0 * s, z0);
  const Real<B> tx = 2.0 * x, ty = 2.0 * y, tz = 2.0 * z;
  const Real<B> twx = tx * w, twy = ty * w, twz = tz * w;
  const Real<B> txx = tx * x, txy = ty * x, txz = tz * x;
  const Real<B> tyy = ty * y, tyz = tz * y, tzz = tz * z;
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
struct StateLanes {
  Real<B> x[17];
};

// The lanes' constants (Consts, one value per lane), loaded once per step.
template <int B>
struct ConstLanes {
  Real<B> mass, gravity, thrust_coeff, arm_thrust, drag_torque_coeff, rotor_inertia;
  Real<B> inertia[3], drag[3], inv_mass, inv_rotor_inertia, inv_inertia[3];
  Real<B> back_emf, inv_resistance, torque_constant, inv_torque_constant, speed_kp, speed_kd,
      voltage_max, kr, inv_bldc_den, ff_coeff;
  Real<B> pressure_coeff, area_base, area_lateral, direction[3], profile_ref_altitude,
      profile_exponent;
};

template <int B>
QUADMC_LANE ConstLanes<B> lanes_of(const Consts& k) {
  ConstLanes<B> c;
#define QUADMC_LOAD(name) load(k.name, c.name)
  QUADMC_LOAD(mass);
  QUADMC_LOAD(gravity);
  QUADMC_LOAD(thrust_coeff);
  QUADMC_LOAD(arm_thrust);
  QUADMC_LOAD(drag_torque_coeff);
  QUADMC_LOAD(rotor_inertia);
  QUADMC_LOAD(inv_mass);
  QUADMC_LOAD(inv_rotor_inertia);
  for (int i = 0; i < 3; ++i) {
    QUADMC_LOAD(inertia[i]);
    QUADMC_LOAD(inv_inertia[i]);
    QUADMC_LOAD(drag[i]);
    QUADMC_LOAD(direction[i]);
  }
  QUADMC_LOAD(back_emf);
  QUADMC_LOAD(inv_resistance);
  QUADMC_LOAD(torque_constant);
  QUADMC_LOAD(inv_torque_constant);
  QUADMC_LOAD(speed_kp);
  QUADMC_LOAD(speed_kd);
  QUADMC_LOAD(voltage_max);
  QUADMC_LOAD(kr);
  QUADMC_LOAD(inv_bldc_den);
  QUADMC_LOAD(ff_coeff);
  QUADMC_LOAD(pressure_coeff);
  QUADMC_LOAD(area_base);
  QUADMC_LOAD(area_lateral);
  QUADMC_LOAD(profile_ref_altitude);
  QUADMC_LOAD(profile_exponent);
#undef QUADMC_LOAD
  return c;
}

// MeanWind::profile_factor: (y / y0)^p, 0 at y <= 0.
template <int B>
QUADMC_LANE Real<B> profile_factor(const Real<B>& y, const Real<B>& y0, const Real<B>& p) {
  double ratio[B], exponent[B], power[B];
  store(ratio, y / y0);
  store(exponent, p);
  model::pow_lanes<B>(ratio, exponent, power);
  Real<B> r;
  load(power, r);
  return sel(le(y, 0.0), 0.0, r);
}

template <int B>
struct MotorLanes {
  Real<B> voltage, current, accel;
  Mask<B> saturated;  // the speed loop's voltage was clipped to [0, U_max]
};

// One rotor's motor (MODEL.md section 4, quadmc/model/motor.hpp): the bldc speed loop, or the ideal
// motor, at rotor speed w and held command wc.
template <int B>
QUADMC_LANE MotorLanes<B> motor(const Consts& k, const ConstLanes<B>& c, const Real<B>& w,
                                const Real<B>& wc) {
  if (k.ideal) {
    const Real<B> w2 = (c.drag_torque_coeff * w) * w;
    return {c.back_emf * w + ((c.ff_coeff * w) * w) * c.inv_torque_constant,
            w2 * c.inv_torque_constant, bc<B>(0.0), Mask<B>{}};
  }
  const Real<B> ff = k.feedforward
                         ? c.back_emf * wc + ((c.ff_coeff * wc) * wc) * c.inv_torque_constant
                         : bc<B>(0.0);
  const Real<B> u0 = ff + c.speed_kp * (wc - w);
  const Real<B> drag = (c.drag_torque_coeff * w) * abs(w);
  const Real<B> wd = (c.kr * (u0 - c.back_emf * w) - drag) * c.inv_bldc_den;
  const Real<B> U = u0 - c.speed_kd * wd;
  const Mask<B> in_range = ge(U, 0.0) & le(U, c.voltage_max);
  const Real<B> volt = sel(in_range, U, clamp0(U, c.voltage_max));
  const Real<B> amp = (volt - c.back_emf * w) * c.inv_resistance;
  return {volt, amp, sel(in_range, wd, (c.torque_constant * amp - drag) * c.inv_rotor_inertia),
          ~in_range};
}

// What a step holds constant (zero-order hold): the rotor speed commands, the turbulent wind
// (inertial) and the factor switches as 0/1 multipliers, so every variant runs the same
// arithmetic.
template <int B>
struct Held {
  Real<B> command[4], turbulence[3];
  Real<B> centripetal, gyro, drag, wind, rotor_inertia;
};

template <int B>
QUADMC_LANE Held<B> held_of(const double* command, const double* turbulence,
                            const double* factors) {
  Held<B> u;
  for (int r = 0; r < 4; ++r) load(command + r * B, u.command[r]);
  for (int i = 0; i < 3; ++i) load(turbulence + i * B, u.turbulence[i]);
  Real<B>* f[kFactorCount] = {&u.centripetal, &u.gyro, &u.drag, &u.wind, &u.rotor_inertia};
  for (int i = 0; i < kFactorCount; ++i) load(factors + i * B, *f[i]);
  return u;
}

// The right-hand side's algebraic quantities, for RhsIO::outputs.
template <int B>
struct RhsOutputs {
  Real<B> force[3], torque[3], wind[3], voltage[4], current[4];
};

// The ambient wind (inertial) at altitude y: gust * profile * e_w + turbulence, the profile
// (y/y0)^p, 0 at y <= 0 (`profile_at`: already known).
template <int B>
QUADMC_LANE void ambient_wind(const ConstLanes<B>& c, const Real<B>& gust, const Real<B>& y,
                              const Real<B>* turb, const Real<B>* profile_at, Real<B>* vw) {
  Real<B> profile;
  if (profile_at) {
    profile = *profile_at;
  } else {
    profile = profile_factor(y, c.profile_ref_altitude, c.profile_exponent);
  }
  const Real<B> gp = gust * profile;
  for (int i = 0; i < 3; ++i) vw[i] = gp * c.direction[i] + turb[i];
}

// The wind force (inertial) of wind vw on the rotor axis n = R e_y: A_q S_e |v| v, 0 in calm air.
template <int B>
QUADMC_LANE void wind_force(const ConstLanes<B>& c, const Rot<B>& Rm, const Real<B>* vw,
                            Real<B>* fw) {
  const auto& R = Rm.r;
  const Real<B> speed = sqrt((vw[0] * vw[0] + vw[1] * vw[1]) + vw[2] * vw[2]);
  const Mask<B> calm = eq(speed, 0.0);
  const Real<B> inv_speed = 1.0 / speed;
  const Real<B> e0 = vw[0] * inv_speed, e1 = vw[1] * inv_speed, e2 = vw[2] * inv_speed;
  const Real<B> cw = min1(abs((R[0][1] * e0 + R[1][1] * e1) + R[2][1] * e2));
  const Real<B> area = c.area_base * cw + c.area_lateral * sqrt(1.0 - cw * cw);
  const Real<B> scale = (c.pressure_coeff * area) * speed;
  for (int i = 0; i < 3; ++i) fw[i] = sel(calm, 0.0, scale * vw[i]);
}

// The body torques: the rotors' thrust and drag torques, the gyroscopic moment (G) and the
// rotors' acceleration reaction (R).
template <int B>
QUADMC_LANE void torques(const ConstLanes<B>& c, const Held<B>& u, const Real<B>* w,
                         const Real<B>* w_dot, const Real<B>* Om, Real<B>* Mt) {
  const Real<B>&G = u.gyro, &Rr = u.rotor_inertia;
  const Real<B> Wr = ((w[0] - w[1]) + w[2]) - w[3];
  const Real<B> Wr_dot = ((w_dot[0] - w_dot[1]) + w_dot[2]) - w_dot[3];
  const Real<B> s1 = w[0] * w[0], s2 = w[1] * w[1], s3 = w[2] * w[2], s4 = w[3] * w[3];
  const Real<B> rt[3] = {c.arm_thrust * (s4 - s2), c.drag_torque_coeff * (((s2 + s4) - s1) - s3),
                         c.arm_thrust * (s3 - s1)};
  const Real<B> hr = c.rotor_inertia * Wr;
  const Real<B> gy[3] = {hr * Om[2], bc<B>(0.0), (-hr) * Om[0]};
  const Real<B> ac[3] = {bc<B>(0.0), (-c.rotor_inertia) * Wr_dot, bc<B>(0.0)};
  for (int i = 0; i < 3; ++i) Mt[i] = (rt[i] + G * gy[i]) + Rr * ac[i];
}

// dx/dt of B lanes (MODEL.md sections 2-5); `gust` is every lane's MeanWind::gust_speed(t),
// `profile_at` the wind profile factor of every lane's altitude when known (else worked out),
// `out` (null: not wanted) the algebraic quantities at this point.
template <int B>
QUADMC_LANE void derivative(const Consts& k, const ConstLanes<B>& c, const Held<B>& u,
                            const Real<B>& gust, const StateLanes<B>& s, const Real<B>* profile_at,
                            StateLanes<B>& d, RhsOutputs<B>* out = nullptr) {
  const Real<B>* x = s.x;
  const Real<B>* cmd = u.command;
  const Real<B>* turb = u.turbulence;
  const Real<B>&C = u.centripetal, &D = u.drag, &W = u.wind;
  const Real<B>&qw = x[6], &qx = x[7], &qy = x[8], &qz = x[9];
  const Rot<B> Rm = rotation(qw, qx, qy, qz);
  const auto& R = Rm.r;
  const Real<B>* V = x + 3;
  const Real<B>* Om = x + 10;
  const Real<B>* w = x + 13;

  // Motors: only the rotor accelerations are needed here.
  Real<B> w_dot[4];
  for (int r = 0; r < 4; ++r) {
    const MotorLanes<B> p = motor(k, c, w[r], cmd[r]);
    w_dot[r] = p.accel;
    if (out) {
      out->voltage[r] = p.voltage;
      out->current[r] = p.current;
    }
  }

  // Forces, body frame.
  const Real<B>& m = c.mass;
  const Real<B> mg = -m * c.gravity;
  Real<B> F_G[3];
  for (int i = 0; i < 3; ++i) F_G[i] = (R[0][i] * 0.0 + R[1][i] * mg) + R[2][i] * 0.0;
  const Real<B> thrust =
      c.thrust_coeff * (((w[0] * w[0] + w[1] * w[1]) + w[2] * w[2]) + w[3] * w[3]);
  Real<B> F_drag[3];
  for (int i = 0; i < 3; ++i) F_drag[i] = -((c.drag[i] * abs(V[i])) * V[i]);
  Real<B> vw[3], fw[3];
  ambient_wind(c, gust, x[1], turb, profile_at, vw);
  wind_force(c, Rm, vw, fw);
  Real<B> F[3];
  for (int i = 0; i < 3; ++i) {
    const Real<B> F_wind = (R[0][i] * fw[0] + R[1][i] * fw[1]) + R[2][i] * fw[2];
    const Real<B> F_T = i == 1 ? thrust : bc<B>(0.0);
    F[i] = ((F_G[i] + F_T) + D * F_drag[i]) + W * F_wind;
  }

  Real<B> Mt[3];
  torques(c, u, w, w_dot, Om, Mt);

  Real<B>* dx = d.x;
  dx[0] = (R[0][0] * V[0] + R[0][1] * V[1]) + R[0][2] * V[2];
  dx[1] = (R[1][0] * V[0] + R[1][1] * V[1]) + R[1][2] * V[2];
  dx[2] = R[2][0] * V[0] + (R[2][1] * V[1] + R[2][2] * V[2]);
  const Real<B> mV[3] = {m * V[0], m * V[1], m * V[2]};
  const Real<B> cv[3] = {Om[1] * mV[2] - Om[2] * mV[1], Om[2] * mV[0] - Om[0] * mV[2],
                         Om[0] * mV[1] - Om[1] * mV[0]};
  for (int i = 0; i < 3; ++i) dx[3 + i] = (F[i] + C * (-cv[i])) * c.inv_mass;
  // q_dot = 0.5 q (x) [0, Omega] of the unnormalised q.
  const Real<B> qc[3] = {qy * Om[2] - qz * Om[1], qz * Om[0] - qx * Om[2], qx * Om[1] - qy * Om[0]};
  dx[6] = -0.5 * ((qx * Om[0] + qy * Om[1]) + qz * Om[2]);
  for (int i = 0; i < 3; ++i) dx[7 + i] = 0.5 * (qw * Om[i] + qc[i]);
  const Real<B> IOm[3] = {c.inertia[0] * Om[0], c.inertia[1] * Om[1], c.inertia[2] * Om[2]};
  const Real<B> ci[3] = {Om[1] * IOm[2] - Om[2] * IOm[1], Om[2] * IOm[0] - Om[0] * IOm[2],
                         Om[0] * IOm[1] - Om[1] * IOm[0]};
  for (int i = 0; i < 3; ++i) dx[10 + i] = (Mt[i] + C * (-ci[i])) * c.inv_inertia[i];
  for (int r = 0; r < 4; ++r) dx[13 + r] = w_dot[r];
  if (out) {
    for (int i = 0; i < 3; ++i) {
      out->force[i] = F[i] + C * (-cv[i]);
      out->torque[i] = Mt[i] + C * (-ci[i]);
      out->wind[i] = vw[i];
    }
  }
}