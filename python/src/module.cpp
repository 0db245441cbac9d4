// levysim._levysim: the C++ half of the Python package (python/levysim/__init__.py holds
// the documented API). Runs and sweeps release the GIL and run on a worker thread, while
// the calling thread watches for Ctrl-C (PyErr_CheckSignals) and stops them through
// levysim's own cancel flags.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>

#include "levysim/core/agent.hpp"
#include "levysim/core/levy.hpp"
#include "levysim/core/trial.hpp"
#include "levysim/io/output.hpp"
#include "levysim/io/run_io.hpp"
#include "levysim/io/world_io.hpp"
#include "levysim/physics/agent_quadrotor.hpp"
#include "levysim/render/render.hpp"
#include "levysim/sweep/sweep.hpp"
#include "levysim/version.hpp"
#include "sweep/sweep_internal.hpp"

namespace py = pybind11;
using namespace levysim;

namespace {

// Runs f() on a worker thread with the GIL released; the calling thread checks for
// signals every 50 ms and raises `cancel` on the first KeyboardInterrupt (or any other
// exception a Python signal handler raises), which it keeps to re-raise. Returns whether
// it was interrupted; an exception from f() is re-thrown here.
template <class F>
bool run_watched(F&& f, std::atomic<bool>& cancel, py::object* pending) {
  std::mutex m;
  std::condition_variable cv;
  bool done = false;
  std::exception_ptr error;
  bool interrupted = false;
  {
    py::gil_scoped_release release;
    std::thread worker([&] {
      try {
        f();
      } catch (...) {
        error = std::current_exception();
      }
      const std::lock_guard lock(m);
      done = true;
      cv.notify_all();
    });
    std::unique_lock lock(m);
    while (!done) {
      cv.wait_for(lock, std::chrono::milliseconds(50));
      if (done || interrupted) continue;
      lock.unlock();
      {
        py::gil_scoped_acquire acquire;
        if (PyErr_CheckSignals() != 0) {
          interrupted = true;
          cancel = true;
          // Kept, to be raised (or dropped) once the work has stopped.
          PyObject *type, *value, *trace;
          PyErr_Fetch(&type, &value, &trace);
          PyErr_NormalizeException(&type, &value, &trace);
          if (trace) PyException_SetTraceback(value, trace);
          *pending = py::reinterpret_steal<py::object>(value);
          Py_XDECREF(type);
          Py_XDECREF(trace);
        }
      }
      lock.lock();
    }
    lock.unlock();
    worker.join();
  }
  if (error) std::rethrow_exception(error);
  return interrupted;
}

[[noreturn]] void raise_pending(const py::object& e) {
  PyErr_SetObject(reinterpret_cast<PyObject*>(Py_TYPE(e.ptr())), e.ptr());
  throw py::error_already_set();
}

// A finished run: its world (copied, so the run outlives the caller's World) and result.
struct PyRun {
  World world;
  TrialResult result;
  bool full_logs = true;
};

// The trial's Search stream, as a Python policy sees it.
struct PyRng {
  Rng* rng = nullptr;
  Rng& get() const {
    if (!rng) throw std::runtime_error("this rng belongs to a finished trial");
    return *rng;
  }
};

PyRun run(const World& w, std::uint64_t seed, bool full_logs, py::object policy,
          const std::string& on_interrupt) {
  std::atomic<bool> cancel{false};
  PyRun out{w, {}, full_logs};
  TrialOptions opt{.full_logs = full_logs, .cancel = &cancel};
  // One Python Rng per trial, pointing at the trial's stream only while it runs. The
  // lambda captures by reference: copies of TrialOptions on the worker thread must not
  // touch Python reference counts without the GIL.
  py::object rng_obj = py::cast(PyRng{});
  PyRng& rng_ref = rng_obj.cast<PyRng&>();
  if (!policy.is_none()) {
    const int dims = w.dimensions;
    opt.policy = [&policy, &rng_obj, &rng_ref, dims](const Vec3& p, Rng& rng) -> FlightPlan {
      py::gil_scoped_acquire acquire;
      py::array_t<double> pos(dims);
      for (int i = 0; i < dims; ++i) pos.mutable_at(i) = p[i];
      rng_ref.rng = &rng;
      py::object res = policy(pos, rng_obj);
      auto tuple = res.cast<py::tuple>();
      if (tuple.size() != 2) throw std::invalid_argument("policy: must return (direction, length)");
      const auto d =
          py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(tuple[0]);
      if (!d || d.ndim() != 1 || (d.shape(0) != dims && d.shape(0) != 3))
        throw std::invalid_argument(
            fmt::format("policy: the direction must be an array of {} numbers", dims));
      Vec3 dir = Vec3::Zero();
      for (py::ssize_t i = 0; i < d.shape(0); ++i) dir[i] = d.at(i);
      return {dir, tuple[1].cast<double>()};
    };
  }
  py::object pending;
  bool interrupted = false;
  try {
    interrupted =
        run_watched([&] { out.result = run_trial(out.world, seed, opt); }, cancel, &pending);
  } catch (...) {
    rng_ref.rng = nullptr;
    throw;
  }
  rng_ref.rng = nullptr;  // a policy that kept the rng cannot draw from a finished trial
  if (interrupted && on_interrupt != "return") raise_pending(pending);
  return out;
}

py::dict validate_dict(const World& w) {
  py::dict d;
  const double measure = w.arena_measure();
  const double density = static_cast<double>(w.total_rewards()) / measure;
  const double lambda = mean_free_path(density, w.search.detection_radius, w.dimensions);
  d["name"] = w.name;
  d["dimensions"] = w.dimensions;
  d["arena_measure"] = measure;
  d["boundary"] = to_string(w.arena.boundary);
  d["rewards"] = w.total_rewards();
  d["poisson_rewards"] = w.poisson_count();
  d["points"] = w.rewards.points.size();
  py::list clusters;
  for (const auto& c : w.rewards.clusters) {
    const double v =
        w.dimensions == 2 ? M_PI * c.radius * c.radius : 4.0 / 3.0 * M_PI * std::pow(c.radius, 3);
    py::dict cd;
    cd["count"] = c.count;
    cd["density"] = static_cast<double>(c.count) / v;
    clusters.append(cd);
  }
  d["clusters"] = clusters;
  d["mean_density"] = density;
  d["mean_free_path"] = lambda;
  d["lambda_over_rd"] = lambda / w.search.detection_radius;
  d["policy"] = to_string(w.search.policy);
  if (w.search.policy == Policy::Levy) {
    const PowerLaw law(w.search.mu, w.search.min_flight, w.search.max_flight);
    d["mu"] = w.search.mu;
    d["min_flight"] = w.search.min_flight;
    d["max_flight"] = w.search.max_flight;
    d["mean_flight"] = law.mean();
  }
  d["detection_radius"] = w.search.detection_radius;
  d["collect_radius"] = w.search.collect_radius;
  d["restart_distance"] = w.search.restart_distance;
  d["foraging"] = to_string(w.search.foraging);
  d["speed"] = w.search.speed;
  d["stop_when"] = to_string(w.stop.when);
  d["max_time"] = w.stop.max_time;
  d["agent"] = to_string(w.agent.type);
  return d;
}

py::dict sweep(const std::string& world_path, const std::vector<std::string>& sets,
               const std::vector<std::string>& axes, int trials, int threads,
               const std::string& out, bool resume, bool force) {
  SweepOptions o;
  o.world = world_path;
  o.sets = sets;
  for (const auto& a : axes) o.axes.push_back(parse_grid_axis(a));
  o.trials = trials;
  o.threads = threads;
  o.out = out;
  o.resume = resume;
  o.force = force;
  std::atomic<bool> cancel{false};
  o.cancel = &cancel;
  SweepSummary s;
  py::object pending;
  const bool interrupted = run_watched([&] { s = run_sweep(o); }, cancel, &pending);
  if (interrupted) raise_pending(pending);  // the finished trials are in out/sweep.db
  py::dict d;
  d["total"] = s.total, d["ran"] = s.ran, d["skipped"] = s.skipped, d["failed"] = s.failed;
  d["wall_time"] = s.wall_time;
  d["workers"] = s.workers;
  return d;
}

}  // namespace

PYBIND11_MODULE(_levysim, m) {
  m.doc() = "levysim's C++ core; use the levysim package, not this module.";
  register_quadrotor_agent();
  // WorldError is a ValueError with the CLI's message; RunError and the other
  // std::invalid_argument errors arrive as ValueError too.
  py::register_exception<WorldError>(m, "WorldError", PyExc_ValueError);
  m.attr("__version__") = version_string();
  m.attr("METRICS") = detail::kMetrics;
  m.attr("STATUSES") = detail::kStatuses;

  py::class_<World>(m, "World")
      .def_readonly("name", &World::name)
      .def_readonly("seed", &World::seed)
      .def_readonly("dimensions", &World::dimensions)
      .def("to_json", [](const World& w) { return world_to_json(w).dump(); });

  py::class_<PyRng>(m, "Rng",
                    "The trial's own seeded random stream (xoshiro256**), as a policy sees it.")
      .def(
          "uniform", [](PyRng& r) { return r.get().uniform(); }, "Uniform in [0, 1).")
      .def(
          "normal", [](PyRng& r) { return r.get().normal(); },
          "Standard normal (polar Box-Muller).")
      .def(
          "exponential", [](PyRng& r, double mean) { return r.get().exponential(mean); },
          py::arg("mean"), "Exponential with the given mean.");

  py::class_<PyRun>(m, "RunResult")
      .def_property_readonly("summary_json",
                             [](const PyRun& r) { return summary_json(r.world, r.result).dump(); })
      .def("log_csv",
           [](const PyRun& r, const std::string& log) {
             if (!r.full_logs)
               throw std::invalid_argument("this run kept summary logs only (logs='summary')");
             return py::bytes(log_csv(r.world, r.result, log));
           })
      .def("save",
           [](const PyRun& r, const std::string& dir) {
             py::gil_scoped_release release;
             write_run(dir, r.world, r.result, r.full_logs);
           })
      .def("render",
           [](const PyRun& r, const std::string& dir, const RenderOptions& o) {
             if (!r.full_logs)
               throw std::invalid_argument("render needs logs='full' (it draws the logs)");
             py::gil_scoped_release release;
             Renderer renderer(o);
             return renderer.render_all(run_data(r.world, r.result), dir);
           })
      .def_property_readonly("status", [](const PyRun& r) { return to_string(r.result.status); });

  py::class_<RenderOptions>(m, "RenderOptions")
      .def(py::init<>())
      .def_readwrite("width", &RenderOptions::width)
      .def_readwrite("height", &RenderOptions::height)
      .def_property(
          "theme", [](const RenderOptions& o) { return o.theme == Theme::Dark ? "dark" : "light"; },
          [](RenderOptions& o, const std::string& t) {
            if (t != "light" && t != "dark")
              throw std::invalid_argument("theme: must be light or dark, got " + t);
            o.theme = t == "dark" ? Theme::Dark : Theme::Light;
          })
      .def_property(
          "color_by",
          [](const RenderOptions& o) { return o.color_by == ColorBy::Time ? "time" : "mode"; },
          [](RenderOptions& o, const std::string& c) {
            if (c != "mode" && c != "time")
              throw std::invalid_argument("color_by: must be mode or time, got " + c);
            o.color_by = c == "time" ? ColorBy::Time : ColorBy::Mode;
          })
      .def_readwrite("view3d", &RenderOptions::view3d_for_2d)
      .def_readwrite("antialias", &RenderOptions::antialias)
      .def_property(
          "camera",
          [](const RenderOptions& o) {
            return std::vector<double>{o.camera.azimuth_deg, o.camera.elevation_deg,
                                       o.camera.distance};
          },
          [](RenderOptions& o, const std::vector<double>& c) {
            if (c.size() < 2 || c.size() > 3)
              throw std::invalid_argument("camera: expected (azimuth, elevation[, distance])");
            o.camera.azimuth_deg = c[0], o.camera.elevation_deg = c[1];
            if (c.size() == 3) o.camera.distance = c[2];
          });

  m.def("load_world", &load_world, py::arg("path"), py::arg("overrides"));
  m.def("load_world_text", &load_world_text, py::arg("text"), py::arg("source"),
        py::arg("overrides"));
  m.def("set_data_dir", &set_data_dir);
  m.def("validate", &validate_dict);
  m.def("run", &run, py::arg("world"), py::arg("seed"), py::arg("full_logs"), py::arg("policy"),
        py::arg("on_interrupt"));
  m.def("sweep", &sweep);
  m.def("describe", [](const std::vector<double>& x) {
    const Stats s = describe(x);
    return py::make_tuple(s.mean, s.sd, s.ci95, s.n);
  });
  m.def("trial_seed", &trial_seed);
}
