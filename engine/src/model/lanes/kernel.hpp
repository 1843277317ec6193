#pragma once
// The flight model's lanes (internal to the engine): the right-hand side, one integrator step and
// the Dryden filter for B flights at once, structure-of-arrays, written once (kernel.inl) and
// compiled once per instruction set (kernel_sse2.cpp, kernel_avx2.cpp, kernel_avx512.cpp). Width 1
// of the sse2 build is the scalar path (scalar.hpp). Plain data only: nothing inline crosses the
// instruction-set boundary (see kernel.inl).

namespace quadmc::model::lanes {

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
  // Reciprocals, multiplied where the model divides: 1 / mass, 1 / rotor_inertia,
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

// The factor switches as 0/1 lanes ([kFactorCount][B]), in this order.
enum Factor { kCentripetal, kGyro, kDrag, kWind, kRotorInertia, kFactorCount };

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
  const double* factors;      // [kFactorCount][B] 0/1, in Factor's order
  const double* profile;      // [B] MeanWind::profile_factor at the state's altitude (first stage)
  const double* gust;         // [3][B] MeanWind::gust_speed at t, t + h/2, t + h
  double t, h;                // the same in every lane
  double* velocity_inertial;  // [3][B] out: R_out * velocity_body(x_out) as Eigen multiplies
};

// One RK4 step of io.x, projected (normalised quaternion, w >= 0) and reported.
using StepFn = void (*)(const Consts&, const StepIO&);
// io.x as another integrator left it (dopri5) projected and reported as StepFn does.
using FinishFn = void (*)(const Consts&, const StepIO&);

// dx/dt at one point, and optionally the algebraic quantities there.
struct RhsIO {
  const double* x;           // [17][B] state
  const double* command;     // [4][B] held rotor speed commands
  const double* turbulence;  // [3][B] held turbulent wind, inertial
  const double* factors;     // [kFactorCount][B]
  const double* gust;        // [B] MeanWind::gust_speed(t)
  double* dx;                // [17][B] out
  // [17][B] out, or null: total force (body, 3), total torque (body, 3), ambient wind (inertial,
  // 3), motor voltages (4), motor currents (4).
  double* outputs;
};
using RhsFn = void (*)(const Consts&, const RhsIO&);

// One motor law per lane at rotor speed `speed` and held command `command`.
struct MotorIO {
  const double* speed;    // [B]
  const double* command;  // [B]
  double* voltage;        // [B] out, after saturation
  double* current;        // [B] out, quasi-steady
  double* accel;          // [B] out, dw/dt
  double* saturated;      // [B] out, 1 where the speed loop's voltage was clipped, else 0
};
using MotorFn = void (*)(const Consts&, const MotorIO&);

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
  FinishFn finish = nullptr;
  RhsFn rhs = nullptr;
  MotorFn motors = nullptr;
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

}  // namespace quadmc::model::lanes
