#include "levysim/io/world_io.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <numbers>
#include <set>
#include <sstream>
#include <variant>

namespace levysim {
namespace {

// yaml-cpp keeps a map's repeated key and answers lookups with the first: the second
// `search:` of a file would be ignored without a word. Every map, at any depth, is checked,
// each node once (an anchor reused many times is one node: walking every use would take
// exponential time on nested reuses).
void refuse_duplicate_keys(const YAML::Node& node, const std::string& source,
                           const std::string& path, std::set<int>& seen_nodes) {
  if (!node.IsSequence() && !node.IsMap()) return;
  const int pos = node.Mark().pos;
  if (pos >= 0 && !seen_nodes.insert(pos).second) return;
  if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i)
      if (node[i].IsMap() || node[i].IsSequence())
        refuse_duplicate_keys(node[i], source, fmt::format("{}[{}]", path, i), seen_nodes);
    return;
  }
  std::map<std::string, int> keys;  // key -> its first line
  for (const auto& kv : node) {
    if (!kv.first.IsScalar()) continue;
    const std::string& key = kv.first.Scalar();
    const auto m = kv.first.Mark();
    const auto [it, fresh] = keys.emplace(key, m.line + 1);
    if (!fresh)
      throw WorldError(fmt::format(
          "{}:{}:{}: {}: the key is given twice (first at line {}): "
          "write it once",
          source, m.line + 1, m.column + 1, path.empty() ? key : path + "." + key, it->second));
    if (kv.second.IsMap() || kv.second.IsSequence())
      refuse_duplicate_keys(kv.second, source, path.empty() ? key : path + "." + key, seen_nodes);
  }
}

void refuse_duplicate_keys(const YAML::Node& node, const std::string& source,
                           const std::string& path) {
  std::set<int> seen;
  refuse_duplicate_keys(node, source, path, seen);
}

const std::map<std::string, std::vector<std::string>>& schema() {
  static const std::map<std::string, std::vector<std::string>> keys = {
      {"",
       {"name", "seed", "dimensions", "arena", "start", "rewards", "obstacles", "search", "agent",
        "wind", "navigation", "stop", "team"}},
      {"team", {"size", "starts", "spread", "members"}},
      {"team.members[]", {"search"}},
      {"obstacles[]", {"box", "cylinder", "terrain"}},
      {"obstacles[].box", {"center", "size", "yaw_deg"}},
      {"obstacles[].cylinder", {"center", "radius", "height", "base"}},
      {"obstacles[].terrain", {"file", "heights", "cell", "origin"}},
      {"wind",
       {"mean", "mean_speed", "heading_deg", "turbulence", "sigma", "length_scale", "airspeed",
        "gusts", "sine"}},
      {"wind.gusts[]", {"start", "duration", "amplitude"}},
      {"wind.sine", {"amplitude", "period"}},
      {"navigation", {"source", "velocity_noise", "bias_walk", "attitude", "estimator"}},
      {"navigation.estimator", {"kp", "ki", "compensate"}},
      {"search.drift", {"velocity", "noise"}},
      {"arena", {"min", "max", "boundary", "altitude", "ground_z"}},
      {"rewards", {"clusters", "poisson", "points"}},
      {"rewards.clusters[]", {"center", "radius", "count", "distribution"}},
      {"rewards.poisson", {"density"}},
      {"search",
       {"policy", "mu", "min_flight", "max_flight", "detection_radius", "collect_radius",
        "restart_distance", "foraging", "collect", "speed", "step_length", "step_distribution",
        "drift", "line_of_sight"}},
      {"agent",
       {"type", "vehicle", "gains", "physics_rate", "control_rate", "log_rate", "acceleration",
        "yaw", "crash_speed", "obstacle_margin", "lost_tilt_deg", "lost_rate", "lost_distance",
        "battery"}},
      {"agent.battery",
       {"name", "capacity_mah", "cells", "soc", "ocv", "resistance", "cutoff", "efficiency",
        "avionics_power", "initial_charge"}},
      {"agent.vehicle.imu",
       {"name", "rate", "gyro_noise", "gyro_bias_walk", "accel_noise", "accel_bias_walk"}},
      {"agent.vehicle",
       {"preset",
        "name",
        "mass",
        "inertia",
        "arm",
        "kf",
        "km",
        "motor_time_constant",
        "rotor_speed_min",
        "rotor_speed_max",
        "drag",
        "collision_radius",
        "rotor_drag",
        "rotor_drag_at",
        "spin",
        "k_h",
        "k_flap",
        "motor_noise",
        "imu",
        "battery"}},
      {"agent.gains",
       {"kp", "kd", "ki", "integral_limit", "integral_band", "k_att", "k_rate", "max_tilt_deg",
        "max_acceleration"}},
      {"stop", {"max_time", "max_flights", "when"}},
  };
  return keys;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

// Degrees to radians as the loader converts them, and back as the shortest decimal that
// converts to exactly the same radians: a world written to summary.json loads back into
// the same bits (35 stays 35, not 35.00000000000001).
double radians(double deg) {
  return deg * (std::numbers::pi / 180);
}
double degrees(double rad) {
  const double d = rad / (std::numbers::pi / 180);
  for (int digits = 1; digits <= 17; ++digits) {
    const double c = std::stod(fmt::format("{:.{}g}", d, digits));
    if (radians(c) == rad) return c;
  }
  return d;
}

// What the user wrote, as a message quotes it: at most 40 characters (a 309-digit number or
// a megabyte string is not echoed back whole).
std::string clip(const std::string& s) {
  return s.size() > 40 ? s.substr(0, 40) + "... (" + std::to_string(s.size()) + " characters)" : s;
}

// Errors raised while reading; formatted with locations at the end.
struct ReadError {
  std::string key;
  std::string message;
  YAML::Mark mark;
};

// Walks the YAML tree, remembering where every key path was written.
class Reader {
 public:
  std::map<std::string, YAML::Mark> marks;

  void record(const std::string& key, const YAML::Node& n) { marks.emplace(key, n.Mark()); }

  [[noreturn]] void fail(const std::string& key, const YAML::Node& n, std::string msg) {
    throw ReadError{key, std::move(msg), n.Mark()};
  }

  // Checks that `n` is a map with only known keys (section names a schema entry).
  void check_map(const YAML::Node& n, const std::string& key, const std::string& section) {
    if (!n.IsMap()) fail(key.empty() ? "(top level)" : key, n, "must be a map of keys");
    const auto& allowed = schema().at(section);
    for (const auto& kv : n) {
      const auto name = kv.first.as<std::string>();
      if (std::find(allowed.begin(), allowed.end(), name) != allowed.end()) continue;
      std::string best;
      std::size_t best_d = 1000;
      for (const auto& a : allowed) {
        const auto d = edit_distance(name, a);
        if (d < best_d) best_d = d, best = a;
      }
      const std::string full = key.empty() ? name : key + "." + name;
      std::string msg = "unknown key";
      if (best_d <= std::max<std::size_t>(2, name.size() / 3))
        msg += fmt::format("; did you mean '{}'?", best);
      else
        msg += fmt::format("; valid keys here: {}", fmt::join(allowed, ", "));
      fail(full, kv.first, msg);
    }
  }

  double number(const YAML::Node& n, const std::string& key) {
    record(key, n);
    if (!n.IsScalar()) fail(key, n, "must be a number");
    const auto& s = n.Scalar();
    // yaml-cpp's own conversion accepts .inf and .nan; reject anything with trailing text.
    double v = 0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(key, n, fmt::format("must be a number, got '{}'", clip(s)));
    }
    return v;
  }

  std::int64_t integer(const YAML::Node& n, const std::string& key) {
    const double v = number(n, key);
    if (!std::isfinite(v) || v != std::floor(v))
      fail(key, n, fmt::format("must be a whole number, got '{}'", clip(n.Scalar())));
    if (std::abs(v) > 9.0e15)  // beyond this, doubles no longer hold every whole number
      fail(key, n, fmt::format("must be at most 9e15 in size, got '{}'", clip(n.Scalar())));
    return static_cast<std::int64_t>(v);
  }

  // A non-negative 64-bit whole number read from its digits (a seed): every value up to
  // 2^64 - 1, none rounded through a double.
  std::uint64_t unsigned64(const YAML::Node& n, const std::string& key) {
    record(key, n);
    const std::string s = n.IsScalar() ? n.Scalar() : std::string();
    std::uint64_t v = 0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (s.empty() || ec != std::errc() || end != s.data() + s.size())
      fail(key, n,
           fmt::format("must be a whole number from 0 to 18446744073709551615, got '{}'", clip(s)));
    return v;
  }

  // A number where null (JSON's stand-in for infinity) means `none`.
  double number_or(const YAML::Node& n, const std::string& key, double none) {
    record(key, n);
    if (n.IsNull()) return none;
    return number(n, key);
  }

  // Lists are bounded before they are read: YAML aliases can make a small file stand for
  // an enormous list (and summary.json would write it all out).
  void at_most(const YAML::Node& n, const std::string& key, std::size_t limit) {
    if (n.size() > limit)
      fail(key, n, fmt::format("has {} items, more than the limit of {}", n.size(), limit));
  }

  std::string text(const YAML::Node& n, const std::string& key) {
    record(key, n);
    if (!n.IsScalar()) fail(key, n, "must be a string");
    return n.Scalar();
  }

  template <class E>
  E choice(const YAML::Node& n, const std::string& key, std::initializer_list<E> options) {
    const auto s = text(n, key);
    std::vector<std::string> names;
    for (E e : options) {
      if (s == to_string(e)) return e;
      names.emplace_back(to_string(e));
    }
    fail(key, n, fmt::format("must be one of {}, got '{}'", fmt::join(names, " | "), clip(s)));
  }

  Vec3 vector(const YAML::Node& n, const std::string& key, int dims) {
    record(key, n);
    if (!n.IsSequence() || static_cast<int>(n.size()) != dims)
      fail(key, n,
           fmt::format("must be a list of {} numbers (dimensions is {}){}", dims, dims,
                       n.IsSequence() ? fmt::format(", got {}", n.size()) : std::string()));
    Vec3 v = Vec3::Zero();
    for (int i = 0; i < dims; ++i) v[i] = number(n[i], fmt::format("{}[{}]", key, i));
    return v;
  }
};

// Fills a vehicle from a map: `preset` (a name) first, then the given fields over it.
VehicleParams read_vehicle(Reader& r, const YAML::Node& n, const std::string& key,
                           const std::string& dir);

// The search keys of map `s` over `d` (schema "search"): the world's `search`, or a team
// member's overrides (`team.members[i].search`) over the world's.
void read_search(Reader& r, const YAML::Node& s, const std::string& key, SearchDef& d, int dims) {
  r.record(key, s);
  r.check_map(s, key, "search");
  if (auto n = s["policy"])
    d.policy = r.choice(n, key + ".policy",
                        {Policy::Levy, Policy::Brownian, Policy::Ballistic, Policy::Lawnmower});
  if (auto n = s["mu"]) d.mu = r.number(n, key + ".mu");
  if (auto n = s["min_flight"]) d.min_flight = r.number(n, key + ".min_flight");
  if (auto n = s["max_flight"]) d.max_flight = r.number_or(n, key + ".max_flight", kInf);
  if (auto n = s["detection_radius"]) d.detection_radius = r.number(n, key + ".detection_radius");
  if (auto n = s["collect_radius"]) d.collect_radius = r.number(n, key + ".collect_radius");
  if (auto n = s["restart_distance"]) d.restart_distance = r.number(n, key + ".restart_distance");
  if (auto n = s["foraging"])
    d.foraging = r.choice(n, key + ".foraging", {Foraging::Destructive, Foraging::NonDestructive});
  if (auto n = s["collect"])
    d.collect = r.choice(n, key + ".collect",
                         {CollectRule::Picked, CollectRule::Arrival, CollectRule::Path});
  if (auto n = s["speed"]) d.speed = r.number(n, key + ".speed");
  if (auto n = s["line_of_sight"]) {
    const std::string v = r.text(n, key + ".line_of_sight");
    if (v != "true" && v != "false")
      r.fail(key + ".line_of_sight", n, fmt::format("must be true or false, got '{}'", clip(v)));
    d.line_of_sight = v == "true";
  }
  if (auto n = s["step_length"]) d.step_length = r.number(n, key + ".step_length");
  if (auto n = s["step_distribution"])
    d.step_distribution = r.choice(n, key + ".step_distribution",
                                   {StepDistribution::Exponential, StepDistribution::Gaussian});
  if (auto dr = s["drift"]) {
    r.record(key + ".drift", dr);
    r.check_map(dr, key + ".drift", "search.drift");
    if (auto n = dr["velocity"]) d.drift_velocity = r.vector(n, key + ".drift.velocity", dims);
    if (auto n = dr["noise"]) d.drift_noise = r.number(n, key + ".drift.noise");
  }
  // Negative sentinels mean "not set"; a user writing a negative value gets a range error.
  for (auto [name, v] : {std::pair{"min_flight", &d.min_flight},
                         {"restart_distance", &d.restart_distance},
                         {"step_length", &d.step_length}})
    if (s[name] && *v < 0) r.fail(key + "." + name, s[name], "must be > 0");
}

std::vector<double> numbers(Reader& r, const YAML::Node& n, const std::string& key) {
  r.record(key, n);
  if (!n.IsSequence()) r.fail(key, n, "must be a list of numbers");
  r.at_most(n, key, 1000);
  std::vector<double> out;
  for (std::size_t i = 0; i < n.size(); ++i)
    out.push_back(r.number(n[i], fmt::format("{}[{}]", key, i)));
  return out;
}

// A battery's fields over `b` (schema "agent.battery"; also a vehicle file's `battery`).
BatteryParams battery_fields(Reader& r, const YAML::Node& n, const std::string& key,
                             BatteryParams b) {
  r.check_map(n, key, "agent.battery");
  if (auto x = n["name"]) b.name = r.text(x, key + ".name");
  if (auto x = n["capacity_mah"]) b.capacity = r.number(x, key + ".capacity_mah") / 1000;
  if (auto x = n["cells"]) {
    const std::int64_t c = r.integer(x, key + ".cells");
    if (c < 1 || c > 24) r.fail(key + ".cells", x, fmt::format("must be from 1 to 24, got {}", c));
    b.cells = static_cast<int>(c);
  }
  if (auto x = n["soc"]) b.soc = numbers(r, x, key + ".soc");
  if (auto x = n["ocv"]) b.ocv = numbers(r, x, key + ".ocv");
  if (auto x = n["resistance"]) b.resistance = r.number(x, key + ".resistance");
  if (auto x = n["cutoff"]) b.cutoff = r.number(x, key + ".cutoff");
  if (auto x = n["efficiency"]) b.efficiency = r.number(x, key + ".efficiency");
  if (auto x = n["avionics_power"]) b.avionics_power = r.number(x, key + ".avionics_power");
  if (auto x = n["initial_charge"]) b.initial_charge = r.number(x, key + ".initial_charge");
  if (b.soc.size() != b.ocv.size()) {
    const bool ocv = static_cast<bool>(n["ocv"]);
    r.fail(key + (ocv ? ".ocv" : ".soc"), ocv ? n["ocv"] : n["soc"],
           fmt::format("has {} entries, {} has {}: one voltage per state of charge",
                       ocv ? b.ocv.size() : b.soc.size(), ocv ? "soc" : "ocv",
                       ocv ? b.soc.size() : b.ocv.size()));
  }
  return b;
}

ImuParams imu_fields(Reader& r, const YAML::Node& n, const std::string& key, ImuParams m) {
  r.check_map(n, key, "agent.vehicle.imu");
  if (auto x = n["name"]) m.name = r.text(x, key + ".name");
  if (auto x = n["rate"]) m.rate = r.number(x, key + ".rate");
  if (auto x = n["gyro_noise"]) m.gyro_noise = r.number(x, key + ".gyro_noise");
  if (auto x = n["gyro_bias_walk"]) m.gyro_bias_walk = r.number(x, key + ".gyro_bias_walk");
  if (auto x = n["accel_noise"]) m.accel_noise = r.number(x, key + ".accel_noise");
  if (auto x = n["accel_bias_walk"]) m.accel_bias_walk = r.number(x, key + ".accel_bias_walk");
  return m;
}

VehicleParams vehicle_fields(Reader& r, const YAML::Node& n, const std::string& key,
                             VehicleParams v) {
  r.check_map(n, key, "agent.vehicle");
  if (auto x = n["name"]) v.name = r.text(x, key + ".name");
  if (auto x = n["mass"]) v.mass = r.number(x, key + ".mass");
  if (auto x = n["inertia"]) v.inertia = r.vector(x, key + ".inertia", 3);
  if (auto x = n["arm"]) v.arm = r.number(x, key + ".arm");
  if (auto x = n["kf"]) v.kf = r.number(x, key + ".kf");
  if (auto x = n["km"]) v.km = r.number(x, key + ".km");
  if (auto x = n["motor_time_constant"])
    v.motor_time_constant = r.number(x, key + ".motor_time_constant");
  if (auto x = n["rotor_speed_min"]) v.rotor_speed_min = r.number(x, key + ".rotor_speed_min");
  if (auto x = n["rotor_speed_max"]) v.rotor_speed_max = r.number(x, key + ".rotor_speed_max");
  if (auto x = n["drag"]) v.drag = r.vector(x, key + ".drag", 3);
  if (auto x = n["collision_radius"]) v.collision_radius = r.number(x, key + ".collision_radius");
  if (auto x = n["rotor_drag"]) v.rotor_drag = r.vector(x, key + ".rotor_drag", 3);
  if (auto x = n["rotor_drag_at"]) {
    const std::string at = r.text(x, key + ".rotor_drag_at");
    if (at != "hubs" && at != "centre")
      r.fail(key + ".rotor_drag_at", x, fmt::format("must be hubs or centre, got '{}'", at));
    v.rotor_drag_at_hubs = at == "hubs";
  }
  if (auto x = n["spin"]) {
    const std::string spin = r.text(x, key + ".spin");
    if (spin != "levysim" && spin != "rotorpy")
      r.fail(key + ".spin", x, fmt::format("must be levysim or rotorpy, got '{}'", spin));
    v.spin_rotorpy = spin == "rotorpy";
  }
  if (auto x = n["k_h"]) v.k_h = r.number(x, key + ".k_h");
  if (auto x = n["k_flap"]) v.k_flap = r.number(x, key + ".k_flap");
  if (auto x = n["motor_noise"]) v.motor_noise = r.number(x, key + ".motor_noise");
  if (auto x = n["imu"]) {
    r.record(key + ".imu", x);
    if (x.IsScalar() && x.Scalar() == "none")
      v.imu.reset();
    else
      v.imu = imu_fields(r, x, key + ".imu", v.imu.value_or(ImuParams{}));
  }
  if (auto x = n["battery"]) {
    r.record(key + ".battery", x);
    if (x.IsScalar() && x.Scalar() == "none")
      v.battery.reset();
    else
      v.battery = battery_fields(r, x, key + ".battery", v.battery.value_or(crazyflie_battery()));
  }
  return v;
}

// A preset by name: vehicles/<name>.yaml beside the world file, else in the data folder,
// else the built-in table (the same numbers; a test keeps them equal).
VehicleParams preset(Reader& r, const YAML::Node& n, const std::string& key,
                     const std::string& dir) {
  const std::string name = r.text(n, key);
  if (name.empty() ||
      name.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_-") != std::string::npos)
    r.fail(key, n,
           fmt::format("'{}' is not a preset name (lower-case letters, digits, _ and -)", name));
  const std::string data = data_dir();
  for (const std::string& base : {dir + "/vehicles", data + "/worlds/vehicles"}) {
    if (base == "/worlds/vehicles") continue;  // no data folder
    const std::string path = base + "/" + name + ".yaml";
    std::ifstream in(path);
    if (!in) continue;
    std::stringstream ss;
    ss << in.rdbuf();
    YAML::Node file;
    try {
      file = YAML::Load(ss.str());
    } catch (const YAML::ParserException& e) {
      throw WorldError(fmt::format("{}:{}:{}: malformed YAML: {}", path, e.mark.line + 1,
                                   e.mark.column + 1, e.msg));
    }
    refuse_duplicate_keys(file, path, "");
    Reader fr;
    try {
      VehicleParams v = vehicle_fields(fr, file, "", VehicleParams{});
      v.name = name;
      return v;
    } catch (const ReadError& e) {
      throw WorldError(fmt::format(
          "{}:{}:{}: {}: {}", path, e.mark.line + 1, e.mark.column + 1,
          e.key.empty() ? "(vehicle)" : e.key.substr(e.key.front() == '.' ? 1 : 0), e.message));
    }
  }
  if (name == "crazyflie") return crazyflie();
  if (name == "hummingbird") return hummingbird();
  r.fail(key, n,
         fmt::format(
             "no vehicle preset '{}' (looked in {}/vehicles/; built in: crazyflie, hummingbird)",
             name, dir));
}

VehicleParams read_vehicle(Reader& r, const YAML::Node& n, const std::string& key,
                           const std::string& dir) {
  r.record(key, n);
  if (n.IsScalar()) return preset(r, n, key, dir);
  if (!n.IsMap()) r.fail(key, n, "must be a preset name or a map of vehicle fields");
  VehicleParams base = crazyflie();
  if (auto p = n["preset"]) base = preset(r, p, key + ".preset", dir);
  return vehicle_fields(r, n, key, base);
}

// A terrain's heights file: rows of comma-separated numbers (m), row j at y = origin.y +
// j cell; blank lines and lines starting with # are skipped. Errors name the file and line.
template <class Fail>
std::vector<std::vector<double>> read_heights(const std::string& path, const std::string& key,
                                              Fail&& fail) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    fail(fmt::format("cannot open the heights file {}: no such file", path));
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec && size > kMaxWorldFileBytes * 4)
    fail(fmt::format("the heights file {} is larger than {} MiB", path,
                     (kMaxWorldFileBytes * 4) >> 20));
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(fmt::format("cannot open the heights file {}", path));
  std::vector<std::vector<double>> rows;
  std::string line;
  std::size_t points = 0;
  for (int n = 1; std::getline(in, line); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (n == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);  // a UTF-8 byte-order mark
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    std::vector<double> row;
    std::size_t pos = 0;
    for (int col = 1;; ++col) {
      const std::size_t end = std::min(line.find(',', pos), line.size());
      std::string cell = line.substr(pos, end - pos);
      const auto a = cell.find_first_not_of(" \t"), b = cell.find_last_not_of(" \t");
      cell = a == std::string::npos ? "" : cell.substr(a, b - a + 1);
      double v = 0;
      const auto [p, e] = std::from_chars(cell.data(), cell.data() + cell.size(), v);
      if (cell.empty() || e != std::errc() || p != cell.data() + cell.size() || !std::isfinite(v))
        throw WorldError(fmt::format("{}:{}: {}: column {}: '{}' is not a finite number of metres",
                                     path, n, key, col, clip(cell)));
      row.push_back(v);
      if (end >= line.size()) break;
      pos = end + 1;
    }
    if (!rows.empty() && row.size() != rows[0].size())
      throw WorldError(
          fmt::format("{}:{}: {}: {} heights, the first row has {}: the grid must "
                      "be rectangular",
                      path, n, key, row.size(), rows[0].size()));
    points += row.size();
    if (points > kMaxTerrainPoints)
      throw WorldError(fmt::format("{}:{}: {}: more than the {} heights a terrain may hold", path,
                                   n, key, kMaxTerrainPoints));
    rows.push_back(std::move(row));
  }
  return rows;
}

World read_world(const YAML::Node& root, Reader& r, const std::string& source_dir) {
  World w;
  r.check_map(root, "", "");
  if (auto n = root["name"]) w.name = r.text(n, "name");
  if (auto n = root["seed"]) {
    w.seed = r.unsigned64(n, "seed");
  }
  if (auto n = root["dimensions"]) {
    const auto d = r.integer(n, "dimensions");
    if (d != 2 && d != 3) r.fail("dimensions", n, fmt::format("must be 2 or 3, got {}", d));
    w.dimensions = static_cast<int>(d);
  }
  const int dims = w.dimensions;
  if (dims == 3) w.arena.min.z() = -100, w.arena.max.z() = 100;

  if (auto a = root["arena"]) {
    r.record("arena", a);
    r.check_map(a, "arena", "arena");
    if (auto n = a["min"]) w.arena.min = r.vector(n, "arena.min", dims);
    if (auto n = a["max"]) w.arena.max = r.vector(n, "arena.max", dims);
    if (auto n = a["boundary"])
      w.arena.boundary = r.choice(n, "arena.boundary",
                                  {Boundary::Truncate, Boundary::Reflect, Boundary::Periodic});
    if (auto n = a["altitude"]) w.arena.altitude = r.number(n, "arena.altitude");
    if (auto n = a["ground_z"]) w.arena.ground_z = r.number_or(n, "arena.ground_z", -kInf);
  }
  if (auto n = root["start"]) w.start = r.vector(n, "start", dims);

  if (auto rw = root["rewards"]) {
    r.record("rewards", rw);
    r.check_map(rw, "rewards", "rewards");
    if (auto cl = rw["clusters"]) {
      r.record("rewards.clusters", cl);
      if (!cl.IsSequence()) r.fail("rewards.clusters", cl, "must be a list of clusters");
      r.at_most(cl, "rewards.clusters", kMaxClusters);
      for (std::size_t k = 0; k < cl.size(); ++k) {
        const auto key = fmt::format("rewards.clusters[{}]", k);
        const auto& c = cl[k];
        r.record(key, c);
        r.check_map(c, key, "rewards.clusters[]");
        ClusterDef def;
        if (!c["center"]) r.fail(key + ".center", c, "is required");
        def.center = r.vector(c["center"], key + ".center", dims);
        if (auto n = c["radius"]) def.radius = r.number(n, key + ".radius");
        if (auto n = c["count"]) def.count = r.integer(n, key + ".count");
        if (auto n = c["distribution"])
          def.distribution =
              r.choice(n, key + ".distribution", {ClusterShape::Uniform, ClusterShape::Gaussian});
        w.rewards.clusters.push_back(def);
      }
    }
    if (auto p = rw["poisson"]) {
      r.check_map(p, "rewards.poisson", "rewards.poisson");
      if (auto n = p["density"]) w.rewards.poisson_density = r.number(n, "rewards.poisson.density");
    }
    if (auto pts = rw["points"]) {
      r.record("rewards.points", pts);
      if (!pts.IsSequence()) r.fail("rewards.points", pts, "must be a list of positions");
      r.at_most(pts, "rewards.points", kMaxPoints);
      for (std::size_t k = 0; k < pts.size(); ++k)
        w.rewards.points.push_back(r.vector(pts[k], fmt::format("rewards.points[{}]", k), dims));
    }
  }

  if (auto ob = root["obstacles"]) {
    r.record("obstacles", ob);
    if (!ob.IsSequence()) r.fail("obstacles", ob, "must be a list of obstacles");
    r.at_most(ob, "obstacles", kMaxObstacles);
    for (std::size_t k = 0; k < ob.size(); ++k) {
      const auto key = fmt::format("obstacles[{}]", k);
      const auto& item = ob[k];
      r.record(key, item);
      r.check_map(item, key, "obstacles[]");
      if (item.size() != 1) r.fail(key, item, "must hold exactly one of box, cylinder or terrain");
      Obstacle o;
      o.name = key;
      if (auto b = item["box"]) {
        const auto bk = key + ".box";
        r.record(bk, b);
        r.check_map(b, bk, "obstacles[].box");
        o.kind = Obstacle::Kind::Box;
        if (!b["center"]) r.fail(bk + ".center", b, "is required");
        if (!b["size"]) r.fail(bk + ".size", b, "is required");
        o.center = r.vector(b["center"], bk + ".center", dims);
        const Vec3 sz = r.vector(b["size"], bk + ".size", dims);
        for (int i = 0; i < dims; ++i) o.size[i] = sz[i];
        if (auto n = b["yaw_deg"]) o.yaw = radians(r.number(n, bk + ".yaw_deg"));
      } else if (auto c = item["cylinder"]) {
        const auto ck = key + ".cylinder";
        r.record(ck, c);
        r.check_map(c, ck, "obstacles[].cylinder");
        o.kind = Obstacle::Kind::Cylinder;
        if (!c["center"]) r.fail(ck + ".center", c, "is required");
        if (!c["radius"]) r.fail(ck + ".radius", c, "is required");
        // The axis's x and y in 2D and 3D alike; in 3D it stands on `base` (default 0).
        o.center = r.vector(c["center"], ck + ".center", 2);
        o.radius = r.number(c["radius"], ck + ".radius");
        if (auto n = c["height"]) {
          o.height = r.number(n, ck + ".height");
        } else if (dims == 3) {
          r.fail(ck + ".height", c, "is required in 3D");
        }
        if (auto n = c["base"]) {
          if (dims == 2) r.fail(ck + ".base", n, "applies to 3D worlds (2D sees footprints)");
          o.base = r.number(n, ck + ".base");
        }
      } else if (auto t = item["terrain"]) {
        const auto tk = key + ".terrain";
        r.record(tk, t);
        r.check_map(t, tk, "obstacles[].terrain");
        if (dims != 3) r.fail(tk, t, "terrain needs a 3D world (dimensions: 3)");
        if (k + 1 != ob.size()) r.fail(tk, t, "must be the last item of obstacles");
        if (!t["cell"]) r.fail(tk + ".cell", t, "is required");
        if (!t["origin"]) r.fail(tk + ".origin", t, "is required");
        if (!t["file"] == !t["heights"])
          r.fail(tk, t, "needs exactly one of file (a CSV of heights) or heights (rows)");
        Terrain ter;
        ter.cell = r.number(t["cell"], tk + ".cell");
        if (!(ter.cell > 0) || !std::isfinite(ter.cell))
          r.fail(tk + ".cell", t["cell"], "must be a finite number of metres > 0");
        const Vec3 org = r.vector(t["origin"], tk + ".origin", 2);
        if (!org.allFinite()) r.fail(tk + ".origin", t["origin"], "must be finite");
        ter.origin = Vec3(org.x(), org.y(), 0);
        std::vector<std::vector<double>> rows;
        if (auto f = t["file"]) {
          const std::string name = r.text(f, tk + ".file");
          const std::string path =
              !name.empty() && name.front() == '/' ? name : source_dir + "/" + name;
          rows = read_heights(path, tk + ".file",
                              [&](const std::string& m) { r.fail(tk + ".file", f, m); });
        } else {
          const auto& h = t["heights"];
          if (!h.IsSequence()) r.fail(tk + ".heights", h, "must be a list of rows of heights");
          r.at_most(h, tk + ".heights", kMaxTerrainPoints);
          std::size_t points = 0;
          for (std::size_t j = 0; j < h.size(); ++j) {
            const auto rk = fmt::format("{}.heights[{}]", tk, j);
            if (!h[j].IsSequence()) r.fail(rk, h[j], "must be a list of heights (m)");
            points += h[j].size();
            if (points > kMaxTerrainPoints)
              r.fail(rk, h[j],
                     fmt::format("more than the {} heights a terrain may hold", kMaxTerrainPoints));
            std::vector<double> row;
            for (std::size_t i = 0; i < h[j].size(); ++i)
              row.push_back(r.number(h[j][i], fmt::format("{}[{}]", rk, i)));
            rows.push_back(std::move(row));
          }
        }
        auto bad = [&](const std::string& m) { r.fail(tk, t, m); };
        if (rows.size() < 2 || rows[0].size() < 2)
          bad("needs at least 2 rows of at least 2 heights");
        if (rows.size() * rows[0].size() > kMaxTerrainPoints)
          bad(fmt::format("{} x {} heights: more than the {} a terrain may hold", rows[0].size(),
                          rows.size(), kMaxTerrainPoints));
        ter.nx = static_cast<int>(rows[0].size());
        ter.ny = static_cast<int>(rows.size());
        for (std::size_t j = 0; j < rows.size(); ++j) {
          if (rows[j].size() != rows[0].size())
            bad(fmt::format("row {} has {} heights, row 0 has {}: the grid must be rectangular", j,
                            rows[j].size(), rows[0].size()));
          for (double v : rows[j]) {
            if (!std::isfinite(v)) bad(fmt::format("row {}: heights must be finite numbers", j));
            ter.heights.push_back(v);
          }
        }
        w.terrain = std::move(ter);
        continue;
      } else {
        r.fail(key, item, "must hold exactly one of box, cylinder or terrain");
      }
      w.obstacles.push_back(std::move(o));
    }
  }

  if (auto s = root["search"]) read_search(r, s, "search", w.search, dims);
  if (auto a = root["agent"]) {
    r.record("agent", a);
    r.check_map(a, "agent", "agent");
    auto& ag = w.agent;
    if (auto n = a["type"])
      ag.type = r.choice(n, "agent.type", {AgentType::Kinematic, AgentType::Quadrotor});
    if (auto n = a["vehicle"]) ag.vehicle = read_vehicle(r, n, "agent.vehicle", source_dir);
    if (auto g = a["gains"]) {
      r.record("agent.gains", g);
      r.check_map(g, "agent.gains", "agent.gains");
      auto& k = ag.gains;
      if (auto n = g["kp"]) k.kp = r.vector(n, "agent.gains.kp", 3);
      if (auto n = g["kd"]) k.kd = r.vector(n, "agent.gains.kd", 3);
      if (auto n = g["ki"]) k.ki = r.vector(n, "agent.gains.ki", 3);
      if (auto n = g["k_att"]) k.k_att = r.vector(n, "agent.gains.k_att", 3);
      if (auto n = g["k_rate"]) k.k_rate = r.vector(n, "agent.gains.k_rate", 3);
      if (auto n = g["integral_limit"])
        k.integral_limit = r.number(n, "agent.gains.integral_limit");
      if (auto n = g["integral_band"]) k.integral_band = r.number(n, "agent.gains.integral_band");
      if (auto n = g["max_tilt_deg"]) k.max_tilt = radians(r.number(n, "agent.gains.max_tilt_deg"));
      if (auto n = g["max_acceleration"])
        k.max_acceleration = r.number(n, "agent.gains.max_acceleration");
    }
    if (auto n = a["physics_rate"]) ag.physics_rate = r.number(n, "agent.physics_rate");
    if (auto n = a["control_rate"]) ag.control_rate = r.number(n, "agent.control_rate");
    if (auto n = a["log_rate"]) ag.log_rate = r.number(n, "agent.log_rate");
    if (auto n = a["acceleration"]) ag.acceleration = r.number(n, "agent.acceleration");
    if (auto n = a["yaw"]) ag.yaw = r.choice(n, "agent.yaw", {YawMode::Hold, YawMode::Along});
    if (auto n = a["crash_speed"]) ag.crash_speed = r.number(n, "agent.crash_speed");
    if (auto n = a["obstacle_margin"]) ag.obstacle_margin = r.number(n, "agent.obstacle_margin");
    if (auto n = a["lost_tilt_deg"]) ag.lost_tilt = radians(r.number(n, "agent.lost_tilt_deg"));
    if (auto n = a["lost_rate"]) ag.lost_rate = r.number(n, "agent.lost_rate");
    if (auto n = a["lost_distance"]) ag.lost_distance = r.number(n, "agent.lost_distance");
    if (auto n = a["battery"]) {
      r.record("agent.battery", n);
      if (n.IsScalar() && n.Scalar() == "none") {
        ag.battery.reset();
      } else if (n.IsScalar() && n.Scalar() == "preset") {
        if (!ag.vehicle.battery)
          r.fail("agent.battery", n,
                 fmt::format("is preset, but the vehicle '{}' has no battery of its own; give "
                             "the battery inline",
                             ag.vehicle.name));
        ag.battery = ag.vehicle.battery;
      } else if (n.IsMap()) {
        // Inline: over the vehicle's own battery when it has one, so a key or two suffice.
        ag.battery =
            battery_fields(r, n, "agent.battery", ag.vehicle.battery.value_or(crazyflie_battery()));
      } else {
        r.fail("agent.battery", n, "must be none, preset or a map of battery fields");
      }
    }
  }
  if (auto wn = root["wind"]) {
    r.record("wind", wn);
    r.check_map(wn, "wind", "wind");
    auto& wd = w.wind;
    if (auto n = wn["mean"]) wd.mean = r.vector(n, "wind.mean", 3);
    if (auto n = wn["mean_speed"]) {
      if (wn["mean"])
        r.fail("wind.mean_speed", n,
               "give wind.mean or wind.mean_speed with heading_deg, not both");
      const double sp = r.number(n, "wind.mean_speed");
      const double hd = wn["heading_deg"] ? r.number(wn["heading_deg"], "wind.heading_deg") : 0.0;
      // Heading: the direction the air moves towards, counter-clockwise from +x.
      wd.mean = Vec3(sp * std::cos(hd * M_PI / 180), sp * std::sin(hd * M_PI / 180), 0);
    } else if (auto h = wn["heading_deg"]) {
      r.fail("wind.heading_deg", h, "needs wind.mean_speed");
    }
    if (auto n = wn["turbulence"])
      wd.turbulence = r.choice(n, "wind.turbulence",
                               {Turbulence::None, Turbulence::Light, Turbulence::Moderate,
                                Turbulence::Severe, Turbulence::Custom});
    if (auto n = wn["sigma"]) {
      wd.sigma = r.vector(n, "wind.sigma", 3);  // overrides a named level's; its length scales stay
      if (!wn["turbulence"]) wd.turbulence = Turbulence::Custom;
    }
    if (auto n = wn["length_scale"]) wd.length_scale = r.vector(n, "wind.length_scale", 3);
    if (auto n = wn["airspeed"]) wd.airspeed = r.number(n, "wind.airspeed");
    if (auto g = wn["gusts"]) {
      r.record("wind.gusts", g);
      if (!g.IsSequence()) r.fail("wind.gusts", g, "must be a list of gusts");
      r.at_most(g, "wind.gusts", kMaxGusts);
      for (std::size_t k = 0; k < g.size(); ++k) {
        const auto key = fmt::format("wind.gusts[{}]", k);
        r.record(key, g[k]);
        r.check_map(g[k], key, "wind.gusts[]");
        GustDef gd;
        if (auto n = g[k]["start"]) gd.start = r.number(n, key + ".start");
        if (auto n = g[k]["duration"]) gd.duration = r.number(n, key + ".duration");
        if (auto n = g[k]["amplitude"]) gd.amplitude = r.vector(n, key + ".amplitude", 3);
        wd.gusts.push_back(gd);
      }
    }
    if (auto sn = wn["sine"]) {
      r.record("wind.sine", sn);
      r.check_map(sn, "wind.sine", "wind.sine");
      if (auto n = sn["amplitude"]) wd.sine_amplitude = r.vector(n, "wind.sine.amplitude", 3);
      if (auto n = sn["period"]) wd.sine_period = r.number(n, "wind.sine.period");
    }
  }
  if (auto nv = root["navigation"]) {
    r.record("navigation", nv);
    r.check_map(nv, "navigation", "navigation");
    if (auto n = nv["source"])
      w.navigation.source =
          r.choice(n, "navigation.source",
                   {NavSource::GroundTruth, NavSource::Odometry, NavSource::AirRelative});
    if (auto n = nv["velocity_noise"])
      w.navigation.velocity_noise = r.number(n, "navigation.velocity_noise");
    if (auto n = nv["bias_walk"]) w.navigation.bias_walk = r.number(n, "navigation.bias_walk");
    if (auto n = nv["attitude"])
      w.navigation.attitude =
          r.choice(n, "navigation.attitude", {AttitudeSource::GroundTruth, AttitudeSource::Imu});
    if (auto e = nv["estimator"]) {
      r.record("navigation.estimator", e);
      r.check_map(e, "navigation.estimator", "navigation.estimator");
      if (auto n = e["kp"]) w.navigation.estimator.kp = r.number(n, "navigation.estimator.kp");
      if (auto n = e["ki"]) w.navigation.estimator.ki = r.number(n, "navigation.estimator.ki");
      if (auto n = e["compensate"]) {
        const std::string c = r.text(n, "navigation.estimator.compensate");
        if (c != "velocity" && c != "none")
          r.fail("navigation.estimator.compensate", n,
                 fmt::format("must be velocity or none, got '{}'", c));
        w.navigation.estimator.compensate = c == "velocity";
      }
    }
  }
  if (auto t = root["team"]) {
    r.record("team", t);
    r.check_map(t, "team", "team");
    auto& team = w.team;
    if (auto n = t["size"]) {
      const auto v = r.integer(n, "team.size");
      if (v < 1 || v > kMaxTeam)
        r.fail("team.size", n, fmt::format("must be from 1 to {}, got {}", kMaxTeam, v));
      team.size = static_cast<int>(v);
    }
    if (auto n = t["starts"]) {
      r.record("team.starts", n);
      if (!n.IsSequence()) r.fail("team.starts", n, "must be a list of positions, one per member");
      r.at_most(n, "team.starts", kMaxTeam);
      for (std::size_t i = 0; i < n.size(); ++i)
        team.starts.push_back(r.vector(n[i], fmt::format("team.starts[{}]", i), dims));
      // An empty list is the default (every member at `start`), as if the key were absent.
      if (!team.starts.empty() && static_cast<int>(team.starts.size()) != team.size)
        r.fail("team.starts", n,
               fmt::format("has {} positions but team.size is {}: give one start per member",
                           team.starts.size(), team.size));
    }
    if (auto n = t["spread"]) {
      team.spread = r.number(n, "team.spread");
      if (!(std::isfinite(team.spread) && team.spread >= 0))
        r.fail("team.spread", n, fmt::format("must be a finite number >= 0, got {}", team.spread));
      if (!team.starts.empty() && team.spread > 0)
        r.fail("team.spread", n, "cannot go with team.starts: give one or the other");
    }
    if (auto n = t["members"]) {
      r.record("team.members", n);
      if (!n.IsSequence()) r.fail("team.members", n, "must be a list of maps, one per member");
      if (static_cast<int>(n.size()) > team.size)
        r.fail("team.members", n,
               fmt::format("has {} entries but team.size is {}", n.size(), team.size));
      for (std::size_t i = 0; i < n.size(); ++i) {
        const std::string key = fmt::format("team.members[{}]", i);
        MemberDef m;
        if (!n[i].IsNull()) {
          r.record(key, n[i]);
          r.check_map(n[i], key, "team.members[]");
          if (auto s = n[i]["search"]) {
            m.own_search = true;
            m.search = w.search;  // the world's keys, then this member's over them
            read_search(r, s, key + ".search", m.search, dims);
          }
        }
        team.members.push_back(std::move(m));
      }
    }
  }
  if (auto s = root["stop"]) {
    r.record("stop", s);
    r.check_map(s, "stop", "stop");
    if (auto n = s["max_time"]) w.stop.max_time = r.number(n, "stop.max_time");
    if (auto n = s["max_flights"]) w.stop.max_flights = r.integer(n, "stop.max_flights");
    if (auto n = s["when"])
      w.stop.when = r.choice(
          n, "stop.when", {StopWhen::AllCollected, StopWhen::AllClustersFound, StopWhen::MaxTime});
  }
  return w;
}

struct Override {
  std::string key, value, text;
};

// Splits "rewards.clusters[1].radius" into map keys and list indices.
std::vector<std::variant<std::string, std::size_t>> split_key(const Override& o) {
  std::vector<std::variant<std::string, std::size_t>> parts;
  std::string cur;
  const auto& k = o.key;
  for (std::size_t i = 0; i < k.size(); ++i) {
    const char ch = k[i];
    if (ch == '.') {
      if (!cur.empty()) parts.emplace_back(cur);
      cur.clear();
    } else if (ch == '[') {
      if (!cur.empty()) parts.emplace_back(cur);
      cur.clear();
      const auto close = k.find(']', i);
      const auto idx = k.substr(i + 1, close == std::string::npos ? 0 : close - i - 1);
      if (close == std::string::npos || idx.empty() ||
          idx.find_first_not_of("0123456789") != std::string::npos)
        throw WorldError(fmt::format("--set {}: bad list index in key '{}'", o.text, k));
      // Found by the fuzzer: stoull threw out_of_range past every handler on 20 digits.
      if (idx.size() > 9)
        throw WorldError(fmt::format("--set {}: list index {} is out of range", o.text, idx));
      parts.emplace_back(static_cast<std::size_t>(std::stoull(idx)));
      i = close;
    } else {
      cur += ch;
    }
  }
  if (!cur.empty()) parts.emplace_back(cur);
  if (parts.empty()) throw WorldError(fmt::format("--set {}: empty key", o.text));
  return parts;
}

void apply_override(YAML::Node root, const Override& o) {
  YAML::Node value;
  try {
    value = YAML::Load(o.value);
  } catch (const YAML::Exception& e) {
    throw WorldError(fmt::format("--set {}: value is not valid YAML: {}", o.text, e.msg));
  }
  refuse_duplicate_keys(value, "--set " + o.text, o.key);
  const auto parts = split_key(o);
  // yaml-cpp nodes are handles: walk by reassigning, creating maps on the way.
  std::vector<YAML::Node> chain{root};
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    YAML::Node cur = chain.back();
    YAML::Node next;
    if (auto* name = std::get_if<std::string>(&parts[i])) {
      if (cur.IsDefined() && !cur.IsNull() && !cur.IsMap())
        throw WorldError(fmt::format("--set {}: '{}' is not a map", o.text, *name));
      next = cur[*name];
    } else {
      const auto idx = std::get<std::size_t>(parts[i]);
      if (!cur.IsSequence() || idx >= cur.size())
        throw WorldError(
            fmt::format("--set {}: list index {} is out of range (the list has {} items)", o.text,
                        idx, cur.IsSequence() ? cur.size() : 0));
      next = cur[idx];
    }
    chain.push_back(next);
  }
  YAML::Node parent = chain.back();
  if (auto* name = std::get_if<std::string>(&parts.back())) {
    // The parent may be a scalar or a list in the file ("search: fast"): found by the
    // fuzzer, where yaml-cpp threw BadSubscript past every handler.
    if (parent.IsDefined() && !parent.IsNull() && !parent.IsMap())
      throw WorldError(fmt::format("--set {}: the value at '{}' is not a map", o.text,
                                   o.key.substr(0, o.key.size() - name->size() - 1)));
    parent[*name] = value;
  } else {
    const auto idx = std::get<std::size_t>(parts.back());
    if (!parent.IsSequence() || idx >= parent.size())
      throw WorldError(fmt::format("--set {}: list index {} is out of range", o.text, idx));
    parent[idx] = value;
  }
}

bool key_under(const std::string& key, const std::string& prefix) {
  if (key.compare(0, prefix.size(), prefix) != 0) return false;
  return key.size() == prefix.size() || key[prefix.size()] == '.' || key[prefix.size()] == '[';
}

std::string locate(const std::string& source, const std::vector<Override>& overrides,
                   const std::map<std::string, YAML::Mark>& marks, const std::string& key,
                   const YAML::Mark* mark) {
  // A --set that wrote this key, or a key under it (a cluster's count, for a problem with
  // the total), is where the user wrote it; the message echoes at most 100 characters.
  auto echo = [](const std::string& t) {
    return "--set " + (t.size() > 100 ? t.substr(0, 100) + "..." : t);
  };
  for (auto it = overrides.rbegin(); it != overrides.rend(); ++it)
    if (key_under(key, it->key)) return echo(it->text);
  for (auto it = overrides.rbegin(); it != overrides.rend(); ++it)
    if (key_under(it->key, key)) return echo(it->text);
  if (mark == nullptr) {
    // The longest recorded key path that contains this key (a problem about a default
    // value points at its parent section, or the file itself).
    std::string probe = key;
    while (!probe.empty()) {
      auto m = marks.find(probe);
      if (m != marks.end()) {
        mark = &m->second;
        break;
      }
      const auto cut = probe.find_last_of(".[");
      probe = cut == std::string::npos ? std::string() : probe.substr(0, cut);
    }
  }
  if (mark == nullptr || mark->line < 0) return source;
  return fmt::format("{}:{}:{}", source, mark->line + 1, mark->column + 1);
}

}  // namespace

const std::vector<std::string>& world_keys(const std::string& section) {
  return schema().at(section);
}

World load_world_text(const std::string& text, const std::string& source,
                      const std::vector<std::string>& override_texts) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw WorldError(fmt::format("{}:{}:{}: malformed YAML: {}", source, e.mark.line + 1,
                                 e.mark.column + 1, e.msg));
  }
  // An empty file (or /dev/null, or a file of comments) is not a world that runs the
  // defaults: it is almost always a mistake.
  if (!root.IsDefined() || root.IsNull())
    throw WorldError(fmt::format(
        "{}: the world file is empty; a world is a YAML map of keys (see worlds/ for examples)",
        source));
  refuse_duplicate_keys(root, source, "");

  std::vector<Override> overrides;
  for (const auto& t : override_texts) {
    const auto eq = t.find('=');
    if (eq == std::string::npos || eq == 0)
      throw WorldError(fmt::format("--set {}: expected key.path=value", t));
    overrides.push_back({t.substr(0, eq), t.substr(eq + 1), t});
    try {
      if (root.IsMap() || root.IsNull()) apply_override(root, overrides.back());
    } catch (const YAML::Exception& e) {  // whatever else yaml-cpp finds in the walk
      throw WorldError(fmt::format("--set {}: {}", t, e.msg));
    }
  }

  Reader reader;
  World world;
  try {
    const auto parent = std::filesystem::path(source).parent_path().string();
    world = read_world(root, reader, parent.empty() ? "." : parent);
  } catch (const ReadError& e) {
    throw WorldError(fmt::format(
        "{}: {}: {}", locate(source, overrides, reader.marks, e.key, &e.mark), e.key, e.message));
  } catch (const YAML::Exception& e) {
    throw WorldError(
        fmt::format("{}:{}:{}: {}", source, e.mark.line + 1, e.mark.column + 1, e.msg));
  }
  const auto problems = validate(world);
  if (!problems.empty()) {
    std::string msg;
    for (const auto& p : problems) {
      if (!msg.empty()) msg += '\n';
      msg += fmt::format("{}: {}: {}", locate(source, overrides, reader.marks, p.key, nullptr),
                         p.key, p.message);
    }
    throw WorldError(msg);
  }
  return world;
}

namespace {
std::mutex g_data_mutex;
std::string g_data_dir;
}  // namespace

std::string data_dir() {
  if (const char* env = std::getenv("LEVYSIM_DATA_DIR"); env && *env) return env;
  const std::lock_guard lock(g_data_mutex);
  return g_data_dir;
}

void set_data_dir(const std::string& dir) {
  const std::lock_guard lock(g_data_mutex);
  g_data_dir = dir;
}

std::string set_data_dir_from_executable(const std::string& exe_dir) {
  namespace fs = std::filesystem;
  // A build tree first: its binary must never pick up an installed levysim beside it.
  for (const fs::path& d :
       {fs::path(exe_dir) / "share/levysim", fs::path(exe_dir) / LEVYSIM_DATA_REL}) {
    std::error_code ec;
    if (fs::is_directory(d / "worlds", ec)) {
      const std::string found = d.lexically_normal().string();
      set_data_dir(found);
      return found;
    }
  }
  return {};
}

World load_world(const std::string& path, const std::vector<std::string>& overrides) {
  std::error_code ec;
  const auto st = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(st))
    throw WorldError(fmt::format("{}: cannot open world file: no such file", path));
  if (std::filesystem::is_directory(st))
    throw WorldError(fmt::format("{}: is a folder, not a world file", path));
  if (!std::filesystem::is_regular_file(st))
    throw WorldError(fmt::format("{}: is not a regular file (a device or a pipe?)", path));
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec && size > kMaxWorldFileBytes)
    throw WorldError(fmt::format("{}: {} bytes, larger than the {} MiB a world file may hold", path,
                                 size, kMaxWorldFileBytes >> 20));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw WorldError(fmt::format("{}: cannot open world file", path));
  std::ostringstream ss;
  ss << in.rdbuf();
  return load_world_text(ss.str(), path, overrides);
}

namespace {

nlohmann::ordered_json battery_json(const BatteryParams& b) {
  return {{"name", b.name},
          {"capacity_mah", b.capacity * 1000},
          {"cells", b.cells},
          {"soc", b.soc},
          {"ocv", b.ocv},
          {"resistance", b.resistance},
          {"cutoff", b.cutoff},
          {"efficiency", b.efficiency},
          {"avionics_power", b.avionics_power},
          {"initial_charge", b.initial_charge}};
}

nlohmann::ordered_json imu_json(const ImuParams& m) {
  return {{"name", m.name},
          {"rate", m.rate},
          {"gyro_noise", m.gyro_noise},
          {"gyro_bias_walk", m.gyro_bias_walk},
          {"accel_noise", m.accel_noise},
          {"accel_bias_walk", m.accel_bias_walk}};
}

nlohmann::ordered_json agent_json(const World& w) {
  using J = nlohmann::ordered_json;
  const auto& a = w.agent;
  if (a.type == AgentType::Kinematic) return J{{"type", "kinematic"}};
  auto v3 = [](const Vec3& v) { return J::array({v.x(), v.y(), v.z()}); };
  const auto& v = a.vehicle;
  const auto& g = a.gains;
  return J{{"type", "quadrotor"},
           {"vehicle",
            {{"name", v.name},
             {"mass", v.mass},
             {"inertia", v3(v.inertia)},
             {"arm", v.arm},
             {"kf", v.kf},
             {"km", v.km},
             {"motor_time_constant", v.motor_time_constant},
             {"rotor_speed_min", v.rotor_speed_min},
             {"rotor_speed_max", v.rotor_speed_max},
             {"drag", v3(v.drag)},
             {"collision_radius", v.collision_radius},
             {"rotor_drag", v3(v.rotor_drag)},
             {"rotor_drag_at", v.rotor_drag_at_hubs ? "hubs" : "centre"},
             {"spin", v.spin_rotorpy ? "rotorpy" : "levysim"},
             {"k_h", v.k_h},
             {"k_flap", v.k_flap},
             {"motor_noise", v.motor_noise},
             {"imu", v.imu ? imu_json(*v.imu) : J("none")},
             {"battery", v.battery ? battery_json(*v.battery) : J("none")}}},
           {"gains",
            {{"kp", v3(g.kp)},
             {"kd", v3(g.kd)},
             {"ki", v3(g.ki)},
             {"integral_limit", g.integral_limit},
             {"integral_band", g.integral_band},
             {"k_att", v3(g.k_att)},
             {"k_rate", v3(g.k_rate)},
             {"max_tilt_deg", degrees(g.max_tilt)},
             {"max_acceleration", g.max_acceleration}}},
           {"physics_rate", a.physics_rate},
           {"control_rate", a.control_rate},
           {"log_rate", a.log_rate},
           {"acceleration", a.acceleration},
           {"yaw", to_string(a.yaw)},
           {"crash_speed", a.crash_speed},
           {"lost_tilt_deg", degrees(a.lost_tilt)},
           {"lost_rate", a.lost_rate},
           {"lost_distance", a.lost_distance},
           {"battery", a.battery ? battery_json(*a.battery) : J("none")}};
}

nlohmann::ordered_json wind_json(const World& w) {
  using J = nlohmann::ordered_json;
  const auto& wd = w.wind;
  auto v3 = [](const Vec3& v) { return J::array({v.x(), v.y(), v.z()}); };
  J gusts = J::array();
  for (const auto& g : wd.gusts)
    gusts.push_back({{"start", g.start}, {"duration", g.duration}, {"amplitude", v3(g.amplitude)}});
  return J{{"mean", v3(wd.mean)},
           {"turbulence", to_string(wd.turbulence)},
           {"sigma", v3(wd.sigma)},
           {"length_scale", v3(wd.length_scale)},
           {"airspeed", wd.airspeed},
           {"gusts", gusts},
           {"sine", {{"amplitude", v3(wd.sine_amplitude)}, {"period", wd.sine_period}}}};
}

}  // namespace

nlohmann::ordered_json world_to_json(const World& w) {
  using J = nlohmann::ordered_json;
  auto vec = [&](const Vec3& v) {
    J a = J::array();
    for (int i = 0; i < w.dimensions; ++i) a.push_back(v[i]);
    return a;
  };
  // JSON has no infinity: an unbounded length is written as null.
  auto num = [](double v) { return std::isfinite(v) ? J(v) : J(nullptr); };
  J clusters = J::array();
  for (const auto& c : w.rewards.clusters)
    clusters.push_back({{"center", vec(c.center)},
                        {"radius", c.radius},
                        {"count", c.count},
                        {"distribution", to_string(c.distribution)}});
  J points = J::array();
  for (const auto& p : w.rewards.points) points.push_back(vec(p));
  J obstacles = J::array();
  for (const auto& o : w.obstacles) {
    if (o.kind == Obstacle::Kind::Box) {
      obstacles.push_back(
          {{"box",
            {{"center", vec(o.center)}, {"size", vec(o.size)}, {"yaw_deg", degrees(o.yaw)}}}});
    } else {
      J c = {{"center", {o.center.x(), o.center.y()}}, {"radius", o.radius}, {"height", o.height}};
      if (w.dimensions == 3) c["base"] = o.base;
      obstacles.push_back({{"cylinder", c}});
    }
  }
  if (const auto& t = w.terrain) {
    // Inline, so the run folder's world stands alone (its file is named beside it).
    J rows = J::array();
    for (int j = 0; j < t->ny; ++j) {
      J row = J::array();
      for (int i = 0; i < t->nx; ++i) row.push_back(t->height(i, j));
      rows.push_back(std::move(row));
    }
    obstacles.push_back(
        {{"terrain",
          {{"origin", {t->origin.x(), t->origin.y()}}, {"cell", t->cell}, {"heights", rows}}}});
  }
  auto search_json = [&](const SearchDef& s) {
    J j{{"policy", to_string(s.policy)},
        {"mu", s.mu},
        {"min_flight", s.min_flight},
        {"max_flight", num(s.max_flight)},
        {"detection_radius", s.detection_radius},
        {"collect_radius", s.collect_radius},
        {"restart_distance", s.restart_distance},
        {"foraging", to_string(s.foraging)},
        {"collect", to_string(s.collect)},
        {"speed", s.speed},
        {"step_length", s.step_length},
        {"step_distribution", to_string(s.step_distribution)},
        {"drift", {{"velocity", vec(s.drift_velocity)}, {"noise", s.drift_noise}}}};
    if (w.has_obstacles()) j["line_of_sight"] = s.line_of_sight;
    return j;
  };
  J out{
      {"name", w.name},
      {"seed", w.seed},
      {"dimensions", w.dimensions},
      {"arena",
       {{"min", vec(w.arena.min)},
        {"max", vec(w.arena.max)},
        {"boundary", to_string(w.arena.boundary)},
        {"altitude", w.arena.altitude},
        {"ground_z", num(w.arena.ground_z)}}},
      {"start", vec(w.start)},
      {"rewards",
       {{"clusters", clusters},
        {"poisson", {{"density", w.rewards.poisson_density}}},
        {"points", points}}},
      {"search", search_json(w.search)},
      {"agent", agent_json(w)},
      {"wind", wind_json(w)},
      {"navigation",
       {{"source", to_string(w.navigation.source)},
        {"velocity_noise", w.navigation.velocity_noise},
        {"bias_walk", w.navigation.bias_walk},
        {"attitude", to_string(w.navigation.attitude)},
        {"estimator",
         {{"kp", w.navigation.estimator.kp},
          {"ki", w.navigation.estimator.ki},
          {"compensate", w.navigation.estimator.compensate ? "velocity" : "none"}}}}},
      {"stop",
       {{"max_time", w.stop.max_time},
        {"max_flights", w.stop.max_flights},
        {"when", to_string(w.stop.when)}}},
  };
  // Only a team carries `team`, so a single searcher's JSON (summary.json, a sweep's
  // identity) stays as it was.
  const auto& tm = w.team;
  if (tm.size > 1 || !tm.starts.empty() || tm.spread > 0 || !tm.members.empty()) {
    J team{{"size", tm.size}, {"spread", tm.spread}};
    if (!tm.starts.empty()) {
      J starts = J::array();
      for (const auto& p : tm.starts) starts.push_back(vec(p));
      team["starts"] = starts;
    }
    if (!tm.members.empty()) {
      J members = J::array();
      for (const auto& m : tm.members)
        members.push_back(m.own_search ? J{{"search", search_json(m.search)}} : J::object());
      team["members"] = members;
    }
    out["team"] = team;
  }
  // Only worlds with obstacles carry them, so every other world's JSON (summary.json, a
  // sweep's identity) stays as it was.
  if (w.has_obstacles()) {
    J placed;
    for (auto& [k, v] : out.items()) {
      placed[k] = v;
      if (k == "rewards") placed["obstacles"] = obstacles;
    }
    placed["agent"]["obstacle_margin"] = w.agent.obstacle_margin;
    return placed;
  }
  return out;
}

}  // namespace levysim
