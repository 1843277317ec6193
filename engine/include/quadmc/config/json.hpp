#pragma once
// The one JSON (de)serializer of the parameter structs in params.hpp (Drake's one serializer per
// config struct). Keys are the C++ field names, values in SI units, enums as strings.
// Reading starts from a base (the paper's defaults unless given), applies what the JSON gives, and
// collects every problem as an Issue naming its JSON pointer: unknown keys (with the closest valid
// key), wrong types, and physically impossible values (check()).

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "quadmc/config/params.hpp"

namespace quadmc::config {

// One validation problem: where (JSON pointer) and what (value found, what was expected).
struct Issue {
  std::string pointer;
  std::string message;
  bool operator==(const Issue&) const = default;
};

// Thrown with every issue found, not only the first; what() lists them one per line.
class ValidationError : public std::runtime_error {
 public:
  explicit ValidationError(std::vector<Issue> issues);
  std::vector<Issue> issues;
};

// "pointer: message" lines.
std::string format_issues(const std::vector<Issue>& issues);
// RFC 6901 escaping of one reference token ("~" -> "~0", "/" -> "~1").
std::string escape_pointer_token(std::string_view token);
// The candidate nearest to `key` by edit distance (first one on ties); empty if none.
std::string closest_key(std::string_view key, const std::vector<std::string>& candidates);
// The JSON value, shortened for messages.
std::string brief(const nlohmann::json& value);

// Every field, always (a config written by to_json reads back to the identical config).
nlohmann::json to_json(const FlightConfig& cfg);
nlohmann::json to_json(const Factors& f);

// Read `j` over `base`. Problems are appended to `issues`, their pointers prefixed by `prefix`
// (e.g. "/base" when the config sits in a study file). Arrays replace the base's array; elements
// of a variable-length list (gusts, sines) start from the element struct's defaults.
// `vehicle.preset` and `motor.preset` name a preset (presets.hpp) that fills its sections first;
// the fields given beside it override. to_json never writes a preset: it writes the values.
FlightConfig read_flight_config(const nlohmann::json& j, std::vector<Issue>& issues,
                                const std::string& prefix = "", const FlightConfig& base = {});
Factors read_factors(const nlohmann::json& j, std::vector<Issue>& issues,
                     const std::string& prefix = "", const Factors& base = {});

// Physical validity: positive mass, inertias, arm length, step, rates, durations; the integrator
// step no longer than the control period, and the period an integer multiple of the step.
void check(const FlightConfig& cfg, std::vector<Issue>& issues, const std::string& prefix = "");

// Throwing forms: read, check, and throw ValidationError if anything is wrong.
FlightConfig from_json(const nlohmann::json& j, const FlightConfig& base = {});
Factors factors_from_json(const nlohmann::json& j);

// Enum names as written in JSON.
std::string to_string(MotorModel m);
std::string to_string(IntegratorKind k);

}  // namespace quadmc::config
