// runner::run_study from Python: the GIL released while the samples fly; on the writing thread,
// about every 0.2 s (Progress::Listener), the GIL is taken back to run Python's signal handlers
// (Ctrl-C) and the progress callback. A Python exception from either sets the runner's interrupt:
// the run stops as after SIGINT in `quadmc run` (finished samples flushed, NAME.h5.partial kept,
// resumable) and the exception is raised when run_study has returned.
#include <pybind11/stl.h>

#include <atomic>
#include <optional>
#include <sstream>

#include "bindings.hpp"
#include "quadmc/io/results.hpp"
#include "quadmc/runner/study_runner.hpp"

namespace py = pybind11;

namespace quadmc::python {
namespace {

struct RunArgs {
  std::string output;
  int threads = 0;
  bool resume = false, force = false;
  std::string shard = "0/1";
  std::size_t flush_every = 64;
};

py::dict run(const study::Study& s, const RunArgs& a, const py::object& callback) {
  if (a.threads < 0) throw py::value_error("threads must be >= 0 (0: all cores)");
  if (a.flush_every < 1) throw py::value_error("flush_every must be >= 1");
  std::atomic<bool> stop{false};
  std::optional<py::error_already_set> error;
  std::ostringstream log;
  const auto listen = [&](std::uint64_t done, std::uint64_t failed, std::uint64_t total) {
    if (stop.load()) return;
    py::gil_scoped_acquire gil;
    try {
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
      if (!callback.is_none()) callback(done, failed, total);
    } catch (py::error_already_set& e) {
      error = std::move(e);
      stop = true;
    }
  };
  // Assigned field by field: a field added to RunOptions keeps its default here.
  runner::RunOptions o;
  o.output = a.output;
  o.shard = runner::parse_shard(a.shard);
  o.threads = a.threads;
  o.resume = a.resume;
  o.force = a.force;
  o.progress = runner::ProgressMode::none;
  o.flush_samples = a.flush_every;
  o.interrupt = &stop;
  o.log = &log;
  o.on_progress = listen;
  runner::RunReport r;
  {
    py::gil_scoped_release nogil;
    r = runner::run_study(s, o);
  }
  if (error) {
    py::error_already_set e = std::move(*error);
    error.reset();
    throw e;
  }
  py::dict d;
  d["samples_total"] = r.samples_total;
  d["samples_skipped"] = r.samples_skipped;
  d["runs_done"] = r.runs_done;
  d["runs_failed"] = r.runs_failed;
  d["interrupted"] = r.interrupted;
  d["partial"] = r.partial.string();
  d["log"] = log.str();
  return d;
}

}  // namespace

void bind_run(py::module_& m) {
  m.def(
      "run_study",
      [](const study::Study& s, const std::string& output, int threads, bool resume, bool force,
         const std::string& shard, std::size_t flush_every, const py::object& callback) {
        return run(s, {output, threads, resume, force, shard, flush_every}, callback);
      },
      py::arg("study"), py::arg("output"), py::arg("threads") = 0, py::arg("resume") = false,
      py::arg("force") = false, py::arg("shard") = "0/1", py::arg("flush_every") = 64,
      py::arg("callback") = py::none(),
      "runner::run_study; callback(done, failed, total) on the calling thread.");
  m.def(
      "differences",
      [](const std::string& a, const std::string& b) {
        io::probe_results(a);
        io::probe_results(b);
        return io::differences(io::read_results(a), io::read_results(b));
      },
      py::arg("a"), py::arg("b"),
      "What differs between two results files, wall times and creation times aside.");
}

}  // namespace quadmc::python
