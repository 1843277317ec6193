// The engine's ValidationError (every issue, each with its JSON pointer) raised in Python as
// quadmc.ValidationError (quadmc/_errors.py), a ValueError carrying the issues.
#include "bindings.hpp"
#include "quadmc/config/json.hpp"

namespace py = pybind11;

namespace quadmc::python {

void bind_errors(py::module_& m) {
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const config::ValidationError& e) {
      py::list issues;
      for (const auto& i : e.issues) issues.append(py::make_tuple(i.pointer, i.message));
      const py::object cls = py::module_::import("quadmc._errors").attr("ValidationError");
      const py::object error = cls(issues);
      PyErr_SetObject(cls.ptr(), error.ptr());
    }
  });
  m.def(
      "_raise_validation",
      [](const std::string& pointer, const std::string& message) {
        throw config::ValidationError({{pointer, message}});
      },
      "Raise the engine's ValidationError (for tests of the translation).");
}

}  // namespace quadmc::python
