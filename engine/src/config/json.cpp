#include "quadmc/config/json.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <concepts>
#include <set>
#include <type_traits>
#include <utility>

namespace quadmc::config {

using nlohmann::json;

// ---- field lists: the single place that names each struct's JSON keys ------------------------
// Writing and reading both go through these, so a field cannot be written but not read.

template <class V>
void fields(V& v, Inertia& x) {
  v("Ixx", x.Ixx);
  v("Iyy", x.Iyy);
  v("Izz", x.Izz);
}
template <class V>
void fields(V& v, Vehicle& x) {
  v("mass", x.mass);
  v("inertia", x.inertia);
  v("arm_length", x.arm_length);
  v("thrust_coeff", x.thrust_coeff);
  v("drag_torque_coeff", x.drag_torque_coeff);
  v("rotor_inertia", x.rotor_inertia);
  v("drag_coeff", x.drag_coeff);
  v("gravity", x.gravity);
  v("body_radius", x.body_radius);
  v("body_height", x.body_height);
  v("fill_lateral", x.fill_lateral);
  v("fill_base", x.fill_base);
}
template <class V>
void fields(V& v, Motor& x) {
  v("model", x.model);
  v("resistance", x.resistance);
  v("inductance", x.inductance);
  v("back_emf", x.back_emf);
  v("torque_constant", x.torque_constant);
  v("voltage_max", x.voltage_max);
  v("speed_kp", x.speed_kp);
  v("speed_kd", x.speed_kd);
  v("speed_feedforward", x.speed_feedforward);
}
template <class V>
void fields(V& v, GustStep& x) {
  v("start", x.start);
  v("peak", x.peak);
  v("duration", x.duration);
}
template <class V>
void fields(V& v, Turbulence& x) {
  v("enabled", x.enabled);
  v("w20", x.w20);
  v("min_altitude", x.min_altitude);
  v("min_airspeed", x.min_airspeed);
}
template <class V>
void fields(V& v, Wind& x) {
  v("initial_speed", x.initial_speed);
  v("gusts", x.gusts);
  v("max_speed", x.max_speed);
  v("direction", x.direction);
  v("profile_ref_altitude", x.profile_ref_altitude);
  v("profile_exponent", x.profile_exponent);
  v("pressure_coeff", x.pressure_coeff);
  v("turbulence", x.turbulence);
}
template <class V>
void fields(V& v, Sinusoid& x) {
  v("amplitude", x.amplitude);
  v("frequency", x.frequency);
  v("phase", x.phase);
}
template <class V>
void fields(V& v, AxisCommand& x) {
  v("constant", x.constant);
  v("sines", x.sines);
}
template <class V>
void fields(V& v, Scenario& x) {
  v("duration", x.duration);
  v("hover_altitude", x.hover_altitude);
  v("maneuver_start", x.maneuver_start);
  v("velocity", x.velocity);
  v("desired_yaw", x.desired_yaw);
}
template <class V>
void fields(V& v, PDD2Gains& x) {
  v("kp", x.kp);
  v("kd", x.kd);
  v("kdd", x.kdd);
}
template <class V>
void fields(V& v, Controller& x) {
  v("rate_hz", x.rate_hz);
  v("derive_gains", x.derive_gains);
  v("horizontal_poles", x.horizontal_poles);
  v("vertical_pole", x.vertical_pole);
  v("altitude_poles", x.altitude_poles);
  v("yaw_poles", x.yaw_poles);
  v("altitude", x.altitude);
  v("velocity_x", x.velocity_x);
  v("velocity_y", x.velocity_y);
  v("velocity_z", x.velocity_z);
  v("yaw", x.yaw);
  v("max_climb_rate", x.max_climb_rate);
  v("max_differential", x.max_differential);
  v("max_rotor_speed", x.max_rotor_speed);
  v("tilt_compensation", x.tilt_compensation);
}
template <class V>
void fields(V& v, Integrator& x) {
  v("kind", x.kind);
  v("dt", x.dt);
  v("rel_tol", x.rel_tol);
  v("abs_tol", x.abs_tol);
}
template <class V>
void fields(V& v, FlightConfig& x) {
  v("vehicle", x.vehicle);
  v("motor", x.motor);
  v("wind", x.wind);
  v("controller", x.controller);
  v("scenario", x.scenario);
  v("integrator", x.integrator);
}
template <class V>
void fields(V& v, Factors& x) {
  v("gyro", x.gyro);
  v("centripetal", x.centripetal);
  v("drag", x.drag);
  v("wind", x.wind);
  v("rotor_inertia", x.rotor_inertia);
}

// ---- enums ------------------------------------------------------------------------------------

template <class E>
struct EnumNames;
template <>
struct EnumNames<MotorModel> {
  static constexpr std::array<std::pair<MotorModel, const char*>, 2> table{
      {{MotorModel::bldc, "bldc"}, {MotorModel::ideal, "ideal"}}};
};
template <>
struct EnumNames<IntegratorKind> {
  static constexpr std::array<std::pair<IntegratorKind, const char*>, 2> table{
      {{IntegratorKind::rk4, "rk4"}, {IntegratorKind::dopri5, "dopri5"}}};
};

template <class E>
std::string enum_name(E e) {
  for (const auto& [value, name] : EnumNames<E>::table)
    if (value == e) return name;
  return "unknown";
}

std::string to_string(MotorModel m) {
  return enum_name(m);
}
std::string to_string(IntegratorKind k) {
  return enum_name(k);
}

// ---- helpers ----------------------------------------------------------------------------------

ValidationError::ValidationError(std::vector<Issue> list)
    : std::runtime_error(format_issues(list)), issues(std::move(list)) {}

std::string format_issues(const std::vector<Issue>& issues) {
  std::string s;
  for (const auto& i : issues) {
    if (!s.empty()) s += '\n';
    s += (i.pointer.empty() ? std::string("(root)") : i.pointer) + ": " + i.message;
  }
  return s;
}

std::string escape_pointer_token(std::string_view token) {
  std::string s;
  for (char c : token) {
    if (c == '~')
      s += "~0";
    else if (c == '/')
      s += "~1";
    else
      s += c;
  }
  return s;
}

namespace {

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

}  // namespace

std::string closest_key(std::string_view key, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = static_cast<std::size_t>(-1);
  for (const auto& c : candidates) {
    const std::size_t d = edit_distance(key, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  return best;
}

std::string brief(const json& value) {
  std::string s = value.dump();
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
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
  read(c, j, prefix, cfg);
  return cfg;
}

Factors read_factors(const json& j, std::vector<Issue>& issues, const std::string& prefix,
                     const Factors& base) {
  Context c{issues};
  Factors f = base;
  read(c, j, prefix, f);
  return f;
}

void check(const FlightConfig& cfg, std::vector<Issue>& issues, const std::string& prefix) {
  Context c{issues};
  auto positive = [&](const std::string& ptr, double v) {
    if (!(v > 0.0) || !std::isfinite(v))
      c.add(prefix + ptr, "found " + json(v).dump() + ", expected a finite number > 0");
  };
  auto non_negative = [&](const std::string& ptr, double v) {
    if (!(v >= 0.0) || !std::isfinite(v))
      c.add(prefix + ptr, "found " + json(v).dump() + ", expected a finite number >= 0");
  };
  const auto& v = cfg.vehicle;
  positive("/vehicle/mass", v.mass);
  positive("/vehicle/inertia/Ixx", v.inertia.Ixx);
  positive("/vehicle/inertia/Iyy", v.inertia.Iyy);
  positive("/vehicle/inertia/Izz", v.inertia.Izz);
  positive("/vehicle/arm_length", v.arm_length);
  positive("/vehicle/thrust_coeff", v.thrust_coeff);
  non_negative("/vehicle/drag_torque_coeff", v.drag_torque_coeff);
  non_negative("/vehicle/rotor_inertia", v.rotor_inertia);
  for (int i = 0; i < 3; ++i)
    non_negative("/vehicle/drag_coeff/" + std::to_string(i), v.drag_coeff[i]);
  non_negative("/vehicle/gravity", v.gravity);
  non_negative("/vehicle/body_radius", v.body_radius);
  non_negative("/vehicle/body_height", v.body_height);
  const auto& m = cfg.motor;
  positive("/motor/resistance", m.resistance);
  positive("/motor/inductance", m.inductance);
  positive("/motor/back_emf", m.back_emf);
  positive("/motor/torque_constant", m.torque_constant);
  positive("/motor/voltage_max", m.voltage_max);
  const auto& w = cfg.wind;
  non_negative("/wind/initial_speed", w.initial_speed);
  for (std::size_t i = 0; i < w.gusts.size(); ++i) {
    const std::string g = "/wind/gusts/" + std::to_string(i);
    positive(g + "/duration", w.gusts[i].duration);
    non_negative(g + "/peak", w.gusts[i].peak);
    // eq (18) chains each step from the speed before it: steps must come in time order.
    if (i > 0 && w.gusts[i].start < w.gusts[i - 1].start)
      c.add(prefix + g + "/start", "found " + json(w.gusts[i].start).dump() +
                                       ", expected a start no earlier than the previous step's " +
                                       json(w.gusts[i - 1].start).dump() + " s");
  }
  non_negative("/wind/max_speed", w.max_speed);
  positive("/wind/profile_ref_altitude", w.profile_ref_altitude);
  positive("/wind/turbulence/min_altitude", w.turbulence.min_altitude);
  positive("/wind/turbulence/min_airspeed", w.turbulence.min_airspeed);
  positive("/scenario/duration", cfg.scenario.duration);
  positive("/controller/rate_hz", cfg.controller.rate_hz);
  positive("/controller/max_rotor_speed", cfg.controller.max_rotor_speed);
  const auto& in = cfg.integrator;
  positive("/integrator/dt", in.dt);
  positive("/integrator/rel_tol", in.rel_tol);
  positive("/integrator/abs_tol", in.abs_tol);
  if (in.dt > 0.0 && cfg.controller.rate_hz > 0.0 && std::isfinite(in.dt)) {
    const double period = 1.0 / cfg.controller.rate_hz;
    const double ratio = period / in.dt;
    if (in.dt > period * (1.0 + 1e-12)) {
      c.add(prefix + "/integrator/dt",
            "found " + json(in.dt).dump() +
                ", expected a step no longer than the control period 1/" +
                "rate_hz = " + json(period).dump() + " s");
    } else if (std::fabs(ratio - std::round(ratio)) > 1e-9 * ratio) {
      c.add(prefix + "/integrator/dt",
            "found " + json(in.dt).dump() + ", expected the control period " + json(period).dump() +
                " s to be an integer multiple of the step (ratio is " + json(ratio).dump() + ")");
    }
  }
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
