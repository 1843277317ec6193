// Configurations and factor switches through the engine's one JSON reader (config/json.hpp):
// the checks of a study's base, so a config Python accepts is a config the CLI accepts.
#include "bindings.hpp"
#include "quadmc/config/json.hpp"
#include "quadmc/study/study.hpp"

namespace py = pybind11;

namespace quadmc::python {

void bind_config(py::module_& m) {
  m.def(
      "default_config", [] { return config::to_json(FlightConfig{}).dump(); },
      "The paper's configuration, every field, as JSON text.");
  m.def(
      "check_config",
      [](const std::string& text) {
        return config::to_json(config::from_json(study::parse_json_text(text))).dump();
      },
      py::arg("text"),
      "Read a configuration (JSON text) over the defaults and check it; returns every field as "
      "JSON text. Raises quadmc.ValidationError naming each problem's pointer.");
  m.def(
      "check_factors",
      [](const std::string& text) {
        return config::to_json(config::factors_from_json(study::parse_json_text(text))).dump();
      },
      py::arg("text"), "Read factor switches (JSON text); returns all five as JSON text.");
  py::list names;
  for (const char* n : kFactorNames) names.append(n);
  m.attr("factor_names") = names;
}

}  // namespace quadmc::python
