#include "quadmc/study/variants.hpp"

#include <algorithm>

#include "read.hpp"

namespace quadmc::study {

using nlohmann::json;

namespace {

bool* toggle(Factors& f, const std::string& name) {
  if (name == "gyro") return &f.gyro;
  if (name == "centripetal") return &f.centripetal;
  if (name == "drag") return &f.drag;
  if (name == "wind") return &f.wind;
  if (name == "rotor_inertia") return &f.rotor_inertia;
  return nullptr;
}

std::vector<std::string> factor_names() {
  return {kFactorNames.begin(), kFactorNames.end()};
}

// A list of distinct toggle names.
std::vector<std::string> read_toggles(const json& j, std::vector<config::Issue>& issues,
                                      const std::string& ptr) {
  std::vector<std::string> out;
  if (!j.is_array()) {
    issues.push_back({ptr, "found " + config::brief(j) + ", expected an array of factor names"});
    return out;
  }
  for (std::size_t i = 0; i < j.size(); ++i) {
    const std::string p = ptr + "/" + std::to_string(i);
    Factors probe;
    if (!j[i].is_string() || !toggle(probe, j[i].get<std::string>())) {
      const std::string s = j[i].is_string() ? j[i].get<std::string>() : j[i].dump();
      issues.push_back({p, "found " + config::brief(j[i]) +
                               ", expected a factor name (did you mean \"" +
                               config::closest_key(s, factor_names()) + "\"?)"});
      continue;
    }
    const auto name = j[i].get<std::string>();
    if (std::find(out.begin(), out.end(), name) != out.end()) {
      issues.push_back({p, "found \"" + name + "\" twice, expected each factor once"});
      continue;
    }
    out.push_back(name);
  }
  return out;
}

}  // namespace

std::string variant_name(const Factors& f) {
  std::string s;
  Factors copy = f;
  for (const char* n : kFactorNames)
    if (*toggle(copy, n)) {
      if (!s.empty()) s.push_back('+');
      s.append(n);
    }
  return s.empty() ? "simplified" : s;
}

VariantSet read_variants(const json& j, std::vector<config::Issue>& issues,
                         const std::string& prefix) {
  VariantSet set;
  if (!j.is_object()) {
    issues.push_back({prefix, "found " + config::brief(j) +
                                  ", expected an object with full_factorial, one_at_a_time or "
                                  "variants"});
    set.variants.push_back({"simplified", {}});
    return set;
  }
  const std::vector<std::string> keys{"full_factorial", "one_at_a_time", "variants",
                                      "reference",      "baseline",      "order"};
  int forms = 0;
  // Toggles kept on in every generated variant (one_at_a_time and full_factorial only).
  Factors base;
  const auto bit = j.find("baseline");
  if (bit != j.end()) {
    base = config::read_factors(*bit, issues, prefix + "/baseline");
    if (j.contains("variants"))
      issues.push_back({prefix + "/baseline",
                        "found a baseline with explicit variants, expected it only with "
                        "one_at_a_time or full_factorial (explicit variants list every toggle)"});
  }
  // A listed toggle must not already be on in the baseline: toggling it would change nothing.
  auto against_baseline = [&](const std::vector<std::string>& t, const std::string& ptr) {
    for (std::size_t i = 0; i < t.size(); ++i) {
      Factors probe = base;
      if (*toggle(probe, t[i]))
        issues.push_back(
            {ptr + "/" + std::to_string(i), "found \"" + t[i] +
                                                "\", which the baseline already turns on; expected "
                                                "toggles that are off in /factors/baseline"});
    }
  };
  for (const auto& [key, value] : j.items()) {
    if (std::find(keys.begin(), keys.end(), key) == keys.end()) {
      issues.push_back({prefix + "/" + config::escape_pointer_token(key),
                        "unknown key \"" + key + "\" (did you mean \"" +
                            config::closest_key(key, keys) + "\"?)"});
      continue;
    }
    if (key == "reference" || key == "baseline" || key == "order") continue;
    ++forms;
    if (key == "full_factorial") {
      const auto t = read_toggles(value, issues, prefix + "/full_factorial");
      if (t.size() > 10) {
        issues.push_back({prefix + "/full_factorial",
                          "found " + std::to_string(t.size()) + " factors, expected at most 10"});
        continue;
      }
      against_baseline(t, prefix + "/full_factorial");
      for (std::uint32_t v = 0; v < (1u << t.size()); ++v) {
        Factors f = base;
        for (std::size_t i = 0; i < t.size(); ++i)
          if (v & (1u << i)) *toggle(f, t[i]) = true;
        set.variants.push_back({variant_name(f), f});
      }
    } else if (key == "one_at_a_time") {
      const auto t = read_toggles(value, issues, prefix + "/one_at_a_time");
      against_baseline(t, prefix + "/one_at_a_time");
      set.variants.push_back({variant_name(base), base});
      for (const auto& name : t) {
        Factors f = base;
        *toggle(f, name) = true;
        set.variants.push_back({variant_name(f), f});
      }
    } else {
      const std::string p = prefix + "/variants";
      if (!value.is_object() || value.empty()) {
        issues.push_back({p, "found " + config::brief(value) +
                                 ", expected a non-empty object {name: {factor: bool}}"});
        continue;
      }
      for (const auto& [name, factors] : value.items()) {
        const auto before = issues.size();
        if (const auto why = detail::name_problem(name); !why.empty())
          issues.push_back({p + "/" + config::escape_pointer_token(name),
                            "found variant name \"" + name + "\", expected " + why});
        Factors f =
            config::read_factors(factors, issues, p + "/" + config::escape_pointer_token(name));
        if (issues.size() > before) continue;  // unreadable: no duplicate check, no variant
        for (const auto& other : set.variants)
          if (other.factors == f)
            issues.push_back(
                {p + "/" + config::escape_pointer_token(name),
                 "same factors as variant \"" + other.name + "\", expected distinct variants"});
        set.variants.push_back({name, f});
      }
    }
  }
  // The order of explicit variants (= their variant ids). A JSON object has none once read, so
  // load_study writes the order of the file's text here; without it, names sort alphabetically.
  if (auto it = j.find("order"); it != j.end()) {
    const std::string p = prefix + "/order";
    if (!j.contains("variants")) {
      issues.push_back({p,
                        "found an order without explicit variants, expected it only with "
                        "/factors/variants (generated variants have a fixed order)"});
    } else if (!it->is_array()) {
      issues.push_back({p, "found " + config::brief(*it) + ", expected an array of variant names"});
    } else if (const auto& value = j["variants"]; value.is_object() && !value.empty()) {
      std::vector<Variant> ordered;
      bool ok = it->size() == set.variants.size();
      for (std::size_t i = 0; ok && i < it->size(); ++i) {
        const auto& n = (*it)[i];
        const auto pos =
            n.is_string()
                ? std::find_if(set.variants.begin(), set.variants.end(),
                               [&](const Variant& v) { return v.name == n.get<std::string>(); })
                : set.variants.end();
        const bool repeated = pos != set.variants.end() &&
                              std::any_of(ordered.begin(), ordered.end(),
                                          [&](const Variant& v) { return v.name == pos->name; });
        if (pos == set.variants.end() || repeated) {
          ok = false;
          break;
        }
        ordered.push_back(*pos);
      }
      if (ok) {
        set.variants = std::move(ordered);
      } else {
        std::string names;
        for (const auto& v : set.variants) names += (names.empty() ? "" : ", ") + v.name;
        issues.push_back({p, "found " + config::brief(*it) +
                                 ", expected each variant name exactly once (" + names + ")"});
      }
    }
  }
  if (forms > 1)
    issues.push_back({prefix, "found " + std::to_string(forms) +
                                  " variant forms, expected exactly one of full_factorial, "
                                  "one_at_a_time, variants"});
  if (set.variants.empty()) {
    if (forms == 0)
      issues.push_back(
          {prefix, "found no variants, expected full_factorial, one_at_a_time or variants"});
    set.variants.push_back({"simplified", {}});
  }
  // Reference: named, or the all-off variant.
  if (auto it = j.find("reference"); it != j.end()) {
    std::vector<std::string> names;
    for (const auto& v : set.variants) names.push_back(v.name);
    const auto pos = it->is_string() ? std::find(names.begin(), names.end(), it->get<std::string>())
                                     : names.end();
    if (pos == names.end()) {
      std::string s = it->is_string() ? it->get<std::string>() : it->dump();
      issues.push_back({prefix + "/reference", "found " + config::brief(*it) +
                                                   ", expected a variant name (did you mean \"" +
                                                   config::closest_key(s, names) + "\"?)"});
    } else {
      set.reference = static_cast<std::size_t>(pos - names.begin());
    }
  } else {
    auto pos = std::find_if(set.variants.begin(), set.variants.end(),
                            [&](const Variant& v) { return v.factors == base; });
    if (pos == set.variants.end())
      issues.push_back({prefix + "/reference",
                        "missing, expected the name of the reference variant (no variant has every "
                        "factor off, or exactly the baseline's)"});
    else
      set.reference = static_cast<std::size_t>(pos - set.variants.begin());
  }
  return set;
}

}  // namespace quadmc::study
