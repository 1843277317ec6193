#pragma once
// quadmc._core: the engine's highest-level calls for the Python package quadmc (engine/python/
// quadmc). JSON crosses the boundary as text (the package dumps and loads it with the json
// module), so the one validation of the engine reads exactly what the CLI reads.

#include <pybind11/pybind11.h>

namespace quadmc::python {

void bind_errors(pybind11::module_& m);  // errors.cpp: ValidationError -> quadmc.ValidationError
void bind_config(pybind11::module_& m);  // config.cpp: defaults, checked configs and factors
void bind_study(pybind11::module_& m);   // study.cpp: load, plan, warnings, estimate
void bind_flight(pybind11::module_& m);  // flight.cpp: one sample's flights with trajectories
void bind_run(pybind11::module_& m);     // run.cpp: run_study, interruptible, with progress

}  // namespace quadmc::python
