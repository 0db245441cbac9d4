#include "levysim/run_io.hpp"

#include <fmt/format.h>

#include <charconv>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "levysim/world_io.hpp"

namespace levysim {
namespace fs = std::filesystem;

RunData run_data(const World& w, const TrialResult& r) {
  RunData d;
  d.world = w;
  d.seed = r.seed;
  d.status = to_string(r.status);
  d.time = r.time;
  d.distance = r.distance;
  d.rewards_collected = r.rewards_collected;
  d.rewards_total = r.rewards_total;
  d.clusters = r.clusters;
  d.arrival_order = r.arrival_order;
  d.trajectory = r.trajectory;
  d.rewards = r.rewards;
  d.collected_time = r.first_collected;
  for (const auto& v : r.vehicle_log) d.tracking_error.push_back(v.tracking_error);
  return d;
}

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error(fmt::format("{}: cannot open", p.string()));
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Splits CSV text into rows of fields (no quoting: levysim writes none).
template <class Row>
void for_csv_rows(const fs::path& p, std::size_t n_fields, Row&& row) {
  const std::string text = slurp(p);
  std::size_t pos = text.find('\n');
  if (pos == std::string::npos)
    throw std::runtime_error(fmt::format("{}: no header line", p.string()));
  std::vector<std::string_view> f;
  std::size_t line = 1;
  while (++pos < text.size()) {
    ++line;
    const std::size_t end = std::min(text.find('\n', pos), text.size());
    const std::string_view l(text.data() + pos, end - pos);
    f.clear();
    std::size_t s = 0;
    for (;;) {
      const std::size_t c = l.find(',', s);
      f.push_back(l.substr(s, c == std::string_view::npos ? std::string_view::npos : c - s));
      if (c == std::string_view::npos) break;
      s = c + 1;
    }
    if (f.size() < n_fields)
      throw std::runtime_error(fmt::format("{}:{}: expected at least {} fields, got {}", p.string(),
                                           line, n_fields, f.size()));
    row(f, line);
    pos = end;
  }
}

double to_double(std::string_view s, const fs::path& p, std::size_t line) {
  if (s.empty()) return kNaN;
  if (s == "inf") return kInf;
  double v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size())
    throw std::runtime_error(fmt::format("{}:{}: '{}' is not a number", p.string(), line, s));
  return v;
}

// JSON nulls mean "not set" (e.g. an unbounded max_flight): drop them so the loader
// applies its defaults.
void drop_nulls(nlohmann::json& j) {
  if (!j.is_object()) return;
  for (auto it = j.begin(); it != j.end();) {
    if (it->is_null()) {
      it = j.erase(it);
    } else {
      drop_nulls(*it);
      ++it;
    }
  }
}

double num_or_nan(const nlohmann::json& j) {
  return j.is_null() ? kNaN : j.get<double>();
}

}  // namespace

RunData load_run(const std::string& dir_text) {
  const fs::path dir(dir_text);
  RunData d;
  const fs::path sp = dir / "summary.json";
  nlohmann::json s;
  try {
    s = nlohmann::json::parse(slurp(sp));
    auto world = s.at("world");
    drop_nulls(world);
    d.world = load_world_text(world.dump(), sp.string());
    d.seed = s.at("seed").get<std::uint64_t>();
    d.status = s.at("status").get<std::string>();
    d.time = s.at("time").get<double>();
    d.distance = s.at("distance").get<double>();
    d.rewards_collected = s.at("rewards_collected").get<std::int64_t>();
    d.rewards_total = s.at("rewards_total").get<std::int64_t>();
    for (const auto& c : s.at("clusters")) {
      ClusterStats cs;
      cs.count = c.at("count").get<std::int64_t>();
      cs.collected = c.at("collected").get<std::int64_t>();
      cs.first_detection_time = num_or_nan(c.at("first_detection_time"));
      cs.first_detection_distance = num_or_nan(c.at("first_detection_distance"));
      // Runs written before first_collection_* existed still load (without them).
      if (c.contains("first_collection_time"))
        cs.first_collection_time = num_or_nan(c.at("first_collection_time"));
      if (c.contains("first_collection_distance"))
        cs.first_collection_distance = num_or_nan(c.at("first_collection_distance"));
      cs.depleted_time = num_or_nan(c.at("depleted_time"));
      d.clusters.push_back(cs);
    }
    d.arrival_order = s.at("arrival_order").get<std::vector<std::int32_t>>();
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(fmt::format("{}: {}", sp.string(), e.what()));
  }
  const fs::path tp = dir / "trajectory.csv";
  if (!fs::exists(tp))
    throw std::runtime_error(
        fmt::format("{}: missing; run with --logs full to render", tp.string()));
  // Quadrotor runs carry 12 more columns; the last is the tracking error.
  const bool vehicle = slurp(tp).starts_with("t,x,y,z,mode,qw");
  for_csv_rows(tp, vehicle ? 17 : 5, [&](const std::vector<std::string_view>& f, std::size_t line) {
    if (vehicle) d.tracking_error.push_back(to_double(f[16], tp, line));
    TrajectoryPoint v{
        to_double(f[0], tp, line),
        {to_double(f[1], tp, line), to_double(f[2], tp, line), to_double(f[3], tp, line)},
        f[4] == "collect" ? Mode::Collect : Mode::Forage};
    d.trajectory.push_back(v);
  });
  const fs::path rp = dir / "rewards.csv";
  for_csv_rows(rp, 6, [&](const std::vector<std::string_view>& f, std::size_t line) {
    const double c = f[1].empty() ? -1 : to_double(f[1], rp, line);
    d.rewards.push_back(
        {{to_double(f[2], rp, line), to_double(f[3], rp, line), to_double(f[4], rp, line)},
         static_cast<std::int32_t>(c)});
    d.collected_time.push_back(to_double(f[5], rp, line));
  });
  return d;
}

}  // namespace levysim
