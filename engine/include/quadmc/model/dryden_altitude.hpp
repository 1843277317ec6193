#pragma once
// The constants of the Dryden low-altitude scales (turbulence::altitude_ft, altitude_base,
// altitude_scales_of), in a header of their own as dryden_series.hpp: the lockstep kernel works
// the scales out at its instruction set's width (engine/src/model/lanes/dryden.inl) and
// includes nothing else of the model.
//   h_ft = clamp(max(y, min_altitude) / kFoot, 0, kMaxAltitudeFt),  b = 0.177 + 0.000823 h_ft,
//   L_w = h_ft kFoot,  L_u = L_v = h_ft / b^1.2 kFoot,  sigma_u = sigma_v = sigma_w / b^0.4.

namespace quadmc::model::turbulence {

inline constexpr double kFoot = 0.3048;           // m
inline constexpr double kMaxAltitudeFt = 1000.0;  // upper end of the low-altitude model
inline constexpr double kAltitudeBase[2] = {0.177, 0.000823};  // b = [0] + [1] h_ft
inline constexpr double kAltitudeExponents[2] = {1.2, 0.4};    // of b, in L_u and sigma_u

}  // namespace quadmc::model::turbulence
