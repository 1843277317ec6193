#include "quadmc/flight/ground.hpp"

namespace quadmc::flight {

Contact apply_ground_contact(GroundState& g, model::StateVector& x) {
  namespace idx = model::idx;
  const double y = x[idx::position + 1];
  if (!g.on_ground) return y <= 0.0 ? Contact::touched_down : Contact::airborne;
  if (y > 0.0) {
    g.on_ground = false;
    return Contact::lifted_off;
  }
  // Held: position, velocity, attitude and body rates back to the resting pose; the rotor
  // speeds (the only state the ground does not constrain) keep the step's values.
  x.head<idx::rotor_speed>() = g.rest_pose.head<idx::rotor_speed>();
  return Contact::on_ground;
}

}  // namespace quadmc::flight
