#pragma once
// Ground contact (MODEL.md section 7): the flight starts at rest on flat ground y = 0. While the
// vehicle is on the ground and the step would take it to y <= 0 (net vertical force not lifting
// it), the rigid body is put back at rest at its ground pose: no penetration, no bounce; the
// rotors keep spinning up. The first step that ends above the ground is the lift-off; touching
// the ground (y <= 0) after lift-off is a crash.

#include "quadmc/model/state.hpp"

namespace quadmc::flight {

enum class Contact { on_ground, lifted_off, airborne, touched_down };

struct GroundState {
  bool on_ground = true;
  model::StateVector rest_pose = model::initial_state();  // rigid-body pose held on the ground
};

// The contact at altitude y after a step (lift-off recorded in g), then, for Contact::on_ground
// only, the hold of the state x at the rest pose (the flight loop reads only y until then).
Contact ground_contact(GroundState& g, double y);
void hold_on_ground(const GroundState& g, model::StateVector& x);

}  // namespace quadmc::flight
