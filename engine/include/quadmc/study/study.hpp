#pragma once
// A study: what to run (base config, varied parameters, sampling design, model variants, outputs),
// parsed and validated from a study file (docs/studies.md, schemas/study.schema.json).
//
// Sample index order: the grid parameters form a Cartesian product, the first listed grid
// parameter varying slowest; every grid point gets all `rows` rows of the design, so
// sample k = grid_index * rows + row. Run id = sample * variants.size() + variant.

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "quadmc/config/json.hpp"
#include "quadmc/study/design.hpp"
#include "quadmc/study/parameter.hpp"
#include "quadmc/study/variants.hpp"

namespace quadmc::study {

using config::Issue;
using config::ValidationError;

struct OutputsSpec {
  std::vector<std::string> metrics;               // empty = all
  std::vector<std::uint64_t> trajectory_samples;  // samples whose full trajectories are kept
  int trajectory_decimation = 10;                 // keep every n-th integrator step
  double run_time_limit_s = 60;                   // wall time per run
};

struct ParseOptions {
  std::uint64_t max_runs = 100000;  // more runs need sampling.allow_large or allow_large here
  bool allow_large = false;         // e.g. from the command line's --allow-large
};

struct Study {
  std::string name, description;
  std::uint64_t seed = 0;
  nlohmann::json canonical;  // the study as run: normalised, defaults filled, dump() is stable
  FlightConfig base;         // defaults + base overrides
  nlohmann::json base_json;  // config::to_json(base), patched per sample
  std::vector<ParameterSpec> parameters;
  SamplingSpec sampling;
  std::vector<Variant> variants;
  std::size_t reference_variant = 0;
  OutputsSpec outputs;
  // Problems that do not stop the study (study-file pointers): parameters that cannot change any
  // flight, configs that will saturate their motors (checks.hpp). validate and run print them.
  std::vector<Issue> warnings;

  // Indices into `parameters`, in listed order.
  std::vector<std::size_t> grid_parameters, random_parameters;
  std::optional<Design> design;  // set when there are random parameters or replications

  std::uint64_t grid_points() const;  // product of grid sizes (1 without grid parameters)
  std::uint64_t design_rows() const;  // rows of the design per grid point
  // parse_study guarantees these fit in 64 bits (checked arithmetic, an error otherwise).
  std::uint64_t sample_count() const { return grid_points() * design_rows(); }
  std::uint64_t run_count() const { return sample_count() * variants.size(); }
  // Throws std::out_of_range listing the valid names.
  std::size_t variant_index(const std::string& name) const;
};

// Validate and build; throws ValidationError listing every issue (pointers into the study file).
Study parse_study(const nlohmann::json& j, const ParseOptions& options = {});
// Read a file: malformed JSON is reported with its line and column.
Study load_study(const std::filesystem::path& path, const ParseOptions& options = {});
// Parse JSON text with line/column errors (throws ValidationError with pointer "").
nlohmann::json parse_json_text(const std::string& text);

// The design's unit-cube point of a sample: one coordinate per random parameter, in listed order
// (empty without random parameters). Pure.
std::vector<double> unit_point(const Study& s, std::uint64_t sample);
// One value per parameter for a sample (pure). Grid/choice parameters with non-numeric values
// give the index of the value (ParameterSpec::reports_index).
std::vector<double> sample_values(const Study& s, std::uint64_t sample);
// The base config with every parameter's value written at its pointer. Throws ValidationError if
// the patched config is physically invalid.
FlightConfig config_for_sample(const Study& s, std::uint64_t sample);
// The patched config JSON (what config_for_sample reads).
nlohmann::json config_json_for_sample(const Study& s, std::uint64_t sample);

}  // namespace quadmc::study
