// The /sampling and /outputs sections of a study file (read.hpp).
#include <algorithm>
#include <iterator>

#include "read.hpp"

namespace quadmc::study::detail {

namespace {
// The runner's clock counts nanoseconds in 64 bits (up to 9.2e9 s): stay well inside it.
constexpr double kMaxRunTimeLimit = 1e9;
}  // namespace

std::optional<std::uint64_t> checked_mul(std::uint64_t a, std::uint64_t b) {
  std::uint64_t r = 0;
  if (__builtin_mul_overflow(a, b, &r)) return std::nullopt;
  return r;
}

std::string name_problem(const std::string& name) {
  if (name.empty()) return "a non-empty name";
  if (name.size() > kMaxNameBytes)
    return "a name of at most " + std::to_string(kMaxNameBytes) + " bytes (it has " +
           std::to_string(name.size()) + ")";
  if (name == "." || name == "..") return "a name other than \".\" and \"..\"";
  for (unsigned char ch : name)
    if (ch == '/' || ch < 0x20 || ch == 0x7f)
      return "a name without '/' or control characters (it names an HDF5 dataset or group)";
  return "";
}

namespace {
// /sampling/levels and /sampling/pool: only with the morris design, whose r is /sampling/samples.
void read_morris(Ctx& c, const json& j, SamplingSpec& out) {
  const bool morris = out.design == DesignKind::morris;
  const auto n = j.find("samples");
  const bool n_read = n == j.end() || (n->is_number_integer() && n->get<std::int64_t>() >= 1);
  if (morris && n_read && out.samples < 2)
    c.expected("/sampling/samples", j.value("samples", json(out.samples)),
               "at least 2 trajectories for the morris design (r >= 2: sigma needs two "
               "elementary effects per parameter)");
  for (const char* key : {"levels", "pool"}) {
    const auto it = j.find(key);
    if (it == j.end()) continue;
    const std::string at = std::string("/sampling/") + key;
    if (!morris) {
      c.expected(at, *it, "no " + std::string(key) + " (only the morris design has " + key + ")");
      continue;
    }
    const bool levels = key == std::string("levels");
    const std::int64_t lo = levels ? 2 : static_cast<std::int64_t>(out.samples);
    const std::int64_t hi = levels ? 1000 : static_cast<std::int64_t>(kMaxMorrisPool);
    const bool none = !levels && it->is_number_integer() && it->get<std::int64_t>() == 0;
    if (!none &&
        (!it->is_number_integer() || it->get<std::int64_t>() < lo || it->get<std::int64_t>() > hi))
      c.expected(
          at, *it,
          levels
              ? "an integer number of levels p, 2 <= p <= 1000 (even p recommended)"
              : "an integer pool of candidate trajectories M, r = " + std::to_string(out.samples) +
                    " <= M <= " + std::to_string(kMaxMorrisPool) + " (or 0: no optimisation)");
    else if (levels)
      out.morris.levels = it->get<unsigned>();
    else
      out.morris.pool = it->get<std::uint64_t>();
  }
}
}  // namespace

void read_sampling(Ctx& c, const json& j, SamplingSpec& out) {
  if (!j.is_object()) {
    c.expected("/sampling", j, "an object {design, samples, allow_large}");
  } else {
    c.keys(j, "/sampling", {"design", "samples", "allow_large", "scramble", "levels", "pool"});
    if (auto d = j.find("design"); d != j.end()) {
      const auto* pos = d->is_string() ? std::find(std::begin(kDesignNames), std::end(kDesignNames),
                                                   d->get<std::string>())
                                       : std::end(kDesignNames);
      if (pos == std::end(kDesignNames))
        c.expected("/sampling/design", *d,
                   "one of \"random\", \"lhs\", \"sobol\", \"saltelli\", \"morris\"");
      else
        out.design = static_cast<DesignKind>(pos - std::begin(kDesignNames));
    }
    if (auto n = j.find("samples"); n != j.end()) {
      if (!n->is_number_integer() || n->get<std::int64_t>() < 1)
        c.expected("/sampling/samples", *n, "an integer >= 1");
      else
        out.samples = n->get<std::uint64_t>();
    }
    read_morris(c, j, out);
    if (auto a = j.find("scramble"); a != j.end()) {
      if (!a->is_boolean())
        c.expected("/sampling/scramble", *a, "true or false");
      else
        out.scramble = a->get<bool>();
    }
    if (auto a = j.find("allow_large"); a != j.end()) {
      if (!a->is_boolean())
        c.expected("/sampling/allow_large", *a, "true or false");
      else
        out.allow_large = a->get<bool>();
    }
  }
}

void read_outputs(Ctx& c, const json& j, OutputsSpec& out,
                  std::optional<std::uint64_t> sample_count) {
  if (!j.is_object()) {
    c.expected("/outputs", j, "an object");
  } else {
    c.keys(j, "/outputs",
           {"metrics", "trajectory_samples", "trajectory_decimation", "run_time_limit_s"});
    if (auto m = j.find("metrics"); m != j.end()) {
      if (!m->is_array())
        c.expected("/outputs/metrics", *m, "an array of metric names");
      else
        for (std::size_t i = 0; i < m->size(); ++i) {
          const auto& e = (*m)[i];
          if (!e.is_string() || e.get<std::string>().empty())
            c.expected("/outputs/metrics/" + std::to_string(i), e, "a metric name");
          else if (std::find(out.metrics.begin(), out.metrics.end(), e.get<std::string>()) !=
                   out.metrics.end())
            c.expected("/outputs/metrics/" + std::to_string(i), e, "each metric once");
          else
            out.metrics.push_back(e.get<std::string>());
        }
    }
    if (auto t = j.find("trajectory_samples"); t != j.end()) {
      if (!t->is_array())
        c.expected("/outputs/trajectory_samples", *t, "an array of sample indices");
      else
        for (std::size_t i = 0; i < t->size(); ++i) {
          const auto& e = (*t)[i];
          const std::string p = "/outputs/trajectory_samples/" + std::to_string(i);
          if (!e.is_number_integer() || e.get<std::int64_t>() < 0)
            c.expected(p, e, "a sample index >= 0");
          else if (sample_count && e.get<std::uint64_t>() >= *sample_count)
            c.expected(p, e,
                       "a sample index below the sample count " + std::to_string(*sample_count));
          else
            out.trajectory_samples.push_back(e.get<std::uint64_t>());
        }
      std::sort(out.trajectory_samples.begin(), out.trajectory_samples.end());
      out.trajectory_samples.erase(
          std::unique(out.trajectory_samples.begin(), out.trajectory_samples.end()),
          out.trajectory_samples.end());
    }
    if (auto d = j.find("trajectory_decimation"); d != j.end()) {
      if (!d->is_number_integer() || d->get<std::int64_t>() < 1 || d->get<std::int64_t>() > 1000000)
        c.expected("/outputs/trajectory_decimation", *d, "an integer >= 1");
      else
        out.trajectory_decimation = d->get<int>();
    }
    if (auto l = j.find("run_time_limit_s"); l != j.end()) {
      if (!l->is_number() || !(l->get<double>() > 0.0))
        c.expected("/outputs/run_time_limit_s", *l, "a number of seconds > 0");
      else if (l->get<double>() > kMaxRunTimeLimit)
        c.expected("/outputs/run_time_limit_s", *l,
                   "at most 1e9 s (about 31 years; the runner counts it in nanoseconds)");
      else
        out.run_time_limit_s = l->get<double>();
    }
  }
}

}  // namespace quadmc::study::detail
