#include "quadmc/model/rotors.hpp"

#include <cmath>

namespace quadmc::model {

std::array<RotorGeometry, kRotors> rotor_layout(const Vehicle& v) {
  const double l = v.arm_length;
  return {RotorGeometry{{-l, 0.0, 0.0}, +1.0}, RotorGeometry{{0.0, 0.0, +l}, -1.0},
          RotorGeometry{{+l, 0.0, 0.0}, +1.0}, RotorGeometry{{0.0, 0.0, -l}, -1.0}};
}

double hover_speed(const Vehicle& v) {
  return std::sqrt(v.mass * v.gravity / (4.0 * v.thrust_coeff));
}

}  // namespace quadmc::model
