// ffmpc.run's compiled half: the steps of `ffmpc run` (apps/ffmpc: the config by path or shipped
// name, the overrides, the built-ins and plugins of the default search path and [plugins], the
// whole config checked, then run_experiment) with the GIL released while the loop runs.
// Ctrl-C (SIGINT) ends the run as it ends `ffmpc run`: the files hold what ran; the Python side
// then raises KeyboardInterrupt.
#include <fmt/format.h>
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include <atomic>
#include <string>
#include <vector>

#include "arrays.hpp"
#include "bindings.hpp"
#include "commands.hpp"
#include "interrupt.hpp"
#include "models.hpp"
#include "run.hpp"
#include "study.hpp"

namespace ffmpc::python {
namespace {

// The command's session plus the contact models registered from Python (models.hpp).
app::Session checked_session(const std::string& config, const std::vector<std::string>& overrides,
                             std::filesystem::path& path) {
  path = value_or_raise(app::resolve_config(config));
  app::Session session = value_or_raise(app::open_session(path, overrides));
  if (auto errors = app::validate(session); !errors.empty()) raise_all(errors);
  return session;
}

py::dict run(const std::string& config, const std::vector<std::string>& overrides,
             const std::string& out, const py::object& progress) {
  std::filesystem::path path;
  PythonErrors* model_errors = &python_model_errors();
  *model_errors = PythonErrors{};
  const app::Session session = checked_session(config, overrides, path);
  std::atomic<bool> stop{false};
  // A progress callback that raised: rethrown once the run has ended.
  std::optional<py::error_already_set> callback_error;
  experiment::RunControl control;
  control.stop = &stop;
  control.progress = [&](double t, double duration) {
    if (app::stop_flag().load()) stop = true;
    if (model_errors->any()) stop = true;
    if (progress.is_none() || callback_error) return;
    const py::gil_scoped_acquire gil;
    try {
      progress(t, duration);
    } catch (py::error_already_set& e) {
      callback_error = std::move(e);
      stop = true;
    }
  };
  Result<app::RunOutcome> outcome;
  {
    const py::gil_scoped_release released;
    const app::InterruptGuard guard;
    outcome = app::run_experiment(session, path, out, control);
  }
  if (callback_error) throw std::move(*callback_error);
  model_errors->raise_if_any();
  if (!outcome) raise(outcome.error());
  py::dict result;
  result["folder"] = outcome->folder.string();
  result["interrupted"] = app::stop_flag().load();
  return result;
}

// `ffmpc study CONFIG --set ... --out OUT --threads N [--keep-logs]`, printing as the command.
py::dict study(const std::string& config, const std::vector<std::string>& overrides,
               const std::string& out, int threads, bool keep_logs, const std::string& progress) {
  // Python models hold the GIL for each call: worker threads would only wait for one another.
  if (python_models_registered()) threads = 1;
  app::StudyOptions options;
  options.config = value_or_raise(app::resolve_config(config)).string();
  options.overrides = overrides;
  options.out = app::output_directory(out, options.config).string();
  options.threads = threads;
  options.keep_logs = keep_logs;
  options.progress = progress;
  int code = 0;
  python_model_errors() = PythonErrors{};
  const app::ReportCapture errors;
  {
    const py::gil_scoped_release released;
    code = app::run_study_command(options);
  }
  python_model_errors().raise_if_any();
  py::dict result;
  result["folder"] = options.out;
  result["exit_code"] = code;
  result["errors"] = errors.messages();
  result["interrupted"] = app::stop_flag().load();
  return result;
}

}  // namespace

void bind_experiment(py::module_& m) {
  m.def("_study", &study, py::arg("config"), py::arg("overrides"), py::arg("out"),
        py::arg("threads"), py::arg("keep_logs"), py::arg("progress"));
  m.def("_run", &run, py::arg("config"), py::arg("overrides"), py::arg("out"), py::arg("progress"));
  m.def(
      "_check",
      [](const std::string& config, const std::vector<std::string>& overrides) {
        std::filesystem::path path;
        python_model_errors() = PythonErrors{};
        (void)checked_session(config, overrides, path);
        python_model_errors().raise_if_any();
        return path.string();
      },
      py::arg("config"), py::arg("overrides"));
}

}  // namespace ffmpc::python
