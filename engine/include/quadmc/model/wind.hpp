#pragma once
// Systematic wind, MODEL.md section 5 and section 3 (eq 10-12, 18-19).
// Gusts (eq 18): before the first step the speed is V_w0; during step (t0, Vm, d) it moves from
// the speed before the step, V0, along V0 + (Vm - V0)/2 (1 - cos(pi (t - t0)/d)); after it, it
// holds Vm until the next step. Steps are taken in order of start time (non-decreasing); the
// speed is clipped to [0, max_speed] and each step starts from the clipped speed.
// Altitude profile (eq 19): V(t, y) = V_gust(t) (max(y, 0)/y0)^p.
// Direction e_w = [cos psi_w, 0, -sin psi_w] (horizontal, measured like yaw).
// Force: F = A_q S_e |v|^2 v/|v| (inertial), with S_e = beta pi r^2 c + alpha pi r h sqrt(1 - c^2),
// c = |n . v/|v||, n = R_t e_y the rotor axis, rotated into the body by R_t^T: the kernel's
// (engine/src/model/lanes/rhs.inl, wind_force()).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "quadmc/config/params.hpp"

namespace quadmc::model {

// The mean wind of one configuration, with what depends only on it worked out once: the
// direction and the speed each gust step starts from (the chain of eq 18). The right-hand side
// evaluates the wind four times per RK4 step; this leaves it one cosine (inside a step) and one
// power (the profile) per evaluation. The free functions below are the same computation.
class MeanWind {
 public:
  explicit MeanWind(const Wind& w);
  double gust_speed(double t) const;      // eq (18) [m/s]
  double profile_factor(double y) const;  // eq (19)
  const Eigen::Vector3d& direction() const { return direction_; }
  Eigen::Vector3d at(double t, double y) const;  // gust * profile * e_w [m/s], inertial

 private:
  struct Step {
    GustStep gust;
    double v0;  // the chain's (clipped) speed at gust.start
  };
  std::vector<Step> steps_;
  double initial_speed_;  // clipped V_w0
  double max_speed_;
  double profile_ref_altitude_;
  double profile_exponent_;
  Eigen::Vector3d direction_;
};

// Gust speed V_gust(t) of eq (18) [m/s].
double gust_speed(const Wind& w, double t);

// Altitude factor of eq (19): (max(y, 0)/y0)^p, 0 at y <= 0.
double profile_factor(const Wind& w, double y);

// Mean wind direction e_w (inertial, unit, horizontal).
Eigen::Vector3d wind_direction(const Wind& w);

// Mean wind velocity at time t and altitude y: gust * profile * e_w [m/s], inertial.
Eigen::Vector3d mean_wind(const Wind& w, double t, double y);

}  // namespace quadmc::model
