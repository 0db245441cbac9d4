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
#include "levysim/physics/obstacles.hpp"
#include "levysim/render/render.hpp"
#include "levysim/render/video.hpp"
#include "levysim/sweep/sweep.hpp"
#include "levysim/version.hpp"
#include "sweep/sweep_internal.hpp"

namespace py = pybind11;
using namespace levysim;

namespace {

// The worker's Python thread while it runs a policy (0: none), so that Ctrl-C can reach
// code the worker runs: Python delivers signals to the main thread only.
struct Worker {
  std::atomic<unsigned long> python_thread{0};
};

// Runs f() on a worker thread with the GIL released; the calling thread checks for
// signals every 50 ms. The first exception a signal handler raises (KeyboardInterrupt
// from Ctrl-C) raises `cancel` and is kept, to be re-raised once the work has stopped;
// each one, the first included, is also sent into a policy the worker may be running.
// Returns whether it was interrupted; an exception from f() is re-thrown here.
template <class F>
bool run_watched(F&& f, std::atomic<bool>& cancel, py::object* pending, Worker* worker_state) {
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
      if (done) continue;
      lock.unlock();
      {
        py::gil_scoped_acquire acquire;
        if (PyErr_CheckSignals() != 0) {
          cancel = true;
          PyObject *type, *value, *trace;
          PyErr_Fetch(&type, &value, &trace);
          PyErr_NormalizeException(&type, &value, &trace);
          if (trace) PyException_SetTraceback(value, trace);
          if (!interrupted) *pending = py::reinterpret_borrow<py::object>(value);
          interrupted = true;
          if (const unsigned long id = worker_state ? worker_state->python_thread.load() : 0)
            PyThreadState_SetAsyncExc(id, type);  // raised in the policy's next bytecode
          Py_XDECREF(type);
          Py_XDECREF(value);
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
    if (!rng)
      throw std::runtime_error(
          "this rng is the trial's stream: it can only be drawn from inside the policy call");
    return *rng;
  }
};

// A policy stopped by Ctrl-C inside its own code: the flight it was drawing never existed.
struct PolicyInterrupted {};

PyRun run(const World& w, std::uint64_t seed, bool full_logs, py::object policy,
          const std::string& policy_name, const std::string& on_interrupt) {
  std::atomic<bool> cancel{false};
  PyRun out{w, {}, full_logs};
  TrialOptions opt{.full_logs = full_logs, .cancel = &cancel};
  Worker worker;
  // One Python Rng per trial, pointing at the trial's stream only during a policy call
  // (kept and used elsewhere, it raises). The lambda captures by reference: copies of
  // TrialOptions on the worker thread must not touch reference counts without the GIL.
  py::object rng_obj = py::cast(PyRng{});
  PyRng& rng_ref = rng_obj.cast<PyRng&>();
  if (!policy.is_none()) {
    const int dims = w.dimensions;
    opt.policy_name = policy_name;
    opt.policy = [&policy, &rng_obj, &rng_ref, &worker, &cancel, dims](const Vec3& p,
                                                                       Rng& rng) -> FlightPlan {
      py::gil_scoped_acquire acquire;
      if (cancel) throw PolicyInterrupted{};
      py::array_t<double> pos(dims);
      for (int i = 0; i < dims; ++i) pos.mutable_at(i) = p[i];
      rng_ref.rng = &rng;
      worker.python_thread = PyThread_get_thread_ident();
      py::object res;
      try {
        res = policy(pos, rng_obj);
      } catch (py::error_already_set& e) {
        worker.python_thread = 0;
        rng_ref.rng = nullptr;
        if (cancel && e.matches(PyExc_KeyboardInterrupt)) throw PolicyInterrupted{};
        throw;
      }
      worker.python_thread = 0;
      rng_ref.rng = nullptr;
      // Whatever came back, a clear ValueError unless it is (direction, length).
      try {
        if (!py::isinstance<py::tuple>(res) && !py::isinstance<py::list>(res))
          throw py::cast_error();
        const auto tuple = py::reinterpret_borrow<py::sequence>(res);
        if (tuple.size() != 2) throw py::cast_error();
        const auto d =
            py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(tuple[0]);
        if (!d || d.ndim() != 1 || d.shape(0) != dims)
          throw std::invalid_argument(
              fmt::format("policy: the direction must be an array of {} numbers", dims));
        Vec3 dir = Vec3::Zero();
        for (py::ssize_t i = 0; i < d.shape(0); ++i) dir[i] = d.at(i);
        return {dir, tuple[1].cast<double>()};
      } catch (const py::error_already_set&) {  // e.g. float("far") inside the cast
        throw std::invalid_argument(fmt::format(
            "policy: must return (direction, length): an array of {} numbers and a number, "
            "got {}",
            dims, py::repr(res).cast<std::string>().substr(0, 80)));
      } catch (const py::cast_error&) {
        throw std::invalid_argument(fmt::format(
            "policy: must return (direction, length): an array of {} numbers and a number, "
            "got {}",
            dims, py::repr(res).cast<std::string>().substr(0, 80)));
      }
    };
  }
  py::object pending;
  bool interrupted = false;
  try {
    interrupted = run_watched(
        [&] {
          if (policy.is_none()) {
            out.result = run_trial(out.world, seed, opt);
            return;
          }
          // One Python thread state for the whole trial, not one per policy call: the
          // GIL is taken per call, but the state (and threading.local) persists.
          py::gil_scoped_acquire keep;
          py::gil_scoped_release unlocked;
          out.result = run_trial(out.world, seed, opt);
        },
        cancel, &pending, &worker);
  } catch (const PolicyInterrupted&) {
    raise_pending(pending);  // no partial run: the trial stopped inside a policy call
  }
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
               const std::string& out, bool resume, bool force, int curves, double curves_until) {
  SweepOptions o;
  o.curve_samples = curves;
  o.curve_until = curves_until;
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
  const bool interrupted = run_watched([&] { s = run_sweep(o); }, cancel, &pending, nullptr);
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
  register_obstacle_world();
  // WorldError is a ValueError with the CLI's message; RunError and the other
  // std::invalid_argument errors arrive as ValueError too.
  py::register_exception<WorldError>(m, "WorldError", PyExc_ValueError);
  m.attr("__version__") = version_string();
  // The logs' categorical values, from the names levysim writes (never copied by hand).
  m.attr("MODES") = std::vector<std::string>{to_string(Mode::Forage), to_string(Mode::Collect)};
  m.attr("ENDS") = std::vector<std::string>{
      to_string(LegEnd::Completed), to_string(LegEnd::Detection), to_string(LegEnd::Boundary),
      to_string(LegEnd::Stopped),   to_string(LegEnd::Failed),    to_string(LegEnd::Obstacle)};
  {
    std::vector<std::string> kinds;
    for (EventKind k : {EventKind::Detect, EventKind::ModeCollect, EventKind::Approach,
                        EventKind::Collect, EventKind::Visit, EventKind::ClusterFound,
                        EventKind::ClusterDepleted, EventKind::ModeForage, EventKind::End})
      kinds.push_back(to_string(k));
    m.attr("KINDS") = kinds;
  }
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
      .def_readonly("full_logs", &PyRun::full_logs)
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
      .def_property(
          "figsize",
          [](const RenderOptions& o) {
            return fmt::format("{}x{}pt", o.figure.width_pt, o.figure.height_pt);
          },
          [](RenderOptions& o, const std::string& size) {
            const FigureSize f = parse_figsize(size);  // std::invalid_argument: ValueError
            o.figure.width_pt = f.width_pt, o.figure.height_pt = f.height_pt;
          })
      .def_property(
          "dpi", [](const RenderOptions& o) { return o.figure.dpi; },
          [](RenderOptions& o, double dpi) {
            if (!(dpi >= 72 && dpi <= 1200))
              throw std::invalid_argument(fmt::format("dpi: must be from 72 to 1200, got {}", dpi));
            o.figure.dpi = dpi;
          })
      .def_property(
          "formats", [](const RenderOptions& o) { return o.formats; },
          [](RenderOptions& o, const std::vector<std::string>& f) {
            for (const auto& x : f)
              if (x != "png" && x != "svg" && x != "pdf")
                throw std::invalid_argument("formats: each must be png, svg or pdf, got " + x);
            if (f.empty()) throw std::invalid_argument("formats: name at least one");
            o.formats = f;
          })
      .def_property(
          "title", [](const RenderOptions& o) { return o.figure.title; },
          [](RenderOptions& o, bool t) { o.figure.title = t; })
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
        py::arg("policy_name"), py::arg("on_interrupt"));
  m.def("sweep", &sweep, py::arg("world"), py::arg("sets"), py::arg("axes"), py::arg("trials"),
        py::arg("threads"), py::arg("out"), py::arg("resume"), py::arg("force"),
        py::arg("curves") = 0, py::arg("curves_until") = 0.0);
  // Renders a run folder exactly as `levysim render` does (from the files, so a quadrotor's
  // rounded vehicle columns draw the same).
  m.def("render_folder",
        [](const std::string& run_dir, const std::string& out, const RenderOptions& o) {
          const RunData data = load_run(run_dir);
          py::gil_scoped_release release;
          Renderer renderer(o);
          return renderer.render_all(data, out);
        });
  // An animation of a run folder, as `levysim render --animate` writes it.
  m.def("animate_folder", [](const std::string& run_dir, const RenderOptions& o,
                             const std::string& path, double duration, double speedup, double fps,
                             int width, int height, bool view3d, double orbit) {
    // std::invalid_argument (ValueError) for a name that is neither, before the run is read;
    // fps and size 0: the format's defaults, as the CLI's.
    AnimationOptions a = AnimationOptions::defaults_for(video_format_of(path));
    a.path = path, a.duration = duration, a.speedup = speedup;
    if (fps > 0) a.fps = fps;
    if (width > 0) a.width = width, a.height = height;
    a.view3d = view3d, a.orbit_deg = orbit;
    const RunData data = load_run(run_dir);
    AnimationResult res;
    {
      py::gil_scoped_release release;  // held again before the tuple is built
      Renderer renderer(o);
      res = renderer.animate(data, a);
    }
    return py::make_tuple(res.frames, res.duration, res.speedup, res.encoder);
  });
  m.def("describe", [](const std::vector<double>& x) {
    const Stats s = describe(x);
    return py::make_tuple(s.mean, s.sd, s.ci95, s.n);
  });
  m.def("trial_seed", &trial_seed);
}
