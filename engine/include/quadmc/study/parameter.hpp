#pragma once
// One varied parameter of a study: where it goes (a JSON pointer into the flight config) and how
// its values are chosen (a grid, or a distribution sampled by the study's design).

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "quadmc/random/distributions.hpp"

namespace quadmc::study {

enum class ParameterKind { grid, uniform, normal, lognormal, choice, integer };
inline constexpr const char* kParameterKindNames[] = {"grid",      "uniform", "normal",
                                                      "lognormal", "choice",  "integer"};

struct ParameterSpec {
  std::string name;     // column name; default: the pointer without its leading "/", "/" -> "."
  std::string pointer;  // JSON pointer into the flight config, e.g. "/vehicle/inertia/Izz"
  ParameterKind kind = ParameterKind::grid;
  std::vector<nlohmann::json> values;  // grid points, or the choices (JSON of the target's type)
  random::Distribution distribution;   // uniform, normal, lognormal, integer; choice weights

  bool is_grid() const noexcept { return kind == ParameterKind::grid; }
  // Grid and choice values that are all numbers are reported by sample_values() as themselves;
  // otherwise (strings, booleans, objects) as the 0-based index into `values`.
  bool reports_index() const;
  // The JSON written at `pointer` for a value v returned by sample_values().
  nlohmann::json json_value(double v) const;
  // One line for the plan, e.g. "wind.gusts.1.peak = /wind/gusts/1/peak ~ normal(4.5, 0.5)".
  std::string describe() const;
  // The canonical study-file form (all fields explicit).
  nlohmann::json to_json() const;
};

}  // namespace quadmc::study
