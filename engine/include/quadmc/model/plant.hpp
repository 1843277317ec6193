#pragma once
// A flight configuration together with what depends only on it, worked out once per flight
// (MuJoCo's split between the parameters a user gives and the constants derived from them):
// the right-hand side runs four times per RK4 step and should not redo per-configuration work.
// It refers to the configuration, which must outlive it (a temporary is refused).

#include "quadmc/config/params.hpp"
#include "quadmc/model/wind.hpp"

namespace quadmc::model {

struct Plant {
  explicit Plant(const FlightConfig& config) : cfg(config), wind(config.wind) {}
  explicit Plant(FlightConfig&&) = delete;  // would dangle

  const FlightConfig& cfg;
  MeanWind wind;  // direction and gust chain of cfg.wind
};

}  // namespace quadmc::model
