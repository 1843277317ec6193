// Studies as the CLI reads them (study/study.hpp): load or parse, the plan's parameter table,
// warnings, and the estimate of `quadmc validate` (runner/estimate.hpp).
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <memory>
#include <thread>

#include "bindings.hpp"
#include "quadmc/runner/estimate.hpp"
#include "quadmc/study/study.hpp"

namespace py = pybind11;

namespace quadmc::python {
namespace {

using StudyPtr = std::shared_ptr<study::Study>;

study::ParseOptions parse_options(std::uint64_t max_runs, bool allow_large) {
  study::ParseOptions po;
  po.max_runs = max_runs;
  po.allow_large = allow_large;
  return po;
}

py::dict estimate(const study::Study& s, unsigned threads, bool timed, double budget_s) {
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  if (!(budget_s > 0)) throw py::value_error("budget_s must be > 0");
  runner::Estimate e;
  {
    py::gil_scoped_release nogil;
    e = timed ? runner::estimate_study(s, threads, budget_s)
              : runner::estimate_resources(s, threads);
  }
  const auto verdict = runner::judge(s, e, s.sampling.allow_large, timed);
  py::dict d;
  d["per_run_s"] = timed ? py::cast(e.per_run_s) : py::none();
  d["total_s"] = timed ? py::cast(e.total_s) : py::none();
  d["threads"] = e.threads;
  d["timed_samples"] = e.timed_samples;
  d["timed_fraction"] = e.timed_fraction;
  d["probe_cut"] = e.probe_cut;
  d["memory_bytes"] = e.memory_bytes;
  d["disk_bytes"] = e.disk_bytes;
  d["trajectory_bytes"] = e.trajectory_bytes;
  d["memory_available"] = e.memory_available;
  d["disk_available"] = e.disk_available;
  d["errors"] = verdict.errors;
  d["warnings"] = verdict.warnings;
  return d;
}

py::array_t<double> plan(const study::Study& s) {
  const std::size_t n = s.sample_count(), p = s.parameters.size();
  py::array_t<double> out({n, p});
  auto a = out.mutable_unchecked<2>();
  for (std::size_t k = 0; k < n; ++k) {
    const auto v = study::sample_values(s, k);
    for (std::size_t j = 0; j < p; ++j) a(k, j) = v[j];
  }
  return out;
}

}  // namespace

void bind_study(py::module_& m) {
  py::class_<study::Study, StudyPtr> c(m, "_Study", "A parsed, validated study (engine side).");
  c.def_readonly("name", &study::Study::name)
      .def_readonly("description", &study::Study::description)
      .def_readonly("seed", &study::Study::seed)
      .def_property_readonly("canonical", [](const study::Study& s) { return s.canonical.dump(); })
      .def_property_readonly("warnings",
                             [](const study::Study& s) {
                               py::list w;
                               for (const auto& i : s.warnings)
                                 w.append(py::make_tuple(i.pointer, i.message));
                               return w;
                             })
      .def_property_readonly("sample_count", &study::Study::sample_count)
      .def_property_readonly("run_count", &study::Study::run_count)
      .def_property_readonly(
          "variants",
          [](const study::Study& s) {
            py::list v;
            for (const auto& x : s.variants)
              v.append(py::make_tuple(x.name, config::to_json(x.factors).dump()));
            return v;
          })
      .def_property_readonly(
          "reference", [](const study::Study& s) { return s.variants[s.reference_variant].name; })
      .def_property_readonly("parameters",
                             [](const study::Study& s) {
                               py::list ps;
                               for (const auto& p : s.parameters)
                                 ps.append(py::make_tuple(p.name, p.pointer, p.describe()));
                               return ps;
                             })
      .def_property_readonly("trajectory_samples",
                             [](const study::Study& s) { return s.outputs.trajectory_samples; })
      .def("sample_values", &study::sample_values, py::arg("sample"))
      .def(
          "config_json",
          [](const study::Study& s, std::uint64_t k) {
            return study::config_json_for_sample(s, k).dump();
          },
          py::arg("sample"))
      .def("plan", &plan)
      .def("estimate", &estimate, py::arg("threads") = 0, py::arg("timed") = true,
           py::arg("budget_s") = 2.0);
  m.def(
      "load_study",
      [](const std::string& path, std::uint64_t max_runs, bool allow_large) {
        return std::make_shared<study::Study>(
            study::load_study(path, parse_options(max_runs, allow_large)));
      },
      py::arg("path"), py::arg("max_runs"), py::arg("allow_large"));
  m.def(
      "parse_study",
      [](const std::string& text, std::uint64_t max_runs, bool allow_large) {
        return std::make_shared<study::Study>(
            study::parse_study(study::parse_json_text(text), parse_options(max_runs, allow_large)));
      },
      py::arg("text"), py::arg("max_runs"), py::arg("allow_large"));
  m.attr("default_max_runs") = study::ParseOptions{}.max_runs;
}

}  // namespace quadmc::python
