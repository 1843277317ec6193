// One entry of a study's /parameters: pointer, name and distribution, and the extreme values it
// can take (read.hpp).
#include <algorithm>
#include <cmath>
#include <limits>

#include "read.hpp"

namespace quadmc::study::detail {

namespace {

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

}  // namespace

bool overlaps(const std::string& a, const std::string& b) {
  const auto& s = a.size() <= b.size() ? a : b;
  const auto& l = a.size() <= b.size() ? b : a;
  return l.compare(0, s.size(), s) == 0 && (l.size() == s.size() || l[s.size()] == '/');
}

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
      if (s.pointer == "/vehicle/preset" || s.pointer == "/motor/preset") {
        // A preset fills several sections (vehicle, motor, controller limits), but a parameter
        // patches one value of the expanded base (docs/vehicles.md, "Presets in studies").
        c.add(p + "/pointer", "found \"" + s.pointer +
                                  "\", expected a config value: a preset cannot be varied by a "
                                  "parameter (vary the fields it sets, or write one study per "
                                  "preset, docs/vehicles.md)");
        ok = false;
      } else if (!base_json.contains(jp)) {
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
    if (!it->is_string() || it->get<std::string>().empty()) {
      c.expected(p + "/name", *it, "a non-empty string");
      ok = false;
    } else if (const auto why = name_problem(it->get<std::string>()); !why.empty()) {
      c.expected(p + "/name", *it, why);
      ok = false;
    } else {
      s.name = it->get<std::string>();
    }
  } else {
    s.name = default_name(s.pointer);
    if (const auto why = name_problem(s.name); ok && !why.empty()) {
      c.add(p + "/name", "missing, and the default name \"" + s.name +
                             "\" made from the pointer is not usable: expected " + why +
                             "; give the parameter a \"name\"");
      ok = false;
    }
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

std::vector<std::pair<json, std::string>> practical_extremes(const ParameterSpec& s,
                                                             const std::string& p) {
  if (s.kind == ParameterKind::grid || s.kind == ParameterKind::choice) return extremes(s, p);
  std::vector<std::pair<json, std::string>> out;
  const std::string kp = p + "/" + kKinds[static_cast<int>(s.kind)];
  for (double u : {1e-9, 1.0 - 1e-9})
    out.emplace_back(s.json_value(random::quantile(s.distribution, u)), kp);
  return out;
}

}  // namespace quadmc::study::detail
