#include "levysim/io/output.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "levysim/core/levy.hpp"
#include "levysim/io/durable.hpp"
#include "levysim/io/world_io.hpp"
#include "levysim/version.hpp"

namespace levysim {
namespace fs = std::filesystem;

AtomicFile::AtomicFile(std::string path)
    : path_(std::move(path)), tmp_(fmt::format("{}.tmp.{}", path_, ::getpid())) {
  file_ = std::fopen(tmp_.c_str(), "wb");
  if (!file_)
    throw std::runtime_error(
        fmt::format("{}: cannot open for writing: {}", tmp_, std::strerror(errno)));
  remember_temporary(tmp_);
  // Test hook: two interrupts in the middle of writing, the second of which ends the
  // process at once (tests/interrupt_test.sh checks that no temporary file is left).
  fault_signal_ = std::getenv("LEVYSIM_FAULT_SIGNAL_IN_WRITE") != nullptr;
}

AtomicFile::~AtomicFile() {
  if (file_) {
    std::fclose(file_);
    std::remove(tmp_.c_str());
    forget_temporary(tmp_);
  }
}

void AtomicFile::write(std::string_view text) {
  if (!file_) throw std::logic_error(fmt::format("{}: write after commit", path_));
  if (std::fwrite(text.data(), 1, text.size(), file_) != text.size())
    throw std::runtime_error(
        fmt::format("{}: write failed (disk full?): {}", tmp_, std::strerror(errno)));
  if (fault_signal_) {
    fault_signal_ = false;
    std::fflush(file_);
    std::raise(SIGINT);
    std::raise(SIGINT);
  }
}

void AtomicFile::commit() {
  if (!file_) throw std::logic_error(fmt::format("{}: committed twice", path_));
  // Flushed and on disk before the rename, so a crash never leaves a short file under
  // the final name.
  const bool ok = std::fflush(file_) == 0 && ::fsync(::fileno(file_)) == 0;
  const int err = errno;
  const bool closed = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!ok || !closed) {
    std::remove(tmp_.c_str());
    forget_temporary(tmp_);
    throw std::runtime_error(
        fmt::format("{}: write failed (disk full?): {}", tmp_, std::strerror(err)));
  }
  std::error_code ec;
  fs::rename(tmp_, path_, ec);
  forget_temporary(tmp_);
  if (ec) {
    std::remove(tmp_.c_str());
    throw std::runtime_error(fmt::format("{}: cannot rename into place: {}", path_, ec.message()));
  }
  // The rename itself is on disk only once the folder is.
  sync_parent_folder(path_);
}

void write_file_atomic(const std::string& path, const std::string& content) {
  AtomicFile f(path);
  f.write(content);
  f.commit();
}

namespace {

using Buf = fmt::memory_buffer;

// Shortest text that reads back to the same double; empty for NaN.
void num(Buf& b, double v) {
  if (std::isnan(v)) return;
  fmt::format_to(std::back_inserter(b), "{}", v);
}

void xyz(Buf& b, const Vec3& p) {
  num(b, p.x());
  b.push_back(',');
  num(b, p.y());
  b.push_back(',');
  num(b, p.z());
}

// The logs stream to their file in blocks of about 1 MB, so a long run's CSV never
// needs a second copy in memory.
template <class Out>
void spill(Buf& b, Out& f, std::size_t at = std::size_t{1} << 20) {
  if (b.size() < at) return;
  f.write(std::string_view(b.data(), b.size()));
  b.clear();
}

const char* trajectory_header(bool vehicle, bool attitude) {
  // The quadrotor adds its attitude (quaternion, body to world), velocity and rotor speeds;
  // with navigation.attitude: imu, the estimated attitude and its error (degrees).
  if (attitude)
    return "t,x,y,z,mode,qw,qx,qy,qz,vx,vy,vz,w1,w2,w3,w4,tracking_error,bx,by,bz,"
           "est_qw,est_qx,est_qy,est_qz,attitude_error_deg,agent\n";
  // `agent` last (the team member, 0 for a single searcher): readers of the columns before
  // it are unchanged.
  return vehicle ? "t,x,y,z,mode,qw,qx,qy,qz,vx,vy,vz,w1,w2,w3,w4,tracking_error,bx,by,bz,agent\n"
                 : "t,x,y,z,mode,agent\n";
}

bool attitude_columns(const World& w) {
  return w.agent.type == AgentType::Quadrotor && w.navigation.attitude == AttitudeSource::Imu;
}

// Each log's rows go to an AtomicFile (run folders) or a StringOut (log_csv).
struct StringOut {
  std::string text;
  void write(std::string_view v) { text.append(v); }
};

template <class Out>
void trajectory_rows(std::span<const TrajectoryPoint> rows, std::span<const VehicleSample> vehicle,
                     bool with_vehicle, bool with_attitude, Out& out) {
  Buf b;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto& v = rows[i];
    num(b, v.t);
    b.push_back(',');
    xyz(b, v.p);
    fmt::format_to(std::back_inserter(b), ",{}", to_string(v.mode));
    if (with_vehicle && i < vehicle.size()) {
      const auto& s = vehicle[i];
      fmt::format_to(
          std::back_inserter(b),
          ",{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g}",
          s.q_WB.w(), s.q_WB.x(), s.q_WB.y(), s.q_WB.z(), s.v_W.x(), s.v_W.y(), s.v_W.z(),
          s.rotor_speeds[0], s.rotor_speeds[1], s.rotor_speeds[2], s.rotor_speeds[3],
          s.tracking_error);
      b.push_back(',');
      xyz(b, s.believed_W);
      if (with_attitude) {
        const auto& e = s.estimated_q_WB;
        fmt::format_to(std::back_inserter(b), ",{:.9g},{:.9g},{:.9g},{:.9g},{:.6g}", e.w(), e.x(),
                       e.y(), e.z(), s.attitude_error * 180 / M_PI);
      }
    } else if (with_vehicle) {
      b.append(std::string_view(",,,,,,,,,,,,,,,"));
      if (with_attitude) b.append(std::string_view(",,,,,"));
    }
    fmt::format_to(std::back_inserter(b), ",{}\n", v.agent);
    spill(b, out);
  }
  spill(b, out, 0);
}

constexpr const char* kFlightsHeader =
    "index,t_start,x0,y0,z0,commanded_length,executed_length,end,"
    "commanded_dx,commanded_dy,commanded_dz,ground_dx,ground_dy,ground_dz,agent\n";

template <class Out>
void flight_rows(std::span<const FlightRecord> rows, Out& out) {
  Buf b;
  for (const auto& f : rows) {
    fmt::format_to(std::back_inserter(b), "{},", f.index);
    num(b, f.t_start);
    b.push_back(',');
    xyz(b, f.p0);
    b.push_back(',');
    num(b, f.commanded_length);
    b.push_back(',');
    num(b, f.executed_length);
    fmt::format_to(std::back_inserter(b), ",{},", to_string(f.end));
    xyz(b, f.commanded);
    b.push_back(',');
    xyz(b, f.ground);
    fmt::format_to(std::back_inserter(b), ",{}\n", f.agent);
    spill(b, out);
  }
  spill(b, out, 0);
}

constexpr const char* kEventsHeader = "t,kind,reward,cluster,x,y,z,agent\n";

template <class Out>
void event_rows(std::span<const Event> rows, Out& out) {
  Buf b;
  for (const auto& e : rows) {
    num(b, e.t);
    fmt::format_to(std::back_inserter(b), ",{},", to_string(e.kind));
    if (e.reward != kNone) fmt::format_to(std::back_inserter(b), "{}", e.reward);
    b.push_back(',');
    if (e.cluster >= 0) fmt::format_to(std::back_inserter(b), "{}", e.cluster);
    b.push_back(',');
    xyz(b, e.p);
    fmt::format_to(std::back_inserter(b), ",{}\n", e.agent);
    spill(b, out);
  }
  spill(b, out, 0);
}

template <class Out>
void rewards_csv(const TrialResult& r, Out& out) {
  Buf b;
  fmt::format_to(std::back_inserter(b), "index,cluster,x,y,z,collected_time\n");
  for (std::size_t i = 0; i < r.rewards.size(); ++i) {
    fmt::format_to(std::back_inserter(b), "{},", i);
    if (r.rewards[i].cluster >= 0)
      fmt::format_to(std::back_inserter(b), "{}", r.rewards[i].cluster);
    b.push_back(',');
    xyz(b, r.rewards[i].position);
    b.push_back(',');
    num(b, r.first_collected[i]);
    b.push_back('\n');
    spill(b, out);
  }
  spill(b, out, 0);
}

}  // namespace

nlohmann::ordered_json summary_json(const World& w, const TrialResult& r) {
  using J = nlohmann::ordered_json;
  J clusters = J::array();
  for (std::size_t k = 0; k < r.clusters.size(); ++k) {
    const auto& c = r.clusters[k];
    clusters.push_back({{"index", k},
                        {"count", c.count},
                        {"collected", c.collected},
                        {"first_detection_time", c.first_detection_time},
                        {"first_detection_distance", c.first_detection_distance},
                        {"first_collection_time", c.first_collection_time},
                        {"first_collection_distance", c.first_collection_distance},
                        {"depleted_time", c.depleted_time},
                        {"first_member", c.first_member}});
  }
  J flights = {{"count", r.flights},
               {"mode_a_distance", r.executed_total},
               {"mean_executed_length", r.flights > 0 ? r.executed_total / r.flights : kNaN}};
  // A custom policy's lengths are not the world's power law: no estimate against it.
  // Nor for a team whose members draw from laws of their own.
  const bool one_law = std::none_of(w.team.members.begin(), w.team.members.end(),
                                    [](const MemberDef& m) { return m.own_search; });
  if (w.search.policy == Policy::Levy && r.custom_policy.empty() && r.finite_flights > 0 &&
      one_law) {
    // From the commanded lengths (the law's samples), never the executed ones.
    const auto est = estimate_mu_from_log_mean(
        r.commanded_log.value() / static_cast<double>(r.finite_flights),
        static_cast<double>(r.finite_flights), w.search.max_flight / w.search.min_flight);
    flights["mu_estimate"] = est.mu;
    flights["mu_standard_error"] = est.standard_error;
  }
  const double density = static_cast<double>(r.rewards_total) / w.arena_measure();
  J out = J{{"status", to_string(r.status)},
            {"time", r.time},
            {"distance", r.distance},
            {"rewards_collected", r.rewards_collected},
            {"rewards_total", r.rewards_total},
            {"visits", r.visits},
            {"efficiency", r.efficiency},
            {"flights", r.flights},
            {"seed", r.seed},
            {"mean_free_path", mean_free_path(density, w.search.detection_radius, w.dimensions)},
            {"flight_lengths", flights},
            {"clusters", clusters},
            {"arrival_order", r.arrival_order},
            {"wall_time", r.wall_time}};
  if (!r.failure.empty()) out["failure"] = r.failure;
  {
    // Per member; the totals above are the team's (a single searcher: one member, the same).
    J members = J::array();
    for (std::size_t k = 0; k < r.team.size(); ++k) {
      const auto& m = r.team[k];
      J start = J::array();
      for (int i = 0; i < w.dimensions; ++i) start.push_back(m.start[i]);
      // A member's own failure; `stopped` for one that was flying when another's failure
      // ended the trial; otherwise the trial's status.
      const bool others_failure = r.status == Status::Crashed || r.status == Status::LostControl ||
                                  r.status == Status::BatteryDepleted;
      const std::string status = m.failed                              ? to_string(*m.failed)
                                 : others_failure && r.team.size() > 1 ? "stopped"
                                                                       : to_string(r.status);
      J member = {{"agent", k},
                  {"start", start},
                  {"distance", m.distance},
                  {"flights", m.flights},
                  {"rewards_collected", m.rewards},
                  {"visits", m.visits},
                  {"efficiency", m.efficiency()},
                  {"status", status}};
      if (!m.failure.empty()) member["failure"] = m.failure;
      members.push_back(member);
    }
    out["team"] = {{"size", r.team.size()}, {"stopped_by", r.stopped_by}, {"members", members}};
  }
  // Flown by a policy from outside levysim: the world's search.policy did not draw them.
  if (!r.custom_policy.empty()) out["custom_policy"] = r.custom_policy;
  // Realised minus commanded displacement over the flights' duration (m/s).
  {
    J drift = J::array();
    for (int i = 0; i < w.dimensions; ++i)
      drift.push_back(r.drift_time > 0 ? r.drift_sum[i] / r.drift_time : 0.0);
    out["mean_drift_velocity"] = drift;
  }
  if (r.quadrotor) {
    const auto& q = r.vehicle;
    out["energy"] = q.energy;
    out["mean_tracking_error"] = q.mean_tracking_error;
    out["max_tracking_error"] = q.max_tracking_error;
    out["max_tilt"] = q.max_tilt * 180 / M_PI;  // degrees
    out["physics_steps"] = q.physics_steps;
    out["mean_navigation_error"] = q.mean_navigation_error;
    if (q.attitude_estimated) {
      out["mean_attitude_error_deg"] = q.mean_attitude_error * 180 / M_PI;
      out["max_attitude_error_deg"] = q.max_attitude_error * 180 / M_PI;
    }
    if (q.battery) {
      // Electrical energy at the battery's terminals, and what the search got for it.
      const double wh = q.electrical_energy / 3600;
      out["battery"] = {
          {"energy_wh", wh},
          {"remaining_charge", q.remaining_charge},
          {"voltage", q.battery_voltage},
          {"rewards_per_wh", wh > 0 ? static_cast<double>(r.rewards_collected) / wh : 0.0}};
    }
    out["real_time_factor"] = r.wall_time > 0 ? r.time / r.wall_time : 0.0;
  }
  out["levysim_version"] = version_string();  // what produced this result
  out["world"] = world_to_json(w);
  return out;
}

namespace {

void make_folder(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec)
    throw std::runtime_error(fmt::format("{}: cannot create output folder: {}", dir, ec.message()));
}

}  // namespace

RunWriter::RunWriter(const std::string& dir, const World& w)
    : dir_((make_folder(dir), dir)),
      vehicle_(w.agent.type == AgentType::Quadrotor),
      attitude_(attitude_columns(w)),
      trajectory_((fs::path(dir) / "trajectory.csv").string()),
      flights_((fs::path(dir) / "flights.csv").string()),
      events_((fs::path(dir) / "events.csv").string()) {
  trajectory_.write(trajectory_header(vehicle_, attitude_));
  flights_.write(kFlightsHeader);
  events_.write(kEventsHeader);
}

void RunWriter::trajectory(std::span<const TrajectoryPoint> rows,
                           std::span<const VehicleSample> vehicle) {
  trajectory_rows(rows, vehicle, vehicle_, attitude_, trajectory_);
}

void RunWriter::flights(std::span<const FlightRecord> rows) {
  flight_rows(rows, flights_);
}

void RunWriter::events(std::span<const Event> rows) {
  event_rows(rows, events_);
}

void RunWriter::finish(const World& w, const TrialResult& r) {
  trajectory(r.trajectory, r.vehicle_log);
  flights(r.flights_log);
  events(r.events);
  trajectory_.commit();
  flights_.commit();
  events_.commit();
  AtomicFile rewards((fs::path(dir_) / "rewards.csv").string());
  rewards_csv(r, rewards);
  rewards.commit();
  // Last, so a folder with a summary.json holds a finished run.
  write_file_atomic((fs::path(dir_) / "summary.json").string(), summary_json(w, r).dump(2) + "\n");
}

void write_run(const std::string& dir, const World& w, const TrialResult& r, bool full_logs) {
  if (full_logs) {
    RunWriter writer(dir, w);
    writer.finish(w, r);
    return;
  }
  make_folder(dir);
  write_file_atomic((fs::path(dir) / "summary.json").string(), summary_json(w, r).dump(2) + "\n");
}

std::string log_csv(const World& w, const TrialResult& r, std::string_view log) {
  StringOut out;
  if (log == "trajectory") {
    const bool vehicle = w.agent.type == AgentType::Quadrotor;
    out.write(trajectory_header(vehicle, attitude_columns(w)));
    trajectory_rows(std::span<const TrajectoryPoint>(r.trajectory), r.vehicle_log, vehicle,
                    attitude_columns(w), out);
  } else if (log == "flights") {
    out.write(kFlightsHeader);
    flight_rows(std::span<const FlightRecord>(r.flights_log), out);
  } else if (log == "events") {
    out.write(kEventsHeader);
    event_rows(std::span<const Event>(r.events), out);
  } else if (log == "rewards") {
    rewards_csv(r, out);
  } else {
    throw std::invalid_argument(
        fmt::format("log_csv: '{}' is not a log (trajectory, flights, events or rewards)", log));
  }
  return std::move(out.text);
}

std::string format_summary(const World& w, const TrialResult& r) {
  std::string s = fmt::format("{} (seed {}, {}D, {} {}): {}\n", w.name, r.seed, w.dimensions,
                              to_string(w.search.policy), w.search.mu, to_string(r.status));
  for (std::size_t k = 0; k < r.clusters.size(); ++k) {
    const auto& c = r.clusters[k];
    if (std::isnan(c.first_detection_time))
      s += fmt::format("  cluster {}: not reached, {}/{} collected\n", k, c.collected, c.count);
    else
      s += fmt::format("  cluster {}: arrival at {:.1f} s after {:.1f} m{}, {}/{} collected{}\n", k,
                       c.first_detection_time, c.first_detection_distance,
                       r.team.size() > 1 ? fmt::format(" (member {})", c.first_member) : "",
                       c.collected, c.count,
                       std::isnan(c.depleted_time)
                           ? std::string()
                           : fmt::format(", depleted at {:.1f} s", c.depleted_time));
  }
  if (r.team.size() > 1) {
    // Per member, then the team's totals; at most 16 lines, then a count.
    for (std::size_t k = 0; k < r.team.size() && k < 16; ++k) {
      const auto& m = r.team[k];
      s += fmt::format("  member {}: {} rewards, {:.1f} m, {} flights, {:.4g} rewards/m{}\n", k,
                       m.rewards, m.distance, m.flights, m.efficiency(),
                       m.failure.empty() ? std::string() : ", " + m.failure);
    }
    if (r.team.size() > 16)
      s += fmt::format("  ... {} more members in summary.json\n", r.team.size() - 16);
  }
  s += fmt::format(
      "  {}: {}/{} rewards, {} visits, {:.1f} s, {:.1f} m, {} flights, {:.4g} rewards/m\n",
      r.team.size() > 1 ? fmt::format("team of {}", r.team.size()) : "total", r.rewards_collected,
      r.rewards_total, r.visits, r.time, r.distance, r.flights, r.efficiency);
  if (r.quadrotor && r.vehicle.battery) {
    const double wh = r.vehicle.electrical_energy / 3600;
    s += fmt::format("  battery: {:.3g} Wh drawn, {:.0f}% left{}, {:.4g} rewards/Wh\n", wh,
                     100 * r.vehicle.remaining_charge,
                     r.status == Status::BatteryDepleted ? " (" + r.failure + ")" : "",
                     wh > 0 ? static_cast<double>(r.rewards_collected) / wh : 0.0);
  }
  if (r.quadrotor && r.vehicle.attitude_estimated)
    s += fmt::format("  attitude estimate: {:.3g} degrees mean error, {:.3g} worst\n",
                     r.vehicle.mean_attitude_error * 180 / M_PI,
                     r.vehicle.max_attitude_error * 180 / M_PI);
  return s;
}

}  // namespace levysim
