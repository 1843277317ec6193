// A sample's parameter values and patched config (study.hpp).
#include <stdexcept>

#include "quadmc/study/study.hpp"

namespace quadmc::study {

using nlohmann::json;

namespace {
void check_sample(const Study& s, std::uint64_t sample) {
  if (sample >= s.sample_count())
    throw std::out_of_range("sample " + std::to_string(sample) + " of a study with " +
                            std::to_string(s.sample_count()) + " samples");
}
}  // namespace

std::vector<double> unit_point(const Study& s, std::uint64_t sample) {
  check_sample(s, sample);
  std::vector<double> u(s.random_parameters.size());
  if (u.empty()) return u;
  if (s.design->kind() == DesignKind::random)
    s.design->random_point(sample, u);
  else
    s.design->point(sample % s.design_rows(), u);
  return u;
}

std::vector<double> sample_values(const Study& s, std::uint64_t sample) {
  check_sample(s, sample);
  std::vector<double> out(s.parameters.size(), 0.0);
  const std::uint64_t rows = s.design_rows();
  std::uint64_t g = sample / rows;
  // Mixed radix, the last grid parameter fastest (the first listed is slowest).
  for (std::size_t i = s.grid_parameters.size(); i-- > 0;) {
    const auto& p = s.parameters[s.grid_parameters[i]];
    const std::uint64_t n = p.values.size(), idx = g % n;
    g /= n;
    out[s.grid_parameters[i]] =
        p.reports_index() ? static_cast<double>(idx) : p.values[idx].get<double>();
  }
  const std::size_t k = s.random_parameters.size();
  if (k > 0) {
    const std::vector<double> u = unit_point(s, sample);
    for (std::size_t j = 0; j < k; ++j) {
      const auto& p = s.parameters[s.random_parameters[j]];
      const double q = random::quantile(p.distribution, u[j]);
      // A numeric choice reports the chosen value, any other choice its index.
      out[s.random_parameters[j]] = p.kind == ParameterKind::choice && !p.reports_index()
                                        ? p.values[static_cast<std::size_t>(q)].get<double>()
                                        : q;
    }
  }
  return out;
}

json config_json_for_sample(const Study& s, std::uint64_t sample) {
  const auto values = sample_values(s, sample);
  json patched = s.base_json;
  for (std::size_t i = 0; i < values.size(); ++i)
    patched[json::json_pointer(s.parameters[i].pointer)] = s.parameters[i].json_value(values[i]);
  return patched;
}

FlightConfig config_for_sample(const Study& s, std::uint64_t sample) {
  return config::from_json(config_json_for_sample(s, sample));
}

}  // namespace quadmc::study
