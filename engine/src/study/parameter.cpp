#include "quadmc/study/parameter.hpp"

#include <cmath>

namespace quadmc::study {

using nlohmann::json;

namespace {

std::string num(double x) {
  return json(x).dump();
}

std::string list(const std::vector<json>& values) {
  std::string s;
  for (const auto& v : values) {
    std::string e = v.dump();
    if (e.size() > 40) e = e.substr(0, 37) + "...";
    s += (s.empty() ? "" : ", ") + e;
  }
  return "[" + s + "]";
}

}  // namespace

bool ParameterSpec::reports_index() const {
  if (kind != ParameterKind::grid && kind != ParameterKind::choice) return false;
  for (const auto& v : values)
    if (!v.is_number()) return true;
  return false;
}

json ParameterSpec::json_value(double v) const {
  if (reports_index()) return values.at(static_cast<std::size_t>(v));
  if (kind == ParameterKind::integer) return static_cast<std::int64_t>(v);
  return v;
}

std::string ParameterSpec::describe() const {
  std::string d = name + " (" + pointer + "): ";
  switch (kind) {
    case ParameterKind::grid:
      return d + "grid of " + std::to_string(values.size()) + " " + list(values);
    case ParameterKind::uniform: {
      const auto& u = std::get<random::Uniform>(distribution);
      return d + "uniform [" + num(u.lower) + ", " + num(u.upper) + ")";
    }
    case ParameterKind::normal: {
      const auto& n = std::get<random::Normal>(distribution);
      d += "normal(mean " + num(n.mean) + ", sd " + num(n.sd) + ")";
      if (std::isfinite(n.lower) || std::isfinite(n.upper))
        d += " truncated to [" + (std::isfinite(n.lower) ? num(n.lower) : "-inf") + ", " +
             (std::isfinite(n.upper) ? num(n.upper) : "inf") + "] by inversion";
      return d;
    }
    case ParameterKind::lognormal: {
      const auto& l = std::get<random::LogNormal>(distribution);
      return d + "lognormal(mu " + num(l.mu) + ", sigma " + num(l.sigma) + "), median " +
             num(std::exp(l.mu));
    }
    case ParameterKind::choice: {
      const auto& c = std::get<random::Choice>(distribution);
      std::vector<json> w(c.weights.begin(), c.weights.end());
      return d + "choice of " + list(values) + " weights " + list(w) +
             (reports_index() ? " (reported as the index)" : "");
    }
    case ParameterKind::integer: {
      const auto& i = std::get<random::IntegerUniform>(distribution);
      return d + "integer uniform {" + std::to_string(i.lower) + ", ..., " +
             std::to_string(i.upper) + "}";
    }
  }
  return d;
}

json ParameterSpec::to_json() const {
  json j{{"name", name}, {"pointer", pointer}};
  switch (kind) {
    case ParameterKind::grid:
      j["grid"] = values;
      break;
    case ParameterKind::uniform: {
      const auto& u = std::get<random::Uniform>(distribution);
      j["uniform"] = {{"lower", u.lower}, {"upper", u.upper}};
      break;
    }
    case ParameterKind::normal: {
      const auto& n = std::get<random::Normal>(distribution);
      json o{{"mean", n.mean}, {"sd", n.sd}};
      if (std::isfinite(n.lower)) o["lower"] = n.lower;
      if (std::isfinite(n.upper)) o["upper"] = n.upper;
      j["normal"] = o;
      break;
    }
    case ParameterKind::lognormal: {
      const auto& l = std::get<random::LogNormal>(distribution);
      j["lognormal"] = {{"mu", l.mu}, {"sigma", l.sigma}};
      break;
    }
    case ParameterKind::choice:
      j["choice"] = {{"values", values},
                     {"weights", std::get<random::Choice>(distribution).weights}};
      break;
    case ParameterKind::integer: {
      const auto& i = std::get<random::IntegerUniform>(distribution);
      j["integer"] = {{"lower", i.lower}, {"upper", i.upper}};
      break;
    }
  }
  return j;
}

}  // namespace quadmc::study
