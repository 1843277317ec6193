// One sample of a study flown as `quadmc rerun` flies it (runner/rerun.cpp): the scalar flight
// path, every integrator step kept (or every `decimation`-th), the reference flown whenever the
// difference metrics need it. The trajectories become NumPy arrays over the engine's own
// buffers: each array's base is a capsule owning the signal's vector (no copy).
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <optional>

#include "bindings.hpp"
#include "quadmc/flight/flight.hpp"
#include "quadmc/runner/sample_flight.hpp"

namespace py = pybind11;

namespace quadmc::python {
namespace {

py::array adopt(std::vector<double>&& data, std::size_t width) {
  auto* owned = new std::vector<double>(std::move(data));
  const py::capsule owner(owned, [](void* p) { delete static_cast<std::vector<double>*>(p); });
  const auto rows = static_cast<py::ssize_t>(width ? owned->size() / width : 0);
  if (width == 1) return py::array_t<double>({rows}, {sizeof(double)}, owned->data(), owner);
  const auto w = static_cast<py::ssize_t>(width);
  return py::array_t<double>({rows, w},
                             {w * py::ssize_t(sizeof(double)), py::ssize_t(sizeof(double))},
                             owned->data(), owner);
}

runner::SampleOptions rerun_options(const study::Study& s,
                                    const std::optional<std::vector<std::string>>& variants,
                                    int decimation) {
  runner::SampleOptions so;
  so.keep_trajectories = true;
  so.decimation = decimation;
  so.run_time_limit_s = s.outputs.run_time_limit_s;
  so.simd = flight::Simd::scalar;
  if (variants) {
    so.variants.assign(s.variants.size(), false);
    for (const auto& v : *variants) so.variants.at(s.variant_index(v)) = true;
  }
  return so;
}

// The C++ side alone, for the benchmark of docs/python.md: seconds of the fastest of `repeats`
// runner::fly_sample calls (trajectories recorded), no Python object made.
double fly_seconds(const study::Study& s, std::uint64_t sample,
                   const std::optional<std::vector<std::string>>& variants, int decimation,
                   int repeats) {
  const auto so = rerun_options(s, variants, decimation);
  py::gil_scoped_release nogil;
  double best = 1e300;
  for (int i = 0; i < repeats; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    runner::SampleScratch scratch;
    const auto rows = runner::fly_sample(s, sample, so, scratch);
    const auto t1 = std::chrono::steady_clock::now();
    if (!rows) throw std::runtime_error("the flight was interrupted");
    best = std::min(best, std::chrono::duration<double>(t1 - t0).count());
  }
  return best;
}

py::list fly_sample(const study::Study& s, std::uint64_t sample,
                    const std::optional<std::vector<std::string>>& variants, int decimation) {
  if (sample >= s.sample_count())
    throw py::index_error("sample " + std::to_string(sample) + " is not in the study (it has " +
                          std::to_string(s.sample_count()) + " samples)");
  if (decimation < 1) throw py::value_error("decimation must be >= 1");
  const auto so = rerun_options(s, variants, decimation);
  std::optional<io::SampleRows> rows;
  {
    py::gil_scoped_release nogil;
    runner::SampleScratch scratch;
    rows = runner::fly_sample(s, sample, so, scratch);
  }
  if (!rows) throw std::runtime_error("the flight was interrupted");
  const auto& specs = runner::metric_specs();
  py::list out;
  for (auto& t : rows->trajectories) {
    const std::size_t v = s.variant_index(t.variant);
    const auto& run = rows->runs[v];
    py::dict metrics, units;
    for (std::size_t m = 0; m < specs.size(); ++m) {
      metrics[py::str(specs[m].name)] = run.metrics[m];
      units[py::str(specs[m].name)] = specs[m].units;
    }
    py::dict signals;
    for (auto& sig : t.signals) {
      units[py::str(sig.name)] = sig.units;
      signals[py::str(sig.name)] = adopt(std::move(sig.data), sig.width);
    }
    py::dict d;
    d["variant"] = t.variant;
    d["factors"] = config::to_json(t.factors).dump();
    const bool named =
        run.status >= 0 && run.status < std::int32_t(std::size(flight::kStatusNames));
    d["status"] = named ? flight::kStatusNames[run.status] : "not_run";
    d["message"] = run.message;
    d["wall_time_s"] = run.wall_time_s;
    d["metrics"] = metrics;
    d["signals"] = signals;
    d["units"] = units;
    out.append(d);
  }
  return out;
}

}  // namespace

void bind_flight(py::module_& m) {
  m.def("fly_sample", &fly_sample, py::arg("study"), py::arg("sample"),
        py::arg("variants") = py::none(), py::arg("decimation") = 1,
        "Fly one sample of a study as `quadmc rerun` does; one dict per variant asked for.");
  m.def("_fly_seconds", &fly_seconds, py::arg("study"), py::arg("sample"), py::arg("variants"),
        py::arg("decimation"), py::arg("repeats"),
        "Benchmark: the fastest of `repeats` C++ flights of fly_sample, in seconds.");
}

}  // namespace quadmc::python
