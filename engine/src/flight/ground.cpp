#include "quadmc/flight/ground.hpp"

namespace quadmc::flight {

Contact ground_contact(GroundState& g, double y) {
  if (!g.on_ground) return y <= 0.0 ? Contact::touched_down : Contact::airborne;
  if (y > 0.0) {
    g.on_ground = false;
    return Contact::lifted_off;
  }
  return Contact::on_ground;
}

void hold_on_ground(const GroundState& g, model::StateVector& x) {
  // Position, velocity, attitude and body rates back to the resting pose; the rotor speeds (the
  // only state the ground does not constrain) keep the step's values.
  x.head<model::idx::rotor_speed>() = g.rest_pose.head<model::idx::rotor_speed>();
}

}  // namespace quadmc::flight
