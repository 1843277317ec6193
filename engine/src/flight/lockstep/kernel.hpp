#pragma once
// The lockstep kernel's interface (internal to the flight module): one RK4 step of B flights of
// one configuration at once, structure-of-arrays, compiled once per instruction set
// (kernel_sse2.cpp, kernel_avx2.cpp, kernel_avx512.cpp include kernel.inl). Plain data only:
// nothing inline crosses the instruction-set boundary (see kernel.inl).

namespace quadmc::flight::lockstep {

// Most lanes a kernel has (AVX-512: 8 doubles).
inline constexpr int kMaxLanes = 8;

// What the right-hand side needs from the configuration, worked out once per batch in the order
// the scalar model (engine/src/model) computes it. Every value has one entry per lane ([lane]),
// so the lanes of a batch may fly different configurations (several samples); what changes the
// kernel's branches (ideal, feedforward) is the same in every lane of a batch.
struct Consts {
  bool ideal, feedforward;  // motor: ideal, or bldc with or without feed-forward
  // Vehicle.
  double mass[kMaxLanes], gravity[kMaxLanes], thrust_coeff[kMaxLanes];
  double arm_thrust[kMaxLanes];  // thrust_coeff * arm_length
  double drag_torque_coeff[kMaxLanes], rotor_inertia[kMaxLanes];
  double inertia[3][kMaxLanes];  // Ixx, Iyy, Izz
  // Reciprocals, multiplied where the model divides (numerics 5): 1 / mass, 1 / rotor_inertia,
  // 1 / Ixx, 1 / Iyy, 1 / Izz.
  double inv_mass[kMaxLanes], inv_rotor_inertia[kMaxLanes], inv_inertia[3][kMaxLanes];
  double drag[3][kMaxLanes];  // A_x, A_y, A_z
  // Motor (bldc unless ideal).
  double back_emf[kMaxLanes], torque_constant[kMaxLanes];
  double speed_kp[kMaxLanes], speed_kd[kMaxLanes], voltage_max[kMaxLanes];
  double inv_resistance[kMaxLanes], inv_torque_constant[kMaxLanes];
  double kr[kMaxLanes];            // torque_constant / resistance
  double inv_bldc_den[kMaxLanes];  // 1 / (rotor_inertia + kr * speed_kd)
  double ff_coeff[kMaxLanes];      // resistance * drag_torque_coeff
  // Wind.
  double pressure_coeff[kMaxLanes];
  double area_base[kMaxLanes];     // fill_base * pi * r * r
  double area_lateral[kMaxLanes];  // fill_lateral * pi * r * body_height
  double direction[3][kMaxLanes];  // MeanWind::direction()
  double profile_ref_altitude[kMaxLanes], profile_exponent[kMaxLanes];
  double min_airspeed[kMaxLanes];  // wind.turbulence.min_airspeed
  double min_altitude[kMaxLanes];  // wind.turbulence.min_altitude
  double sigma_w[kMaxLanes];       // turbulence::AltitudeScales::sigma_w (0.1 w20)
};

// State index order of model::StateVector; arrays are [index][lane], `lanes` doubles apart.
struct StepIO {
  double* x;                  // [17][B] in: state at t; out: after the step, normalised, w >= 0
  double* rotation;           // [9][B] out: rotation_of(x_out), R(i, j) at [3 i + j]
  double* euler;              // [3][B] out: euler_from_rotation(R_out): gamma, theta, psi
  double* motor;              // [8][B] out: motor_outputs(x_out, command): voltages, then currents
  double* fine;               // [B] out: 1 if check_divergence(x_out) certainly passes, else 0
  const double* limit_sq;     // [3][B] quick_limit_sq of max_speed, max_rate, max_distance
  const double* command;      // [4][B] held rotor speed commands
  const double* turbulence;   // [3][B] held turbulent wind, inertial
  const double* factors;      // [5][B] 0/1: centripetal, gyro, drag, wind, rotor_inertia
  const double* profile;      // [B] MeanWind::profile_factor at the state's altitude (first stage)
  const double* gust;         // [3][B] MeanWind::gust_speed at t, t + h/2, t + h
  double t, h;                // the same in every lane
  double* velocity_inertial;  // [3][B] out: R_out * velocity_body(x_out) as Eigen multiplies
};

using StepFn = void (*)(const Consts&, const StepIO&);

// The Dryden filter over one step of length dt, as the scalar loop calls it: the airspeed
// |R v - gust profile e_w|, turbulence::scales(p, altitude, airspeed, memo) with the memo of the
// altitude scales, step() and inertial().
struct TurbulenceIO {
  const double* x;         // [17][B] state at t
  const double* rotation;  // [9][B] its rotation
  const double* gust;      // [B] MeanWind::gust_speed(t)
  const double* profile;   // [B] MeanWind::profile_factor at the state's altitude
  double* altitude;        // [5][B] in/out: the memo, turbulence::AltitudeScales h_ft, Lw, Luv,
                           // sigma_w, sigma_uv, worked out afresh where h_ft moved
  const double* normals;   // [4][B] the step's draws (turbulence::draw_normals)
  double* state;           // [4][B] turbulence::State u, v, w1, w2: in at t, out at t + dt
  double* turbulence;      // [3][B] out: turbulence::inertial, the wind held over the step
  double dt;
};
using TurbulenceFn = void (*)(const Consts&, const TurbulenceIO&);
// MeanWind::profile_factor of B altitudes y [B] into out [B], each lane with its own y0 and p
// (the kernel's own first-stage profile, for the turbulence and StepIO::profile).
using ProfileFn = void (*)(const Consts&, const double* y, double* out);
// turbulence::moment_integrals of B lanes x [B] into i0, i1, i2 [B], right in every lane with
// x < turbulence::kSeriesBelow (the series); the others are the caller's to work out. The
// filter's series, on its own for its test.
using MomentsFn = void (*)(const double* x, double* i0, double* i1, double* i2);
// One instruction set's functions at one width (all null when there is none).
struct Kernel {
  StepFn step = nullptr;
  ProfileFn profile = nullptr;
  MomentsFn moments = nullptr;
  TurbulenceFn turbulence = nullptr;
};

// Lane widths each instruction set is compiled for.
inline constexpr int kWidths[] = {1, 2, 4, 8};

namespace sse2 {
Kernel kernel(int lanes);
}
namespace avx2 {
Kernel kernel(int lanes);
}
namespace avx512 {
Kernel kernel(int lanes);
}

}  // namespace quadmc::flight::lockstep
