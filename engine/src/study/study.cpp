#include "quadmc/study/study.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "quadmc/study/checks.hpp"
#include "read.hpp"

namespace quadmc::study {

using detail::Ctx;
using detail::extremes;
using detail::overlaps;
using nlohmann::json;

namespace {

double morris_pool_cost(std::uint64_t m, std::size_t k) {
  const double kk = static_cast<double>(k);
  return static_cast<double>(m) * static_cast<double>(m) * (kk + 1) * (kk + 1) * kk / 2;
}

constexpr std::uint64_t kSaturated = std::numeric_limits<std::uint64_t>::max();

std::uint64_t mul_sat(std::uint64_t a, std::uint64_t b) {
  if (a != 0 && b > kSaturated / a) return kSaturated;
  return a * b;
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
  std::string names;
  for (const auto& v : variants) names += (names.empty() ? "\"" : ", \"") + v.name + "\"";
  throw std::out_of_range("no variant named \"" + n + "\" in study " + name +
                          "; its variants are " + names);
}

namespace {

Study parse(const json& j, const ParseOptions& options) {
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
  // The base's own physical issues (unprefixed), reported once under /base; a parameter value is
  // then blamed only for the issues it adds, so both come in the same pass.
  std::vector<Issue> base_issues;
  if (base_ok) {
    config::check(s.base, base_issues);
    if (base_issues.empty()) check_flyable(s.base, base_issues, s.warnings);
    for (const auto& i : base_issues) c.add("/base" + i.pointer, i.message);
    for (auto& w : s.warnings) w.pointer = "/base" + w.pointer;
  }
  s.base_json = config::to_json(s.base);
  std::vector<Issue> base_warnings;  // unprefixed, as check_flyable gives them
  for (const auto& w : s.warnings) base_warnings.push_back({w.pointer.substr(5), w.message});

  // Parameters.
  if (auto it = j.find("parameters"); it != j.end()) {
    if (!it->is_array()) {
      c.expected("/parameters", *it, "an array of parameters");
    } else {
      std::vector<std::size_t> index;  // position in the file of each accepted parameter
      for (std::size_t i = 0; i < it->size(); ++i) {
        const auto n = s.parameters.size();
        detail::read_parameter(c, (*it)[i], "/parameters/" + std::to_string(i), s.base_json,
                               s.parameters);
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
        if (!base_ok) continue;  // the base did not read: nothing to patch
        // Physical validity at the ends of the support; flyability at the practical extremes
        // (quantiles 1e-9 and 1 - 1e-9 of a distribution: a one-sided truncated normal mass
        // would otherwise "reach" 1.8e308 kg).
        bool physical = true;
        for (const auto& [value, where] : extremes(s.parameters[a], p)) {
          json patched = s.base_json;
          patched[json::json_pointer(s.parameters[a].pointer)] = value;
          std::vector<Issue> local;
          const FlightConfig cfg = config::read_flight_config(patched, local);
          if (local.empty()) config::check(cfg, local);
          const auto added = std::find_if(local.begin(), local.end(), [&](const Issue& i) {
            return std::find(base_issues.begin(), base_issues.end(), i) == base_issues.end();
          });
          if (added != local.end()) {
            c.add(where, "can take " + config::brief(value) + " at " + s.parameters[a].pointer +
                             ", which makes the config invalid (" + added->pointer + ": " +
                             added->message + ")");
            physical = false;
            break;
          }
        }
        if (!physical || !base_issues.empty()) continue;
        for (const auto& [value, where] : detail::practical_extremes(s.parameters[a], p)) {
          json patched = s.base_json;
          patched[json::json_pointer(s.parameters[a].pointer)] = value;
          std::vector<Issue> local, fly_warnings;
          const FlightConfig cfg = config::read_flight_config(patched, local);
          if (local.empty()) check_flyable(cfg, local, fly_warnings);
          if (!local.empty()) {
            c.add(where, "can take " + config::brief(value) + " at " + s.parameters[a].pointer +
                             ", with which the vehicle cannot fly (" + local.front().pointer +
                             ": " + local.front().message + ")");
            break;
          }
          const auto added =
              std::find_if(fly_warnings.begin(), fly_warnings.end(), [&](const Issue& w) {
                return std::find(base_warnings.begin(), base_warnings.end(), w) ==
                       base_warnings.end();
              });
          if (added != fly_warnings.end() &&
              std::none_of(s.warnings.begin(), s.warnings.end(),
                           // clang 14 cannot capture a structured binding itself: an init-capture.
                           [&at = where](const Issue& x) { return x.pointer == at; }))
            s.warnings.push_back({where, "can take " + config::brief(value) + " at " +
                                             s.parameters[a].pointer + ": " + added->message});
        }
      }
    }
  }

  // Sampling.
  if (auto it = j.find("sampling"); it != j.end()) detail::read_sampling(c, *it, s.sampling);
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
  } else if ((s.sampling.design == DesignKind::saltelli ||
              s.sampling.design == DesignKind::morris) &&
             k == 0) {
    c.add("/sampling/design", "found \"" +
                                  std::string(kDesignNames[static_cast<int>(s.sampling.design)]) +
                                  "\" with no random parameters, expected at least one "
                                  "non-grid parameter");
  } else if (s.sampling.design == DesignKind::morris && s.sampling.morris.pool > 0 &&
             morris_pool_cost(s.sampling.morris.pool, k) > 4e9) {
    c.add("/sampling/pool",
          "found " + std::to_string(s.sampling.morris.pool) + " candidates for " +
              std::to_string(k) +
              " random parameters, expected M^2 (k + 1)^2 k / 2 <= 4e9 (the optimisation "
              "compares every pair of candidates point by point: a few seconds at most)");
  } else if (s.sampling.design == DesignKind::morris && s.sampling.samples > 100000) {
    c.add("/sampling/samples",
          "found " + std::to_string(s.sampling.samples) +
              ", expected at most 100000 trajectories for morris (its levels are held in memory)");
  } else if (s.sampling.design == DesignKind::lhs && s.sampling.samples > 10000000) {
    c.add("/sampling/samples",
          "found " + std::to_string(s.sampling.samples) +
              ", expected at most 10000000 for lhs (its permutations are held in memory)");
  } else if (s.sampling.samples <= (std::uint64_t{1} << 31)) {
    s.design.emplace(s.sampling.design, s.sampling.samples, k, s.seed, s.sampling.scramble,
                     s.sampling.morris);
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

  // Counts, checked: grid points x design rows x variants must fit in 64 bits.
  std::optional<std::uint64_t> samples, runs;
  if (s.design) {
    std::optional<std::uint64_t> grid = 1;
    for (auto i : s.grid_parameters)
      if (grid) grid = detail::checked_mul(*grid, s.parameters[i].values.size());
    if (grid) samples = detail::checked_mul(*grid, s.design->rows());
    if (samples) runs = detail::checked_mul(*samples, s.variants.size());
    if (!grid) {
      std::string sizes;
      for (auto i : s.grid_parameters)
        sizes += (sizes.empty() ? "" : " x ") + std::to_string(s.parameters[i].values.size());
      c.add("/parameters", "found grid sizes " + sizes +
                               ", whose product does not fit in a 64-bit count; expected fewer "
                               "grid values");
    } else if (!runs) {
      c.add("/sampling/samples",
            "found " + std::to_string(*grid) + " grid point(s) x " +
                std::to_string(s.design->rows()) + " design row(s) x " +
                std::to_string(s.variants.size()) +
                " variant(s), more runs than a 64-bit count holds; expected fewer samples or "
                "grid values");
    }
  }

  // Outputs.
  if (auto it = j.find("outputs"); it != j.end()) detail::read_outputs(c, *it, s.outputs, samples);

  // Size limit.
  if (runs) {
    if (*runs > options.max_runs && !s.sampling.allow_large && !options.allow_large)
      c.add("/sampling/samples",
            "found " + std::to_string(*runs) + " runs (" + std::to_string(*samples) +
                " samples x " + std::to_string(s.variants.size()) +
                " variants), expected at most " + std::to_string(options.max_runs) +
                "; set /sampling/allow_large to true or pass --allow-large");
    // Accepted above the default limit (by flag or a raised limit): the canonical form records
    // that, so a rerun from it is accepted with default options.
    if (*runs > ParseOptions{}.max_runs) s.sampling.allow_large = true;
  }

  if (!issues.empty()) throw ValidationError(std::move(issues));
  for (auto& w : inert_parameters(s)) s.warnings.push_back(std::move(w));

  // Canonical form: every default explicit, so a later change of defaults cannot change a rerun.
  json params = json::array();
  for (const auto& p : s.parameters) params.push_back(p.to_json());
  json factors = j.contains("factors")
                     ? j["factors"]
                     : json{{"variants", {{"simplified", config::to_json(Factors{})}}}};
  if (factors.contains("variants")) {
    for (const auto& v : s.variants) factors["variants"][v.name] = config::to_json(v.factors);
    // The variant order, only when it is not the names' sorted order: the canonical form (and
    // hash) of a study whose variants sort as written is the one it had before /factors/order.
    factors.erase("order");
    json order = json::array();
    bool sorted = true;
    for (std::size_t i = 0; i < s.variants.size(); ++i) {
      order.push_back(s.variants[i].name);
      sorted = sorted && (i == 0 || s.variants[i - 1].name < s.variants[i].name);
    }
    if (!sorted) factors["order"] = std::move(order);
  }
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
  if (s.sampling.design == DesignKind::morris) {
    s.canonical["sampling"]["levels"] = s.sampling.morris.levels;
    s.canonical["sampling"]["pool"] = s.sampling.morris.pool;
  }
  return s;
}
}  // namespace

Study parse_study(const json& j, const ParseOptions& options) {
  try {
    return parse(j, options);
  } catch (const ValidationError&) {
    throw;
  } catch (const std::exception& e) {
    // A reader bug must still name the file's problem as a study error, never escape bare.
    throw ValidationError(
        {{"", std::string("could not be read as a study (") + e.what() +
                  "); check it against schemas/study.schema.json, and please report this "
                  "message: the validator should have named the key"}});
  }
}

}  // namespace quadmc::study
