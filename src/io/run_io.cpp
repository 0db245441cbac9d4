#include "levysim/io/run_io.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "levysim/io/world_io.hpp"

namespace levysim {
namespace fs = std::filesystem;

namespace {
// A team's rows are in the order its moves happened: grouped by member (each member's in
// time order), so that a path is one member's.
void group_by_member(RunData& d) {
  auto& rows = d.trajectory;
  if (std::none_of(rows.begin(), rows.end(), [](const TrajectoryPoint& v) { return v.agent != 0; }))
    return;
  // A stable order by member; a flown team's vehicle columns follow their rows.
  std::vector<std::size_t> order(rows.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return rows[a].agent < rows[b].agent; });
  auto permute = [&](auto& v) {
    if (v.size() != order.size()) return;
    auto copy = v;
    for (std::size_t i = 0; i < order.size(); ++i) v[i] = copy[order[i]];
  };
  permute(rows);
  permute(d.attitude);
  permute(d.tracking_error);
}
}  // namespace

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
  for (const auto& v : r.vehicle_log) {
    d.tracking_error.push_back(v.tracking_error);
    d.attitude.push_back(v.q_WB);
  }
  d.collected_by.assign(d.rewards.size(), -1);
  for (const auto& e : r.events)
    if ((e.kind == EventKind::Collect || e.kind == EventKind::Visit) && e.reward >= 0 &&
        static_cast<std::size_t>(e.reward) < d.collected_by.size() &&
        d.collected_by[static_cast<std::size_t>(e.reward)] < 0)
      d.collected_by[static_cast<std::size_t>(e.reward)] = e.agent;
  group_by_member(d);
  return d;
}

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw RunError(fmt::format("{}: cannot open", p.string()));
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Splits CSV text into rows of fields (no quoting: levysim writes none).
template <class Row>
void for_csv_rows(const fs::path& p, std::size_t n_fields, Row&& row) {
  const std::string text = slurp(p);
  std::size_t pos = text.find('\n');
  if (pos == std::string::npos) throw RunError(fmt::format("{}: no header line", p.string()));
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
      throw RunError(fmt::format("{}:{}: expected at least {} fields, got {}", p.string(), line,
                                 n_fields, f.size()));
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
    throw RunError(fmt::format("{}:{}: '{}' is not a number", p.string(), line, s));
  return v;
}

double num_or_nan(const nlohmann::json& j) {
  return j.is_null() ? kNaN : j.get<double>();
}

}  // namespace

RunData load_run(const std::string& dir_text) {
  const fs::path dir(dir_text);
  if (!fs::is_directory(dir)) throw RunError(fmt::format("{}: not a run folder", dir_text));
  RunData d;
  const fs::path sp = dir / "summary.json";
  if (!fs::exists(sp))
    throw RunError(fmt::format("{}: no summary.json (not a finished run)", dir_text));
  const std::string where = sp.string();
  auto bad = [&](const std::string& what) { return RunError(fmt::format("{}: {}", where, what)); };
  nlohmann::json s;
  try {
    s = nlohmann::json::parse(slurp(sp));
  } catch (const nlohmann::json::exception& e) {
    throw bad(fmt::format("not valid JSON: {}", e.what()));
  }
  // Every field is checked for its type and range: a hand-edited or truncated summary
  // is reported, never trusted.
  try {
    if (!s.is_object()) throw bad("not a JSON object");
    try {
      d.world = load_world_text(s.at("world").dump(), sp.string());
    } catch (const WorldError& e) {
      throw bad(fmt::format("its world does not load: {}", e.what()));
    }
    d.seed = s.at("seed").get<std::uint64_t>();
    d.status = s.at("status").get<std::string>();
    static const char* kKnown[] = {"completed", "max_time",    "max_flights", "lost_control",
                                   "crashed",   "interrupted", "log_limit",   "battery_depleted"};
    if (std::find(std::begin(kKnown), std::end(kKnown), d.status) == std::end(kKnown))
      throw bad(fmt::format("status '{}' is not one levysim writes", d.status.substr(0, 40)));
    d.time = s.at("time").get<double>();
    d.distance = s.at("distance").get<double>();
    if (!(d.time >= 0) || !(d.distance >= 0) || !std::isfinite(d.time) ||
        !std::isfinite(d.distance))
      throw bad("time and distance must be finite and >= 0");
    d.rewards_collected = s.at("rewards_collected").get<std::int64_t>();
    d.rewards_total = s.at("rewards_total").get<std::int64_t>();
    if (d.rewards_total < 0 || d.rewards_collected < 0 || d.rewards_collected > d.rewards_total)
      throw bad("rewards_collected must lie in 0..rewards_total");
    const auto& clusters = s.at("clusters");
    if (!clusters.is_array() || clusters.size() != d.world.rewards.clusters.size())
      throw bad(fmt::format("clusters must list the world's {} clusters",
                            d.world.rewards.clusters.size()));
    for (const auto& c : clusters) {
      ClusterStats cs;
      cs.count = c.at("count").get<std::int64_t>();
      cs.collected = c.at("collected").get<std::int64_t>();
      if (cs.collected < 0 || cs.collected > cs.count)
        throw bad("a cluster's collected count must lie in 0..count");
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
    std::vector<bool> seen(d.clusters.size(), false);
    for (const std::int32_t c : d.arrival_order) {
      if (c < 0 || static_cast<std::size_t>(c) >= d.clusters.size() ||
          seen[static_cast<std::size_t>(c)])
        throw bad(
            fmt::format("arrival_order names cluster {}, which is not one of the {} "
                        "clusters (or is named twice)",
                        c, d.clusters.size()));
      seen[static_cast<std::size_t>(c)] = true;
    }
  } catch (const nlohmann::json::exception& e) {
    throw bad(fmt::format("a field is missing or of the wrong type: {}", e.what()));
  }
  const fs::path tp = dir / "trajectory.csv";
  if (!fs::exists(tp))
    throw RunError(fmt::format("{}: missing; run with --logs full to render", tp.string()));
  // Quadrotor runs carry 12 more columns; the last is the tracking error.
  const std::string text = slurp(tp);
  const std::string head = text.substr(0, text.find('\n'));
  const bool vehicle = head.starts_with("t,x,y,z,mode,qw");
  if (!head.starts_with("t,x,y,z,mode"))
    throw RunError(fmt::format("{}:1: the header is not t,x,y,z,mode...", tp.string()));
  // The team member, last (runs written before teams have no such column: member 0).
  const bool with_agent = head.ends_with(",agent");
  const auto columns = static_cast<std::size_t>(std::count(head.begin(), head.end(), ',')) + 1;
  for_csv_rows(
      tp,
      with_agent ? columns
      : vehicle  ? 17
                 : 5,
      [&](const std::vector<std::string_view>& f, std::size_t line) {
        if (vehicle) {
          d.tracking_error.push_back(to_double(f[16], tp, line));
          const Eigen::Quaterniond q(to_double(f[5], tp, line), to_double(f[6], tp, line),
                                     to_double(f[7], tp, line), to_double(f[8], tp, line));
          if (!q.coeffs().allFinite() || std::abs(q.norm() - 1) > 1e-3)
            throw RunError(fmt::format("{}:{}: the attitude qw,qx,qy,qz is not a unit quaternion",
                                       tp.string(), line));
          d.attitude.push_back(q.normalized());
        }
        if (f[4] != "forage" && f[4] != "collect")
          throw RunError(fmt::format("{}:{}: mode '{}' is neither forage nor collect", tp.string(),
                                     line, f[4].substr(0, 20)));
        TrajectoryPoint v{
            to_double(f[0], tp, line),
            {to_double(f[1], tp, line), to_double(f[2], tp, line), to_double(f[3], tp, line)},
            f[4] == "collect" ? Mode::Collect : Mode::Forage};
        if (with_agent) {
          const double a = to_double(f[columns - 1], tp, line);
          if (!(a >= 0 && a < kMaxTeam && a == std::floor(a)))
            throw RunError(fmt::format("{}:{}: agent '{}' is not a team member's index",
                                       tp.string(), line, f[columns - 1].substr(0, 20)));
          v.agent = static_cast<std::int32_t>(a);
        }
        if (!std::isfinite(v.t) || !v.p.allFinite())
          throw RunError(fmt::format("{}:{}: a time or position is not finite", tp.string(), line));
        d.trajectory.push_back(v);
      });
  group_by_member(d);
  const fs::path rp = dir / "rewards.csv";
  if (!slurp(rp).starts_with("index,cluster,x,y,z,collected_time"))
    throw RunError(
        fmt::format("{}:1: the header is not index,cluster,x,y,z,collected_time", rp.string()));
  for_csv_rows(rp, 6, [&](const std::vector<std::string_view>& f, std::size_t line) {
    const double c = f[1].empty() ? -1 : to_double(f[1], rp, line);
    if (!(c == -1 || (c >= 0 && c < static_cast<double>(d.clusters.size()) && c == std::floor(c))))
      throw RunError(fmt::format("{}:{}: cluster '{}' is not one of the world's {} clusters",
                                 rp.string(), line, f[1].substr(0, 20), d.clusters.size()));
    const Vec3 p(to_double(f[2], rp, line), to_double(f[3], rp, line), to_double(f[4], rp, line));
    if (!p.allFinite())
      throw RunError(fmt::format("{}:{}: a position is not finite", rp.string(), line));
    d.rewards.push_back({p, static_cast<std::int32_t>(c)});
    d.collected_time.push_back(to_double(f[5], rp, line));
  });
  // Who collected each reward first, from events.csv (written since teams; optional).
  d.collected_by.assign(d.rewards.size(), -1);
  const fs::path ep = dir / "events.csv";
  if (fs::exists(ep) && slurp(ep).starts_with("t,kind,reward,cluster,x,y,z,agent"))
    for_csv_rows(ep, 8, [&](const std::vector<std::string_view>& f, std::size_t line) {
      if (f[1] != "collect" && f[1] != "visit") return;
      const double i = to_double(f[2], ep, line), a = to_double(f[7], ep, line);
      if (!(i >= 0 && i < static_cast<double>(d.rewards.size()) && a >= 0 && a < kMaxTeam))
        throw RunError(fmt::format("{}:{}: reward '{}' or agent '{}' out of range", ep.string(),
                                   line, f[2].substr(0, 20), f[7].substr(0, 20)));
      auto& by = d.collected_by[static_cast<std::size_t>(i)];
      if (by < 0) by = static_cast<std::int32_t>(a);
    });
  if (static_cast<std::int64_t>(d.rewards.size()) != d.rewards_total)
    throw RunError(fmt::format("{}: {} rewards, but summary.json says {}", rp.string(),
                               d.rewards.size(), d.rewards_total));
  return d;
}

}  // namespace levysim
