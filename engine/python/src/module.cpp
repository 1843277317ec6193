// PYBIND11_MODULE for quadmc._core; each concept binds itself (bindings.hpp).
#include "bindings.hpp"
#include "quadmc/config/numerics.hpp"
#include "quadmc/version.hpp"

PYBIND11_MODULE(_core, m) {
  m.doc() = "The compiled part of quadmc: use the package quadmc (docs/python.md).";
  m.attr("engine_version") = quadmc::kEngineVersion;
  m.attr("git_commit") = quadmc::kGitCommit;
  m.attr("numerics_version") = quadmc::kNumericsVersion;
  quadmc::python::bind_errors(m);
  quadmc::python::bind_config(m);
  quadmc::python::bind_study(m);
  quadmc::python::bind_flight(m);
  quadmc::python::bind_run(m);
}
