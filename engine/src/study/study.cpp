#include "quadmc/study/study.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

namespace quadmc::study {

using nlohmann::json;

namespace {

constexpr std::uint64_t kSaturated = std::numeric_limits<std::uint64_t>::max();

std::uint64_t mul_sat(std::uint64_t a, std::uint64_t b) {
  if (a != 0 && b > kSaturated / a) return kSaturated;
  return a * b;
}

// Issue collector with the study file's pointer conventions.
struct Ctx {
  std::vector<Issue>& issues;
  void add(const std::string& p, std::string m) { issues.push_back({p, std::move(m)}); }
  void expected(const std::string& p, const json& j, const std::string& what) {
    add(p, "found " + config::brief(j) + ", expected " + what);
  }
  // Unknown keys of an object, with the closest valid key.
  void keys(const json& j, const std::string& p, const std::vector<std::string>& valid) {
    for (const auto& [key, value] : j.items())
      if (std::find(valid.begin(), valid.end(), key) == valid.end())
        add(p + "/" + config::escape_pointer_token(key),
            "unknown key \"" + key + "\" (did you mean \"" + config::closest_key(key, valid) +
                "\"?)");
  }
  bool number(const json& j, const std::string& p, double& out) {
    if (!j.is_number()) {
      expected(p, j, "a number");
      return false;
    }
    out = j.get<double>();
    return true;
  }
};

bool same_type(const json& a, const json& b) {
  if (a.is_number() && b.is_number()) return true;
  return a.type() == b.type();
}

const char* type_word(const json& j) {
  if (j.is_number()) return "a number";
  if (j.is_string()) return "a string";
  if (j.is_boolean()) return "a boolean";
  if (j.is_object()) return "an object";
  if (j.is_array()) return "an array";
  return "null";
}

std::string default_name(const std::string& pointer) {
  std::string s = pointer.empty() ? pointer : pointer.substr(1);
  std::replace(s.begin(), s.end(), '/', '.');
  return s;
}

// True when one pointer addresses a part of the other's value (or the same value).
bool overlaps(const std::string& a, const std::string& b) {
  const auto& s = a.size() <= b.size() ? a : b;
  const auto& l = a.size() <= b.size() ? b : a;
  return l.compare(0, s.size(), s) == 0 && (l.size() == s.size() || l[s.size()] == '/');
}

// Pointers of every value in a config document (objects, arrays and leaves).
void collect_pointers(const json& j, const std::string& ptr, std::vector<std::string>& out) {
  if (!ptr.empty()) out.push_back(ptr);
  if (j.is_object())
    for (const auto& [k, v] : j.items())
      collect_pointers(v, ptr + "/" + config::escape_pointer_token(k), out);
  else if (j.is_array())
    for (std::size_t i = 0; i < j.size(); ++i)
      collect_pointers(j[i], ptr + "/" + std::to_string(i), out);
}
std::vector<std::string> all_pointers(const json& j) {
  std::vector<std::string> out;
  collect_pointers(j, "", out);
  return out;
}

constexpr const char* kKinds[] = {"grid", "uniform", "normal", "lognormal", "choice", "integer"};

void read_parameter(Ctx& c, const json& j, const std::string& p, const json& base_json,
                    std::vector<ParameterSpec>& out) {
  if (!j.is_object()) return c.expected(p, j, "an object {pointer, name?, <distribution>}");
  c.keys(j, p, {"name", "pointer", "grid", "uniform", "normal", "lognormal", "choice", "integer"});
  ParameterSpec s;
  bool ok = true;
  const json* target = nullptr;
  auto pit = j.find("pointer");
  if (pit == j.end()) {
    c.add(p + "/pointer",
          "missing, expected a JSON pointer into the config, e.g. \"/vehicle/mass\"");
    ok = false;
  } else if (!pit->is_string() || pit->get<std::string>().empty() ||
             pit->get<std::string>()[0] != '/') {
    c.expected(p + "/pointer", *pit, "a JSON pointer starting with \"/\"");
    ok = false;
  } else {
    s.pointer = pit->get<std::string>();
    try {
      const json::json_pointer jp(s.pointer);
      if (!base_json.contains(jp)) {
        c.add(p + "/pointer", "found \"" + s.pointer +
                                  "\", expected a pointer to an existing config value (did you "
                                  "mean \"" +
                                  config::closest_key(s.pointer, all_pointers(base_json)) + "\"?)");
        ok = false;
      } else {
        target = &base_json.at(jp);
      }
    } catch (const json::exception& e) {
      c.add(p + "/pointer", "found \"" + s.pointer + "\", expected a valid JSON pointer");
      ok = false;
    }
  }
  if (auto it = j.find("name"); it != j.end()) {
    if (!it->is_string() || it->get<std::string>().empty())
      c.expected(p + "/name", *it, "a non-empty string");
    else
      s.name = it->get<std::string>();
  } else {
    s.name = default_name(s.pointer);
  }
  int kinds = 0;
  for (int k = 0; k < 6; ++k)
    if (j.contains(kKinds[k])) {
      ++kinds;
      s.kind = static_cast<ParameterKind>(k);
    }
  if (kinds != 1) {
    c.add(p, "found " + std::to_string(kinds) +
                 " distributions, expected exactly one of grid, uniform, normal, lognormal, "
                 "choice, integer");
    return;
  }
  const std::string kp = p + "/" + kKinds[static_cast<int>(s.kind)];
  const json& d = j.at(kKinds[static_cast<int>(s.kind)]);
  const bool numeric_target = target && target->is_number();
  auto need_numeric = [&] {
    if (target && !numeric_target) {
      c.add(p + "/pointer", "found \"" + s.pointer + "\" which holds " + type_word(*target) + " " +
                                config::brief(*target) + ", expected a numeric parameter for a " +
                                kKinds[static_cast<int>(s.kind)] + " distribution");
      ok = false;
    }
  };
  auto check_values = [&](const std::vector<json>& values, const std::string& vp) {
    for (std::size_t i = 0; i < values.size(); ++i)
      if (target && !same_type(values[i], *target)) {
        c.add(vp + "/" + std::to_string(i), "found " + config::brief(values[i]) + ", expected " +
                                                type_word(*target) + " like the value at " +
                                                s.pointer);
        ok = false;
      }
  };
  // The distribution's object: only `required` and `optional` keys, and every required key present
  // (a missing one is an issue, never a silently dropped parameter).
  auto obj = [&](const std::vector<std::string>& required,
                 const std::vector<std::string>& optional = {}) {
    if (!d.is_object()) {
      c.expected(kp, d, "an object");
      return false;
    }
    std::vector<std::string> valid = required;
    valid.insert(valid.end(), optional.begin(), optional.end());
    c.keys(d, kp, valid);
    for (const auto& k : required)
      if (!d.contains(k)) {
        c.add(kp + "/" + k, k == "values" ? "missing, expected a non-empty list of values"
                                          : "missing, expected a number");
        ok = false;
      }
    return true;
  };
  switch (s.kind) {
    case ParameterKind::grid: {
      if (d.is_array()) {
        if (d.empty()) {
          c.expected(kp, d, "a non-empty list of values");
          ok = false;
        }
        s.values.assign(d.begin(), d.end());
        check_values(s.values, kp);
      } else if (d.is_object()) {
        c.keys(d, kp, {"start", "stop", "count"});
        double a = 0, b = 0;
        bool fine = d.contains("start") && c.number(d["start"], kp + "/start", a);
        fine = (d.contains("stop") && c.number(d["stop"], kp + "/stop", b)) && fine;
        const auto cnt = d.find("count");
        if (cnt == d.end() || !cnt->is_number_integer() || cnt->get<std::int64_t>() < 1 ||
            cnt->get<std::int64_t>() > 1000000) {
          c.expected(kp + "/count", cnt == d.end() ? json() : *cnt, "an integer in 1..1000000");
          fine = false;
        }
        if (!d.contains("start")) c.add(kp + "/start", "missing, expected a number");
        if (!d.contains("stop")) c.add(kp + "/stop", "missing, expected a number");
        if (!fine) {
          ok = false;
          break;
        }
        need_numeric();
        const auto n = cnt->get<std::int64_t>();
        for (std::int64_t i = 0; i < n; ++i)
          s.values.push_back(n == 1       ? a
                             : i == n - 1 ? b
                                          : a + (b - a) * static_cast<double>(i) /
                                                    static_cast<double>(n - 1));
      } else {
        c.expected(kp, d, "a list of values or {start, stop, count}");
        ok = false;
      }
      break;
    }
    case ParameterKind::uniform: {
      need_numeric();
      if (!obj({"lower", "upper"})) break;
      random::Uniform u;
      bool fine = d.contains("lower") && c.number(d["lower"], kp + "/lower", u.lower);
      fine = d.contains("upper") && c.number(d["upper"], kp + "/upper", u.upper) && fine;
      if (fine && !(u.lower < u.upper))
        c.add(kp + "/upper", "found " + json(u.upper).dump() +
                                 ", expected upper > lower = " + json(u.lower).dump());
      ok = ok && fine && u.lower < u.upper;
      s.distribution = u;
      break;
    }
    case ParameterKind::normal: {
      need_numeric();
      if (!obj({"mean", "sd"}, {"lower", "upper"})) break;
      random::Normal n;
      bool fine = d.contains("mean") && c.number(d["mean"], kp + "/mean", n.mean);
      fine = d.contains("sd") && c.number(d["sd"], kp + "/sd", n.sd) && fine;
      if (d.contains("lower")) fine = c.number(d["lower"], kp + "/lower", n.lower) && fine;
      if (d.contains("upper")) fine = c.number(d["upper"], kp + "/upper", n.upper) && fine;
      if (fine && !(n.sd >= 0.0)) {
        c.add(kp + "/sd", "found " + json(n.sd).dump() + ", expected sd >= 0");
        fine = false;
      }
      if (fine && !(n.lower < n.upper)) {
        c.add(kp + "/upper", "found " + json(n.upper).dump() +
                                 ", expected upper > lower = " + json(n.lower).dump());
        fine = false;
      }
      if (fine && n.sd > 0.0) {
        // The truncation interval must carry probability, or inversion has nothing to invert.
        const double a = (n.lower - n.mean) / n.sd, b = (n.upper - n.mean) / n.sd;
        const double mass = a > 0 ? random::normal_ccdf(a) - random::normal_ccdf(b)
                                  : random::normal_cdf(b) - random::normal_cdf(a);
        if (!(mass > 1e-300)) {
          c.add(kp, "found [lower, upper] = [" + json(n.lower).dump() + ", " +
                        json(n.upper).dump() +
                        "] with no probability, expected an interval "
                        "within reach of the mean");
          fine = false;
        }
      }
      if (fine && n.sd == 0.0 && !(n.mean >= n.lower && n.mean <= n.upper)) {
        c.add(kp + "/mean", "found " + json(n.mean).dump() +
                                ", expected a mean inside [lower, upper] when sd = 0");
        fine = false;
      }
      ok = ok && fine;
      s.distribution = n;
      break;
    }
    case ParameterKind::lognormal: {
      need_numeric();
      if (!obj({"mu", "sigma"})) break;
      random::LogNormal l;
      bool fine = d.contains("mu") && c.number(d["mu"], kp + "/mu", l.mu);
      fine = d.contains("sigma") && c.number(d["sigma"], kp + "/sigma", l.sigma) && fine;
      if (fine && !(l.sigma >= 0.0)) {
        c.add(kp + "/sigma", "found " + json(l.sigma).dump() + ", expected sigma >= 0");
        fine = false;
      }
      ok = ok && fine;
      s.distribution = l;
      break;
    }
    case ParameterKind::choice: {
      if (!obj({"values"}, {"weights"})) break;
      random::Choice ch;
      const auto v = d.find("values");
      if (v == d.end() || !v->is_array() || v->empty()) {
        if (v != d.end()) c.expected(kp + "/values", *v, "a non-empty list of values");
        ok = false;
        break;
      }
      s.values.assign(v->begin(), v->end());
      check_values(s.values, kp + "/values");
      ch.weights.assign(s.values.size(), 1.0);
      if (auto w = d.find("weights"); w != d.end()) {
        if (!w->is_array() || w->size() != s.values.size()) {
          c.expected(kp + "/weights", *w,
                     "a list of " + std::to_string(s.values.size()) + " weights, one per value");
          ok = false;
        } else {
          double sum = 0;
          for (std::size_t i = 0; i < w->size(); ++i) {
            double x = 0;
            if (!c.number((*w)[i], kp + "/weights/" + std::to_string(i), x)) {
              ok = false;
            } else if (!(x >= 0.0) || !std::isfinite(x)) {
              c.add(kp + "/weights/" + std::to_string(i),
                    "found " + json(x).dump() + ", expected a finite weight >= 0");
              ok = false;
            }
            ch.weights[i] = x;
            sum += x;
          }
          if (ok && !(sum > 0.0)) {
            c.add(kp + "/weights",
                  "found weights summing to " + json(sum).dump() + ", expected a sum > 0");
            ok = false;
          }
        }
      }
      s.distribution = ch;
      break;
    }
    case ParameterKind::integer: {
      need_numeric();
      if (!obj({"lower", "upper"})) break;
      random::IntegerUniform iu;
      bool fine = true;
      for (const char* k : {"lower", "upper"}) {
        auto it = d.find(k);
        if (it == d.end()) {
          fine = false;
        } else if (!it->is_number_integer()) {
          c.expected(kp + "/" + k, *it, "an integer");
          fine = false;
        } else {
          (std::string(k) == "lower" ? iu.lower : iu.upper) = it->get<std::int64_t>();
        }
      }
      if (fine && !(iu.lower <= iu.upper)) {
        c.add(kp + "/upper", "found " + std::to_string(iu.upper) +
                                 ", expected upper >= lower = " + std::to_string(iu.lower));
        fine = false;
      }
      ok = ok && fine;
      s.distribution = iu;
      break;
    }
  }
  if (ok) out.push_back(std::move(s));
}

// The extreme values a parameter can take: the ends of its distribution's support (an unbounded
// end becomes the largest finite double, so fields with a bound need bounded or truncated
// distributions), or every grid/choice value.
std::vector<std::pair<json, std::string>> extremes(const ParameterSpec& s, const std::string& p) {
  std::vector<std::pair<json, std::string>> out;
  const std::string kp = p + "/" + kKinds[static_cast<int>(s.kind)];
  if (s.kind == ParameterKind::grid || s.kind == ParameterKind::choice) {
    for (std::size_t i = 0; i < s.values.size(); ++i)
      out.emplace_back(s.values[i], (s.kind == ParameterKind::grid ? kp : kp + "/values") + "/" +
                                        std::to_string(i));
    return out;
  }
  const auto [lo, hi] = random::support(s.distribution);
  constexpr double kMax = std::numeric_limits<double>::max();
  for (double v : {std::fmax(lo, -kMax), std::fmin(hi, kMax)})
    out.emplace_back(s.json_value(v), kp);
  return out;
}

}  // namespace

std::uint64_t Study::grid_points() const {
  std::uint64_t n = 1;
  for (auto i : grid_parameters) n = mul_sat(n, parameters[i].values.size());
  return n;
}

std::uint64_t Study::design_rows() const {
  return design ? design->rows() : sampling.samples;
}

std::size_t Study::variant_index(const std::string& n) const {
  for (std::size_t i = 0; i < variants.size(); ++i)
    if (variants[i].name == n) return i;
  throw std::out_of_range("no variant named \"" + n + "\" in study " + name);
}

Study parse_study(const json& j, const ParseOptions& options) {
  std::vector<Issue> issues;
  Ctx c{issues};
  Study s;
  if (!j.is_object())
    throw ValidationError({{"", "found " + config::brief(j) + ", expected a study object"}});
  c.keys(j, "",
         {"$schema", "name", "description", "seed", "base", "parameters", "sampling", "factors",
          "outputs"});

  if (auto it = j.find("name"); it == j.end())
    c.add("/name", "missing, expected the study's name");
  else if (!it->is_string() || it->get<std::string>().empty())
    c.expected("/name", *it, "a non-empty string");
  else
    s.name = it->get<std::string>();
  if (auto it = j.find("description"); it != j.end()) {
    if (!it->is_string())
      c.expected("/description", *it, "a string");
    else
      s.description = it->get<std::string>();
  }
  if (auto it = j.find("seed"); it != j.end()) {
    if (!it->is_number_unsigned() && !(it->is_number_integer() && it->get<std::int64_t>() >= 0))
      c.expected("/seed", *it, "an unsigned 64-bit integer");
    else
      s.seed = it->get<std::uint64_t>();
  }

  // Base config: defaults + overrides, then physical checks (only if it read cleanly).
  bool base_ok = true;
  if (auto it = j.find("base"); it != j.end()) {
    const auto before = issues.size();
    s.base = config::read_flight_config(*it, issues, "/base");
    base_ok = issues.size() == before;
  }
  if (base_ok) {
    const auto before = issues.size();
    config::check(s.base, issues, "/base");
    base_ok = issues.size() == before;
  }
  s.base_json = config::to_json(s.base);

  // Parameters.
  if (auto it = j.find("parameters"); it != j.end()) {
    if (!it->is_array()) {
      c.expected("/parameters", *it, "an array of parameters");
    } else {
      std::vector<std::size_t> index;  // position in the file of each accepted parameter
      for (std::size_t i = 0; i < it->size(); ++i) {
        const auto n = s.parameters.size();
        read_parameter(c, (*it)[i], "/parameters/" + std::to_string(i), s.base_json, s.parameters);
        if (s.parameters.size() > n) index.push_back(i);
      }
      for (std::size_t a = 0; a < s.parameters.size(); ++a) {
        const std::string p = "/parameters/" + std::to_string(index[a]);
        for (std::size_t b = 0; b < a; ++b) {
          if (s.parameters[a].name == s.parameters[b].name)
            c.add(p + "/name", "found \"" + s.parameters[a].name +
                                   "\" again, expected a name not used by /parameters/" +
                                   std::to_string(index[b]));
          if (overlaps(s.parameters[a].pointer, s.parameters[b].pointer))
            c.add(p + "/pointer", "found \"" + s.parameters[a].pointer + "\", which overlaps \"" +
                                      s.parameters[b].pointer + "\" of /parameters/" +
                                      std::to_string(index[b]) + ", expected disjoint targets");
        }
        (s.parameters[a].is_grid() ? s.grid_parameters : s.random_parameters).push_back(a);
        // Every value the parameter can take must give a valid config (one parameter at a time).
        if (!base_ok) continue;
        for (const auto& [value, where] : extremes(s.parameters[a], p)) {
          json patched = s.base_json;
          patched[json::json_pointer(s.parameters[a].pointer)] = value;
          std::vector<Issue> local;
          const FlightConfig cfg = config::read_flight_config(patched, local);
          if (local.empty()) config::check(cfg, local);
          if (!local.empty()) {
            c.add(where, "can take " + config::brief(value) + " at " + s.parameters[a].pointer +
                             ", which makes the config invalid (" + local.front().pointer + ": " +
                             local.front().message + ")");
            break;
          }
        }
      }
    }
  }

  // Sampling.
  if (auto it = j.find("sampling"); it != j.end()) {
    if (!it->is_object()) {
      c.expected("/sampling", *it, "an object {design, samples, allow_large}");
    } else {
      c.keys(*it, "/sampling", {"design", "samples", "allow_large", "scramble"});
      if (auto d = it->find("design"); d != it->end()) {
        const auto* pos = d->is_string() ? std::find(std::begin(kDesignNames),
                                                     std::end(kDesignNames), d->get<std::string>())
                                         : std::end(kDesignNames);
        if (pos == std::end(kDesignNames))
          c.expected("/sampling/design", *d, "one of \"random\", \"lhs\", \"sobol\", \"saltelli\"");
        else
          s.sampling.design = static_cast<DesignKind>(pos - std::begin(kDesignNames));
      }
      if (auto n = it->find("samples"); n != it->end()) {
        if (!n->is_number_integer() || n->get<std::int64_t>() < 1)
          c.expected("/sampling/samples", *n, "an integer >= 1");
        else
          s.sampling.samples = n->get<std::uint64_t>();
      }
      if (auto a = it->find("scramble"); a != it->end()) {
        if (!a->is_boolean())
          c.expected("/sampling/scramble", *a, "true or false");
        else
          s.sampling.scramble = a->get<bool>();
      }
      if (auto a = it->find("allow_large"); a != it->end()) {
        if (!a->is_boolean())
          c.expected("/sampling/allow_large", *a, "true or false");
        else
          s.sampling.allow_large = a->get<bool>();
      }
    }
  }
  const std::size_t k = s.random_parameters.size();
  if (s.sampling.scramble && s.sampling.design != DesignKind::sobol &&
      s.sampling.design != DesignKind::saltelli) {
    c.add("/sampling/scramble", "found true with the " +
                                    std::string(kDesignNames[static_cast<int>(s.sampling.design)]) +
                                    " design, expected scrambling only with sobol or saltelli");
  } else if (k > Design::max_dimensions(s.sampling.design)) {
    c.add("/parameters", "found " + std::to_string(k) + " random parameters, expected at most " +
                             std::to_string(Design::max_dimensions(s.sampling.design)) +
                             " for the " + kDesignNames[static_cast<int>(s.sampling.design)] +
                             " design");
  } else if (s.sampling.design == DesignKind::saltelli && k == 0) {
    c.add("/sampling/design",
          "found \"saltelli\" with no random parameters, expected at least one "
          "non-grid parameter");
  } else if (s.sampling.design == DesignKind::lhs && s.sampling.samples > 10000000) {
    c.add("/sampling/samples",
          "found " + std::to_string(s.sampling.samples) +
              ", expected at most 10000000 for lhs (its permutations are held in memory)");
  } else if (s.sampling.samples <= (std::uint64_t{1} << 31)) {
    s.design.emplace(s.sampling.design, s.sampling.samples, k, s.seed, s.sampling.scramble);
  } else {
    c.add("/sampling/samples",
          "found " + std::to_string(s.sampling.samples) + ", expected at most 2^31");
  }

  // Variants.
  if (auto it = j.find("factors"); it != j.end()) {
    auto set = read_variants(*it, issues, "/factors");
    s.variants = std::move(set.variants);
    s.reference_variant = set.reference;
  } else {
    s.variants.push_back({"simplified", {}});
  }

  // Outputs.
  if (auto it = j.find("outputs"); it != j.end()) {
    if (!it->is_object()) {
      c.expected("/outputs", *it, "an object");
    } else {
      c.keys(*it, "/outputs",
             {"metrics", "trajectory_samples", "trajectory_decimation", "run_time_limit_s"});
      if (auto m = it->find("metrics"); m != it->end()) {
        if (!m->is_array())
          c.expected("/outputs/metrics", *m, "an array of metric names");
        else
          for (std::size_t i = 0; i < m->size(); ++i) {
            const auto& e = (*m)[i];
            if (!e.is_string() || e.get<std::string>().empty())
              c.expected("/outputs/metrics/" + std::to_string(i), e, "a metric name");
            else if (std::find(s.outputs.metrics.begin(), s.outputs.metrics.end(),
                               e.get<std::string>()) != s.outputs.metrics.end())
              c.expected("/outputs/metrics/" + std::to_string(i), e, "each metric once");
            else
              s.outputs.metrics.push_back(e.get<std::string>());
          }
      }
      if (auto t = it->find("trajectory_samples"); t != it->end()) {
        if (!t->is_array())
          c.expected("/outputs/trajectory_samples", *t, "an array of sample indices");
        else
          for (std::size_t i = 0; i < t->size(); ++i) {
            const auto& e = (*t)[i];
            const std::string p = "/outputs/trajectory_samples/" + std::to_string(i);
            if (!e.is_number_integer() || e.get<std::int64_t>() < 0)
              c.expected(p, e, "a sample index >= 0");
            else if (s.design && e.get<std::uint64_t>() >= s.sample_count())
              c.expected(
                  p, e,
                  "a sample index below the sample count " + std::to_string(s.sample_count()));
            else
              s.outputs.trajectory_samples.push_back(e.get<std::uint64_t>());
          }
        std::sort(s.outputs.trajectory_samples.begin(), s.outputs.trajectory_samples.end());
        s.outputs.trajectory_samples.erase(
            std::unique(s.outputs.trajectory_samples.begin(), s.outputs.trajectory_samples.end()),
            s.outputs.trajectory_samples.end());
      }
      if (auto d = it->find("trajectory_decimation"); d != it->end()) {
        if (!d->is_number_integer() || d->get<std::int64_t>() < 1 ||
            d->get<std::int64_t>() > 1000000)
          c.expected("/outputs/trajectory_decimation", *d, "an integer >= 1");
        else
          s.outputs.trajectory_decimation = d->get<int>();
      }
      if (auto l = it->find("run_time_limit_s"); l != it->end()) {
        if (!l->is_number() || !(l->get<double>() > 0.0))
          c.expected("/outputs/run_time_limit_s", *l, "a number of seconds > 0");
        else
          s.outputs.run_time_limit_s = l->get<double>();
      }
    }
  }

  // Size limit.
  if (s.design) {
    const std::uint64_t runs = mul_sat(s.sample_count(), s.variants.size());
    if (runs > options.max_runs && !s.sampling.allow_large && !options.allow_large)
      c.add("/sampling/samples",
            "found " + std::to_string(runs) + " runs (" + std::to_string(s.sample_count()) +
                " samples x " + std::to_string(s.variants.size()) +
                " variants), expected at most " + std::to_string(options.max_runs) +
                "; set /sampling/allow_large to true or pass --allow-large");
    // Accepted above the default limit (by flag or a raised limit): the canonical form records
    // that, so a rerun from it is accepted with default options.
    if (runs > ParseOptions{}.max_runs) s.sampling.allow_large = true;
  }

  if (!issues.empty()) throw ValidationError(std::move(issues));

  // Canonical form: every default explicit, so a later change of defaults cannot change a rerun.
  json params = json::array();
  for (const auto& p : s.parameters) params.push_back(p.to_json());
  json factors = j.contains("factors")
                     ? j["factors"]
                     : json{{"variants", {{"simplified", config::to_json(Factors{})}}}};
  if (factors.contains("variants"))
    for (const auto& v : s.variants) factors["variants"][v.name] = config::to_json(v.factors);
  factors["reference"] = s.variants[s.reference_variant].name;
  s.canonical = {{"name", s.name},
                 {"description", s.description},
                 {"seed", s.seed},
                 {"base", s.base_json},
                 {"parameters", params},
                 {"sampling",
                  {{"design", kDesignNames[static_cast<int>(s.sampling.design)]},
                   {"samples", s.sampling.samples},
                   {"allow_large", s.sampling.allow_large}}},
                 {"factors", factors},
                 {"outputs",
                  {{"metrics", s.outputs.metrics},
                   {"trajectory_samples", s.outputs.trajectory_samples},
                   {"trajectory_decimation", s.outputs.trajectory_decimation},
                   {"run_time_limit_s", s.outputs.run_time_limit_s}}}};
  // Only when on, so that the canonical form (and its hash) of unscrambled studies is unchanged.
  if (s.sampling.scramble) s.canonical["sampling"]["scramble"] = true;
  return s;
}

json parse_json_text(const std::string& text) {
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    // Line and column of the byte where parsing stopped (1-based).
    std::size_t line = 1, col = 1;
    const std::size_t end = std::min<std::size_t>(e.byte == 0 ? 0 : e.byte - 1, text.size());
    for (std::size_t i = 0; i < end; ++i) {
      if (text[i] == '\n') {
        ++line;
        col = 1;
      } else {
        ++col;
      }
    }
    std::string what = e.what();
    if (auto pos = what.find("] "); pos != std::string::npos) what = what.substr(pos + 2);
    // nlohmann's own "parse error at line L, column C: " would repeat ours.
    if (auto pos = what.find(": ");
        what.rfind("parse error at line", 0) == 0 && pos != std::string::npos)
      what = what.substr(pos + 2);
    throw ValidationError({{"", "malformed JSON at line " + std::to_string(line) + ", column " +
                                    std::to_string(col) + ": " + what}});
  } catch (const json::out_of_range& e) {
    // A number beyond double's range (1e400): nlohmann gives no position, but quotes the number.
    std::string what = e.what();
    if (auto pos = what.find("] "); pos != std::string::npos) what = what.substr(pos + 2);
    std::string where;
    const auto q0 = what.find('\''), q1 = what.rfind('\'');
    if (q0 != std::string::npos && q1 > q0) {
      const auto at = text.find(what.substr(q0 + 1, q1 - q0 - 1));
      if (at != std::string::npos) {
        const auto nl = std::count(text.begin(), text.begin() + static_cast<long>(at), '\n');
        const auto bol = text.rfind('\n', at);
        where = " at line " + std::to_string(nl + 1) + ", column " +
                std::to_string(at - (bol == std::string::npos ? 0 : bol + 1) + 1);
      }
    }
    throw ValidationError({{"", "number out of range" + where + ": " + what +
                                    " (a double holds magnitudes up to 1.8e308)"}});
  }
}

Study load_study(const std::filesystem::path& path, const ParseOptions& options) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ValidationError({{"", "cannot read study file " + path.string()}});
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_study(parse_json_text(ss.str()), options);
}

std::vector<double> sample_values(const Study& s, std::uint64_t sample) {
  if (sample >= s.sample_count())
    throw std::out_of_range("sample " + std::to_string(sample) + " of a study with " +
                            std::to_string(s.sample_count()) + " samples");
  std::vector<double> out(s.parameters.size(), 0.0);
  const std::uint64_t rows = s.design_rows();
  std::uint64_t g = sample / rows;
  const std::uint64_t r = sample % rows;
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
    std::vector<double> u(k);
    if (s.design->kind() == DesignKind::random)
      s.design->random_point(sample, u);
    else
      s.design->point(r, u);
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
