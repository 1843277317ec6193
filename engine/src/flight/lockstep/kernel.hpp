#pragma once
// The lockstep kernel's interface (internal to the flight module): one RK4 step of B flights of
// one configuration at once, structure-of-arrays, compiled once per instruction set
// (kernel_sse2.cpp, kernel_avx2.cpp, kernel_avx512.cpp include kernel.inl). Plain data only:
// nothing inline crosses the instruction-set boundary (see kernel.inl).

namespace quadmc::flight::lockstep {

// What the right-hand side needs from the configuration, worked out once per batch in the order
// the scalar model (engine/src/model) computes it.
struct Consts {
  // Vehicle.
  double mass, gravity, thrust_coeff, arm_thrust;  // arm_thrust = thrust_coeff * arm_length
  double drag_torque_coeff, rotor_inertia;
  double inertia[3];  // Ixx, Iyy, Izz
  double drag[3];     // A_x, A_y, A_z
  // Motor (bldc unless ideal).
  bool ideal, feedforward;
  double back_emf, resistance, torque_constant, speed_kp, speed_kd, voltage_max;
  double kr;        // torque_constant / resistance
  double bldc_den;  // rotor_inertia + kr * speed_kd
  double ff_coeff;  // resistance * drag_torque_coeff
  // Wind.
  double pressure_coeff;
  double area_base;     // fill_base * pi * r * r
  double area_lateral;  // fill_lateral * pi * r * body_height
  double direction[3];  // MeanWind::direction()
  double profile_ref_altitude, profile_exponent;
  double (*pow)(double, double);  // the scalar path's std::pow, called lane by lane
};

// State index order of model::StateVector; arrays are [index][lane], `lanes` doubles apart.
struct StepIO {
  double* x;                 // [17][B] in: state at t; out: after the step, normalised, w >= 0
  double* rotation;          // [9][B] out: rotation_of(x_out), R(i, j) at [3 i + j]
  const double* command;     // [4][B] held rotor speed commands
  const double* turbulence;  // [3][B] held turbulent wind, inertial
  const double* factors;     // [5][B] 0/1: centripetal, gyro, drag, wind, rotor_inertia
  const double* profile;     // [B] MeanWind::profile_factor at the state's altitude (first stage)
  double t, h;
  double gust[3];  // MeanWind::gust_speed at t, t + h/2, t + h
};

using StepFn = void (*)(const Consts&, const StepIO&);

// Lane widths each instruction set is compiled for.
inline constexpr int kWidths[] = {1, 2, 4, 8};

namespace sse2 {
StepFn step_function(int lanes);
}
namespace avx2 {
StepFn step_function(int lanes);
}
namespace avx512 {
StepFn step_function(int lanes);
}

}  // namespace quadmc::flight::lockstep
