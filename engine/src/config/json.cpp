#include "quadmc/config/json.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <concepts>
#include <set>
#include <type_traits>
#include <utility>

#include "fields.hpp"
#include "quadmc/config/presets.hpp"

namespace quadmc::config {

using nlohmann::json;

std::string to_string(MotorModel m) {
  return enum_name(m);
}
std::string to_string(IntegratorKind k) {
  return enum_name(k);
}

namespace {

const char* type_name(const json& j) {
  if (j.is_boolean()) return "a boolean";
  if (j.is_number()) return "a number";
  if (j.is_string()) return "a string";
  if (j.is_array()) return "an array";
  if (j.is_object()) return "an object";
  return "null";
}

// Any struct with a field list.
struct ProbeVisitor {
  template <class T>
  void operator()(const char*, T&) {}
};
template <class T>
concept HasFields = requires(ProbeVisitor& v, T& x) {
  fields(v, x);
};

template <class T>
struct IsStdArray : std::false_type {};
template <class T, std::size_t N>
struct IsStdArray<std::array<T, N>> : std::true_type {};
template <class T>
struct IsVector : std::false_type {};
template <class T>
struct IsVector<std::vector<T>> : std::true_type {};

// ---- writing ----

template <class T>
json write(const T& x);

struct Writer {
  json& out;
  template <class T>
  void operator()(const char* key, T& x) {
    out[key] = write(x);
  }
};

template <class T>
json write(const T& x) {
  if constexpr (HasFields<T>) {
    json j = json::object();
    T copy = x;
    Writer w{j};
    fields(w, copy);
    return j;
  } else if constexpr (std::is_enum_v<T>) {
    return enum_name(x);
  } else if constexpr (IsStdArray<T>::value || IsVector<T>::value) {
    json j = json::array();
    for (const auto& e : x) j.push_back(write(e));
    return j;
  } else {
    return json(x);
  }
}

// ---- reading ----

struct Context {
  std::vector<Issue>& issues;
  void add(const std::string& ptr, std::string msg) { issues.push_back({ptr, std::move(msg)}); }
  void expected(const std::string& ptr, const json& j, const std::string& what) {
    add(ptr, "found " + brief(j) + " (" + type_name(j) + "), expected " + what);
  }
};

template <class T>
void read(Context& c, const json& j, const std::string& ptr, T& x);

struct Reader {
  Context& c;
  const json& j;
  const std::string& ptr;
  std::vector<std::string> known;
  template <class T>
  void operator()(const char* key, T& x) {
    known.emplace_back(key);
    if (auto it = j.find(key); it != j.end()) read(c, *it, ptr + "/" + key, x);
  }
};

template <class T>
void read(Context& c, const json& j, const std::string& ptr, T& x) {
  if constexpr (HasFields<T>) {
    if (!j.is_object()) return c.expected(ptr, j, "an object");
    Reader r{c, j, ptr, {}};
    fields(r, x);
    // read_flight_config has taken a valid preset out; a misspelt one is suggested.
    if constexpr (std::is_same_v<T, Vehicle> || std::is_same_v<T, Motor>)
      r.known.emplace_back("preset");
    for (const auto& [key, value] : j.items()) {
      if (std::find(r.known.begin(), r.known.end(), key) != r.known.end()) continue;
      c.add(ptr + "/" + escape_pointer_token(key),
            "unknown key \"" + key + "\" (did you mean \"" + closest_key(key, r.known) + "\"?)");
    }
  } else if constexpr (std::is_enum_v<T>) {
    std::string names;
    for (const auto& [value, name] : EnumNames<T>::table) {
      if (j.is_string() && j.get<std::string>() == name) {
        x = value;
        return;
      }
      names += std::string(names.empty() ? "" : ", ") + "\"" + name + "\"";
    }
    c.expected(ptr, j, "one of " + names);
  } else if constexpr (IsStdArray<T>::value) {
    if (!j.is_array() || j.size() != x.size())
      return c.expected(ptr, j, "an array of " + std::to_string(x.size()) + " values");
    for (std::size_t i = 0; i < x.size(); ++i) read(c, j[i], ptr + "/" + std::to_string(i), x[i]);
  } else if constexpr (IsVector<T>::value) {
    if (!j.is_array()) return c.expected(ptr, j, "an array");
    T v(j.size());
    for (std::size_t i = 0; i < j.size(); ++i) read(c, j[i], ptr + "/" + std::to_string(i), v[i]);
    x = std::move(v);
  } else if constexpr (std::is_same_v<T, bool>) {
    if (!j.is_boolean()) return c.expected(ptr, j, "true or false");
    x = j.get<bool>();
  } else if constexpr (std::is_same_v<T, double>) {
    if (!j.is_number()) return c.expected(ptr, j, "a number");
    x = j.get<double>();
  } else if constexpr (std::is_integral_v<T>) {
    if (!j.is_number_integer()) return c.expected(ptr, j, "an integer");
    x = j.get<T>();
  } else if constexpr (std::is_same_v<T, std::string>) {
    if (!j.is_string()) return c.expected(ptr, j, "a string");
    x = j.get<std::string>();
  } else {
    static_assert(sizeof(T) == 0, "no JSON reader for this field type");
  }
}

// `vehicle.preset` fills the vehicle and motor sections and the controller's rotor-speed limits,
// `motor.preset` then the motor section (presets.hpp); both keys are removed from `j`, so the
// fields given beside them, read next, override the preset's values.
void apply_presets(Context& c, json& j, const std::string& prefix, FlightConfig& cfg) {
  for (const char* section : {"vehicle", "motor"}) {
    const auto s = j.find(section);
    if (s == j.end() || !s->is_object()) continue;
    const auto it = s->find("preset");
    if (it == s->end()) continue;
    const std::string ptr = prefix + "/" + section + "/preset";
    const VehiclePreset* p = it->is_string() ? find_preset(it->get<std::string>()) : nullptr;
    if (p == nullptr) {
      c.expected(ptr, *it, "one of the presets " + preset_names() + " (docs/vehicles.md)");
    } else if (std::string_view(section) == "vehicle") {
      cfg.vehicle = p->vehicle;
      cfg.motor = p->motor;
      cfg.controller.max_rotor_speed = p->max_rotor_speed;
      cfg.controller.max_differential = p->max_differential;
    } else {
      cfg.motor = p->motor;
    }
    s->erase(it);
  }
}

bool has_preset(const json& j) {
  if (!j.is_object()) return false;
  for (const char* section : {"vehicle", "motor"})
    if (auto s = j.find(section); s != j.end() && s->is_object() && s->contains("preset"))
      return true;
  return false;
}

}  // namespace

json to_json(const FlightConfig& cfg) {
  return write(cfg);
}
json to_json(const Factors& f) {
  return write(f);
}

FlightConfig read_flight_config(const json& j, std::vector<Issue>& issues,
                                const std::string& prefix, const FlightConfig& base) {
  Context c{issues};
  FlightConfig cfg = base;
  if (!has_preset(j)) {
    read(c, j, prefix, cfg);
    return cfg;
  }
  json rest = j;
  apply_presets(c, rest, prefix, cfg);
  read(c, rest, prefix, cfg);
  return cfg;
}

Factors read_factors(const json& j, std::vector<Issue>& issues, const std::string& prefix,
                     const Factors& base) {
  Context c{issues};
  Factors f = base;
  read(c, j, prefix, f);
  return f;
}

FlightConfig from_json(const json& j, const FlightConfig& base) {
  std::vector<Issue> issues;
  FlightConfig cfg = read_flight_config(j, issues, "", base);
  if (issues.empty()) check(cfg, issues);
  if (!issues.empty()) throw ValidationError(std::move(issues));
  return cfg;
}

Factors factors_from_json(const json& j) {
  std::vector<Issue> issues;
  Factors f = read_factors(j, issues);
  if (!issues.empty()) throw ValidationError(std::move(issues));
  return f;
}

}  // namespace quadmc::config
