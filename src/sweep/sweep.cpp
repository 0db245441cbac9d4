#include "levysim/sweep/sweep.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <sqlite3.h>

#include <sched.h>
#include <unistd.h>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <Eigen/Cholesky>

#include "levysim/core/rng.hpp"
#include "levysim/core/trial.hpp"
#include "levysim/io/csv.hpp"
#include "levysim/io/output.hpp"
#include "levysim/io/world_io.hpp"
#include "levysim/version.hpp"
#include "sweep_internal.hpp"

namespace levysim {
namespace fs = std::filesystem;
using namespace detail;

GridAxis parse_grid_axis(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
    throw std::invalid_argument(
        fmt::format("--grid {}: expected key=a:b:step or key=v1,v2,...", text));
  GridAxis axis{text.substr(0, eq), {}};
  const std::string spec = text.substr(eq + 1);
  std::vector<std::string> parts;
  std::size_t start = 0;
  const char sep = spec.find(':') != std::string::npos ? ':' : ',';
  for (;;) {
    const auto c = spec.find(sep, start);
    parts.push_back(spec.substr(start, c == std::string::npos ? std::string::npos : c - start));
    if (c == std::string::npos) break;
    start = c + 1;
  }
  if (sep == ':') {
    if (parts.size() != 3)
      throw std::invalid_argument(fmt::format("--grid {}: a range is a:b:step", text));
    double v[3];
    for (int i = 0; i < 3; ++i) {
      std::size_t used = 0;
      try {
        v[i] = std::stod(parts[static_cast<std::size_t>(i)], &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != parts[static_cast<std::size_t>(i)].size() || !std::isfinite(v[i]))
        throw std::invalid_argument(fmt::format("--grid {}: '{}' is not a number", text,
                                                parts[static_cast<std::size_t>(i)]));
    }
    if (v[2] == 0 || (v[1] - v[0]) / v[2] < 0)
      throw std::invalid_argument(
          fmt::format("--grid {}: the step must be non-zero and lead from a to b", text));
    const double count = std::floor((v[1] - v[0]) / v[2] + 1e-9) + 1;
    if (count > 100000)
      throw std::invalid_argument(fmt::format("--grid {}: {} values is too many", text, count));
    for (int i = 0; i < static_cast<int>(count); ++i)
      axis.values.push_back(fmt::format("{:.12g}", v[0] + i * v[2]));
  } else {
    for (const auto& p : parts) {
      if (p.empty()) throw std::invalid_argument(fmt::format("--grid {}: an empty value", text));
      axis.values.push_back(p);
    }
  }
  return axis;
}

std::vector<std::vector<std::string>> grid_points(const std::vector<GridAxis>& axes) {
  std::vector<std::vector<std::string>> points{{}};
  for (const auto& a : axes) {
    std::vector<std::vector<std::string>> next;
    for (const auto& p : points)
      for (const auto& v : a.values) {
        auto q = p;
        q.push_back(a.key + "=" + v);
        next.push_back(std::move(q));
      }
    points = std::move(next);
  }
  return points;
}

std::uint64_t trial_seed(std::uint64_t world_seed, std::uint64_t point, std::uint64_t trial) {
  std::uint64_t s = world_seed;
  s = splitmix64(s) ^ (point * 0x9e3779b97f4a7c15ULL);
  s = splitmix64(s) ^ (trial * 0xd1b54a32d192ed03ULL);
  return splitmix64(s);
}

Stats describe(const std::vector<double>& x) {
  Stats s{kNaN, kNaN, kNaN, x.size()};
  if (x.empty()) return s;
  double sum = 0;
  for (double v : x) sum += v;
  s.mean = sum / static_cast<double>(x.size());
  if (x.size() < 2) return s;
  double ss = 0;
  for (double v : x) ss += (v - s.mean) * (v - s.mean);
  s.sd = std::sqrt(ss / static_cast<double>(x.size() - 1));
  // Student's t, 97.5% quantile: exact table to 30 degrees of freedom, then the
  // Cornish-Fisher expansion around z = 1.959964 (error below 1e-4).
  static const double t[] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
                             2.201,  2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
                             2.080,  2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042};
  const std::size_t df = x.size() - 1;
  double q;
  if (df <= 30) {
    q = t[df - 1];
  } else {
    const double z = 1.959964, d = static_cast<double>(df);
    q = z + (z * z * z + z) / (4 * d) +
        (5 * std::pow(z, 5) + 16 * z * z * z + 3 * z) / (96 * d * d);
  }
  s.ci95 = q * s.sd / std::sqrt(static_cast<double>(x.size()));
  return s;
}

namespace {

std::string num(double v) {
  return std::isfinite(v) ? fmt::format("{}", v) : std::string();
}

std::string value_of(const std::string& kv) {
  return kv.substr(kv.find('=') + 1);
}

// Appends ",v" (separate appends: GCC 12 warns falsely on "," + temporary).
void field(std::string& s, const std::string& v) {
  s += ',';
  s += v;
}

}  // namespace

namespace {

CsvTable read_summary(const std::string& path) {
  CsvTable t = read_csv_file(path);
  if (t.column("n") < 0)
    throw std::runtime_error(fmt::format("{}: not a levysim summary.csv (no n column)", path));
  return t;
}

// The grid values of a summary row: the columns between `point` and `n`.
std::string point_key(const CsvTable& t, const std::vector<std::string>& row) {
  std::string k;
  for (int i = 1; i < t.column("n"); ++i) {
    if (!k.empty()) k += ' ';
    k += t.header[static_cast<std::size_t>(i)];
    k += '=';
    k += row[static_cast<std::size_t>(i)];
  }
  return k.empty() ? "(no grid)" : k;
}

std::string xml_escape(const std::string& s) {
  std::string o;
  for (char c : s)
    o += c == '<'   ? "&lt;"
         : c == '>' ? "&gt;"
         : c == '&' ? "&amp;"
         : c == '"' ? "&quot;"
                    : std::string(1, c);
  return o;
}

}  // namespace

void check_gate_inputs(const std::string& baseline_csv, const std::string& junit) {
  if (!baseline_csv.empty()) {
    CsvTable t;
    try {
      t = read_summary(baseline_csv);
    } catch (const std::runtime_error& e) {
      throw std::invalid_argument(fmt::format("--baseline {}", e.what()));
    }
    for (const char* m : {"efficiency", "rewards_collected", "time"})
      for (const char* part : {"_mean", "_ci95"}) {
        const std::string col = std::string(m) + part;
        const int c = t.column(col);
        if (c < 0)
          throw std::invalid_argument(fmt::format(
              "--baseline {}: not a levysim summary.csv (no {} column)", baseline_csv, col));
        for (std::size_t r = 0; r < t.rows.size(); ++r) {
          const auto& row = t.rows[r];
          const std::string v = c < static_cast<int>(row.size()) ? row[c] : "";
          char* end = nullptr;
          if (!v.empty()) std::strtod(v.c_str(), &end);
          if (!v.empty() && end != v.c_str() + v.size())
            throw std::invalid_argument(fmt::format("--baseline {}:{}: {} '{}' is not a number",
                                                    baseline_csv, r + 2, col, v.substr(0, 40)));
        }
      }
  }
  if (!junit.empty()) {
    const fs::path p(junit);
    const fs::path dir = p.parent_path().empty() ? fs::path(".") : p.parent_path();
    if (fs::is_directory(p))
      throw std::invalid_argument(fmt::format("--junit {}: is a folder", junit));
    if (!fs::is_directory(dir) || ::access(dir.c_str(), W_OK) != 0)
      throw std::invalid_argument(fmt::format(
          "--junit {}: the folder {} does not exist or is not writable", junit, dir.string()));
  }
}

std::vector<GateCheck> compare_with_baseline(const std::string& summary_csv,
                                             const std::string& baseline_csv, double tolerance,
                                             const std::string& junit) {
  const CsvTable now = read_summary(summary_csv), old = read_summary(baseline_csv);
  // +1: higher is better; -1: lower is better.
  const std::vector<std::pair<std::string, int>> gated = {
      {"efficiency", 1}, {"rewards_collected", 1}, {"time", -1}};
  std::map<std::string, const std::vector<std::string>*> old_rows;
  for (const auto& r : old.rows) old_rows[point_key(old, r)] = &r;
  auto value = [](const CsvTable& t, const std::vector<std::string>& r, const std::string& col) {
    const int c = t.column(col);
    return c >= 0 && c < static_cast<int>(r.size()) && !r[c].empty() ? std::stod(r[c]) : kNaN;
  };
  std::vector<GateCheck> out;
  std::set<std::string> seen;
  for (const auto& r : now.rows) {
    const std::string key = point_key(now, r);
    seen.insert(key);
    const auto it = old_rows.find(key);
    for (const auto& [m, sign] : gated) {
      GateCheck g{key, m, kNaN, kNaN, value(now, r, m + "_mean"), value(now, r, m + "_ci95"), true};
      if (it != old_rows.end()) {
        g.baseline_mean = value(old, *it->second, m + "_mean");
        g.baseline_ci = value(old, *it->second, m + "_ci95");
        const double slack = std::hypot(std::isfinite(g.new_ci) ? g.new_ci : 0.0,
                                        std::isfinite(g.baseline_ci) ? g.baseline_ci : 0.0) +
                             tolerance * std::abs(g.baseline_mean);
        const double worse = sign * (g.baseline_mean - g.new_mean);
        g.regressed = !(worse <= slack);
        if (std::isnan(g.new_mean) && std::isnan(g.baseline_mean)) g.regressed = false;
      }
      out.push_back(g);
    }
  }
  for (const auto& [key, row] : old_rows)
    if (!seen.count(key)) out.push_back({key, "(point missing)", kNaN, kNaN, kNaN, kNaN, true});
  if (!junit.empty()) {
    std::size_t failures = 0;
    for (const auto& g : out) failures += g.regressed;
    std::string x = fmt::format(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuite name=\"levysim-sweep\" "
        "tests=\"{}\" failures=\"{}\">\n",
        out.size(), failures);
    for (const auto& g : out) {
      x += fmt::format("  <testcase classname=\"{}\" name=\"{}\"", xml_escape(g.point),
                       xml_escape(g.metric));
      if (g.regressed)
        x += fmt::format(
            ">\n    <failure message=\"{}\">{} moved from {} (95% CI {}) to {} (95% CI "
            "{})</failure>\n  </testcase>\n",
            xml_escape(g.metric + " regressed"), xml_escape(g.metric), g.baseline_mean,
            g.baseline_ci, g.new_mean, g.new_ci);
      else
        x += "/>\n";
    }
    x += "</testsuite>\n";
    write_file_atomic(junit, x);
  }
  return out;
}

// Outputs, from the database (so a resumed or merged sweep writes the same files as an
// uninterrupted one), ordered by point and trial.
void detail::write_outputs(Db& db, nlohmann::ordered_json spec,
                           const std::vector<std::vector<std::string>>& points,
                           const std::vector<GridAxis>& o_axes, const std::string& out,
                           const nlohmann::ordered_json& world) {
  const auto rows = db.all();
  std::string trials = "point,trial,seed";
  for (const auto& a : o_axes) field(trials, a.key);
  trials += ",status";
  for (const auto& m : kMetrics) field(trials, m);
  // Per cluster (the number is fixed by the world: a grid cannot add clusters).
  std::size_t n_clusters = 0;
  if (world.contains("rewards") && world["rewards"].contains("clusters"))
    n_clusters = world["rewards"]["clusters"].size();
  for (std::size_t k = 0; k < n_clusters; ++k)
    trials += fmt::format(",first_detection_time_{0},first_collection_time_{0}", k);
  trials += "\n";
  std::map<std::int64_t, std::vector<const Row*>> by_point;
  AtomicFile trials_file((fs::path(out) / "trials.csv").string());
  for (const auto& r : rows) {
    trials += fmt::format("{},{},{}", r.point, r.trial, r.seed);
    for (const auto& kv : points[static_cast<std::size_t>(r.point)]) field(trials, value_of(kv));
    field(trials, r.status);
    for (double m : r.metrics) field(trials, num(m));
    for (std::size_t k = 0; k < 2 * n_clusters; ++k)
      field(trials, num(k < r.clusters.size() ? r.clusters[k] : kNaN));
    trials += "\n";
    by_point[r.point].push_back(&r);
    if (trials.size() >= (std::size_t{1} << 20)) {  // streamed in blocks of about 1 MB
      trials_file.write(trials);
      trials.clear();
    }
  }
  trials_file.write(trials);
  trials_file.commit();

  std::string summary = "point";
  for (const auto& a : o_axes) field(summary, a.key);
  summary += ",n";
  for (const auto& m : kMetrics) summary += fmt::format(",{0}_mean,{0}_sd,{0}_ci95", m);
  for (const auto& s : kStatuses) summary += ",n_" + s;
  summary += "\n";
  for (const auto& [p, rs] : by_point) {
    summary += fmt::format("{}", p);
    for (const auto& kv : points[static_cast<std::size_t>(p)]) field(summary, value_of(kv));
    summary += fmt::format(",{}", rs.size());
    for (std::size_t m = 0; m < kMetrics.size(); ++m) {
      std::vector<double> x;
      for (const Row* r : rs)
        if (std::isfinite(r->metrics[m])) x.push_back(r->metrics[m]);
      const Stats st = describe(x);
      field(summary, num(st.mean));
      field(summary, num(st.sd));
      field(summary, num(st.ci95));
    }
    for (const auto& s : kStatuses) {
      std::size_t c = 0;
      for (const Row* r : rs) c += r->status == s;
      summary += fmt::format(",{}", c);
    }
    summary += "\n";
  }
  write_file_atomic((fs::path(out) / "summary.csv").string(), summary);
  if (!spec.contains("curves")) {
    // A sweep without curves in a folder that held one with them (--force): none of the
    // old ensemble files stays to be taken for this sweep's.
    std::error_code ec;
    fs::remove(fs::path(out) / "curves.csv", ec);
    fs::remove_all(fs::path(out) / "ensemble", ec);
    for (const char* e : {"png", "svg", "pdf"})
      fs::remove(fs::path(out) / fmt::format("ensemble_rewards.{}", e), ec);
  }
  if (spec.contains("curves")) {
    // curves.csv: per grid point and curve time, the mean rewards collected with its 95%
    // interval, and per cluster the fraction of trials that had reached it (first
    // collection) by then, with Wilson's 95% interval. Trials that ended in `error` have
    // no curve and are left out (n says how many count).
    const auto samples = spec["curves"]["samples"].get<std::size_t>();
    const double until = spec["curves"]["until"].get<double>();
    std::string c = "point";
    for (const auto& a : o_axes) field(c, a.key);
    c += ",t,n,rewards_mean,rewards_ci95";
    for (std::size_t k = 0; k < n_clusters; ++k)
      c += fmt::format(",reached_{0},reached_{0}_lo,reached_{0}_hi", k);
    c += "\n";
    AtomicFile curves_file((fs::path(out) / "curves.csv").string());
    for (const auto& [p, rs] : by_point) {
      std::vector<const Row*> with;
      for (const Row* r : rs) {
        if (r->status == "error") continue;
        if (r->curve.size() != samples)
          throw std::invalid_argument(
              fmt::format("{}: point {} trial {} has {} curve samples, the sweep {}", db.path(),
                          r->point, r->trial, r->curve.size(), samples));
        with.push_back(r);
      }
      for (std::size_t i = 0; i < samples; ++i) {
        const double t = until * (static_cast<double>(i) / static_cast<double>(samples - 1));
        c += fmt::format("{}", p);
        for (const auto& kv : points[static_cast<std::size_t>(p)]) field(c, value_of(kv));
        std::vector<double> x;
        for (const Row* r : with) x.push_back(r->curve[i]);
        const Stats st = describe(x);
        c += fmt::format(",{},{}", num(t), with.size());
        field(c, num(st.mean));
        field(c, num(st.ci95));
        for (std::size_t k = 0; k < n_clusters; ++k) {
          double hit = 0;
          for (const Row* r : with)
            hit += 2 * k + 1 < r->clusters.size() && r->clusters[2 * k + 1] <= t;
          const double n = static_cast<double>(with.size()), z = 1.96;
          if (n == 0) {
            c += ",,,";
            continue;
          }
          // Wilson's score interval: right at 0 and 1, where the normal one collapses.
          const double ph = hit / n, d = 1 + z * z / n;
          const double mid = (ph + z * z / (2 * n)) / d;
          const double half = z / d * std::sqrt(ph * (1 - ph) / n + z * z / (4 * n * n));
          field(c, num(ph));
          // It holds the estimate (exactly, at 0 and 1, where rounding could miss by 1 ulp).
          field(c, num(std::min(ph, std::max(0.0, mid - half))));
          field(c, num(std::max(ph, std::min(1.0, mid + half))));
        }
        c += "\n";
      }
      if (c.size() >= (std::size_t{1} << 20)) {
        curves_file.write(c);
        c.clear();
      }
    }
    curves_file.write(c);
    curves_file.commit();
  }
  spec["points"] = points.size();
  spec["levysim_version"] = version_string();
  spec["world_resolved"] = world;
  write_file_atomic((fs::path(out) / "sweep.json").string(), spec.dump(2) + "\n");
}

namespace {

// The weighted quadratic fit over the 2 half + 1 points around the best value: the top of
// the parabola and its height, or NaN when it has no interior maximum.
std::pair<double, double> fit_window(const std::vector<double>& mu, const std::vector<double>& y,
                                     const std::vector<double>& err, std::size_t half) {
  const std::size_t best =
      static_cast<std::size_t>(std::max_element(y.begin(), y.end()) - y.begin());
  const std::size_t lo = best >= half ? best - half : 0, hi = std::min(mu.size(), best + half + 1);
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (std::size_t i = lo; i < hi; ++i) {
    const double w = 1.0 / std::pow(std::max(err[i], 1e-12), 2);
    const Eigen::Vector3d p(1, mu[i], mu[i] * mu[i]);
    A += w * p * p.transpose();
    b += w * p * y[i];
  }
  const Eigen::Vector3d c = A.ldlt().solve(b);
  // No interior maximum (the parabola opens upwards, or its top lies outside the fitted
  // points): there is no peak to report.
  const double top = -c[1] / (2 * c[2]);
  if (!(c[2] < 0) || top < mu[lo] || top > mu[hi - 1]) return {kNaN, kNaN};
  return {top, c[0] - c[1] * c[1] / (4 * c[2])};
}

}  // namespace

PeakFit fit_peak(const std::vector<double>& mu, const std::vector<double>& value,
                 const std::vector<double>& ci) {
  if (mu.size() < 3) throw std::invalid_argument("fit_peak needs at least three grid points");
  const auto [m, peak] = fit_window(mu, value, ci, 4);
  if (std::isnan(m)) return {kNaN, kNaN, *std::max_element(value.begin(), value.end())};
  Rng rng(1);
  double s = 0, s2 = 0;
  const int n = 2000;
  int used = 0;
  for (int k = 0; k < n; ++k) {
    std::vector<double> y = value;
    for (std::size_t i = 0; i < y.size(); ++i) y[i] += ci[i] / 1.96 * rng.normal();
    const double v = fit_window(mu, y, ci, 4).first;
    if (std::isnan(v)) continue;
    s += v, s2 += v * v;
    ++used;
  }
  if (used < n / 2) return {m, kNaN, peak};  // too unstable to quote an error
  const double mean = s / used;
  return {m, std::sqrt(std::max(0.0, s2 / used - mean * mean)), peak};
}

PeakFit bootstrap_mu_opt(const std::vector<double>& mu,
                         const std::vector<std::vector<double>>& samples, int replicates,
                         std::uint64_t seed) {
  if (mu.size() < 3 || samples.size() != mu.size())
    throw std::invalid_argument("bootstrap_mu_opt needs at least three grid points");
  auto mean_se = [](const std::vector<double>& x, double& m, double& se) {
    const double n = static_cast<double>(x.size());
    m = 0;
    for (double v : x) m += v;
    m /= n;
    double ss = 0;
    for (double v : x) ss += (v - m) * (v - m);
    se = x.size() > 1 ? std::sqrt(ss / (n - 1) / n) : 0;
  };
  std::vector<double> y(mu.size()), se(mu.size());
  for (std::size_t i = 0; i < mu.size(); ++i) {
    if (samples[i].empty()) throw std::invalid_argument("bootstrap_mu_opt: a point has no trials");
    mean_se(samples[i], y[i], se[i]);
  }
  PeakFit f{kNaN, kNaN, *std::max_element(y.begin(), y.end())};
  const auto [m, peak] = fit_window(mu, y, se, 4);
  if (std::isnan(m)) return f;
  f.mu_opt = m, f.peak = peak;
  for (std::size_t half : {3, 4, 5}) {
    const double v = fit_window(mu, y, se, half).first;
    if (std::isnan(v)) continue;
    f.window_min = std::isnan(f.window_min) ? v : std::min(f.window_min, v);
    f.window_max = std::isnan(f.window_max) ? v : std::max(f.window_max, v);
  }
  Rng rng(seed);
  std::vector<double> tops, yb(mu.size()), sb(mu.size()), x;
  for (int b = 0; b < replicates; ++b) {
    for (std::size_t i = 0; i < mu.size(); ++i) {
      const auto& s = samples[i];
      x.resize(s.size());
      for (auto& v : x) v = s[rng.below(s.size())];
      mean_se(x, yb[i], sb[i]);
    }
    const double v = fit_window(mu, yb, sb, 3 + rng.below(3)).first;
    if (!std::isnan(v)) tops.push_back(v);
  }
  if (tops.size() < static_cast<std::size_t>(replicates) / 2) return f;
  double s = 0, s2 = 0;
  for (double v : tops) s += v, s2 += v * v;
  const double n = static_cast<double>(tops.size()), mean = s / n;
  f.standard_error = std::sqrt(std::max(0.0, (s2 - n * mean * mean) / (n - 1)));
  std::sort(tops.begin(), tops.end());
  f.lo95 = tops[static_cast<std::size_t>(0.025 * (n - 1))];
  f.hi95 = tops[static_cast<std::size_t>(0.975 * (n - 1))];
  return f;
}

std::vector<MuOptRow> study_mu_opt(const std::string& world, const std::vector<double>& lambdas,
                                   const GridAxis& mu_axis, int trials, int threads,
                                   double path_per_lambda, const std::string& out, bool quiet) {
  std::vector<MuOptRow> rows;
  std::string csv =
      "lambda_over_rd,mu_opt,mu_opt_se,mu_opt_lo95,mu_opt_hi95,mu_opt_window_min,"
      "mu_opt_window_max,peak_lambda_eta,predicted_1_over_ln,predicted_1_over_ln2\n";
  // Every option checked before any sweep runs.
  if (trials < 2)
    throw std::invalid_argument(
        "--trials: the study needs at least 2 trials per mu (it bootstraps)");
  if (mu_axis.values.size() < 7)
    throw std::invalid_argument(fmt::format(
        "--grid: the study fits over up to 11 points and needs at least 7 values of mu, got {}",
        mu_axis.values.size()));
  for (double L : lambdas)
    if (!(L > 1)) throw std::invalid_argument(fmt::format("--lambdas: {} must exceed 1", L));
  for (double L : lambdas) {
    const double density = 1.0 / (2 * L);
    const double half = std::sqrt(5000 / density) / 2;
    SweepOptions o;
    o.world = world;
    o.sets = {fmt::format("rewards.poisson.density={}", density),
              fmt::format("arena.min=[{0},{0}]", -half),
              fmt::format("arena.max=[{0},{0}]", half),
              fmt::format("stop.max_time={}", path_per_lambda * L),
              "search.speed=1",
              "search.detection_radius=1",
              "search.min_flight=1",
              "search.restart_distance=1"};
    o.axes = {mu_axis};
    o.trials = trials;
    o.threads = threads;
    o.out = (fs::path(out) / fmt::format("L{}", L)).string();
    o.resume = fs::exists(fs::path(o.out) / "sweep.db");
    run_sweep(o);
    // Per-trial efficiencies, by grid point, for the bootstrap.
    const CsvTable t = read_csv_file((fs::path(o.out) / "trials.csv").string());
    std::vector<double> mu;
    std::vector<std::vector<double>> eta;
    for (std::size_t k = 0; k < t.rows.size(); ++k) {
      const auto point = static_cast<std::size_t>(t.number(k, "point"));
      if (point >= mu.size()) {
        mu.resize(point + 1, kNaN);
        eta.resize(point + 1);
      }
      mu[point] = t.number(k, "search.mu");
      const double e = t.number(k, "efficiency");
      if (std::isfinite(e)) eta[point].push_back(L * e);
    }
    MuOptRow r{L, bootstrap_mu_opt(mu, eta), 2 - 1 / std::log(L), 2 - 1 / std::pow(std::log(L), 2)};
    rows.push_back(r);
    csv += fmt::format("{},{},{},{},{},{},{},{},{},{}\n", L, r.fit.mu_opt, r.fit.standard_error,
                       r.fit.lo95, r.fit.hi95, r.fit.window_min, r.fit.window_max, r.fit.peak,
                       r.predicted_ln, r.predicted_ln2);
    if (!quiet && std::isnan(r.fit.mu_opt))
      fmt::print(
          "lambda/r_d {:>6g}: no interior maximum in this grid; widen --grid, or add --trials or "
          "--path\n",
          L);
    else if (!quiet)
      fmt::print(
          "lambda/r_d {:>6g}: mu_opt {:.3f} +- {:.3f} (bootstrap 95%: {:.3f} to {:.3f}; fit "
          "windows give {:.3f} to {:.3f}; peak lambda*eta {:.3f}); 2 - 1/ln L = {:.3f}, "
          "2 - 1/ln^2 L = {:.3f}\n",
          L, r.fit.mu_opt, r.fit.standard_error, r.fit.lo95, r.fit.hi95, r.fit.window_min,
          r.fit.window_max, r.fit.peak, r.predicted_ln, r.predicted_ln2);
  }
  write_file_atomic((fs::path(out) / "study.csv").string(), csv);
  return rows;
}

SweepSummary merge_sweeps(const std::vector<std::string>& shards, const std::string& out,
                          bool partial) {
  const auto t0 = std::chrono::steady_clock::now();
  if (shards.empty()) throw std::invalid_argument("merge: no shard folders given");
  std::string spec_text, world_text;
  std::vector<Row> rows;
  std::set<std::string> seen_shards;
  std::vector<std::pair<std::string, std::size_t>> shard_rows;  // each shard's file and rows
  int shard_count = 0;
  for (const auto& dir : shards) {
    const std::string path = (fs::path(dir) / "sweep.db").string();
    if (!fs::exists(path)) throw std::invalid_argument(fmt::format("{}: no sweep.db", dir));
    // Committed trials can still sit in the write-ahead log of a shard that was killed (or
    // is running): a read-only open would not see them, and reading them would write the
    // shard's folder. Refuse, and say how to fold them in.
    std::error_code ec;
    const auto wal = fs::path(path + "-wal");
    if (fs::exists(wal) && fs::file_size(wal, ec) > 0)
      throw std::invalid_argument(fmt::format(
          "{}: sweep.db-wal holds trials not yet folded into sweep.db (the shard was killed, "
          "or is still running): finish it, or run it again with --resume, then merge",
          dir));
    Db db(path, Db::ReadOnly{});  // inputs are never modified
    const std::string spec = db.meta("spec");
    if (spec.empty()) throw std::invalid_argument(fmt::format("{}: sweep.db holds no sweep", dir));
    if (spec_text.empty())
      spec_text = spec, world_text = db.meta("world_resolved");
    else if (spec != spec_text)
      throw std::invalid_argument(fmt::format(
          "{}: a shard of a different sweep (the world's content, grid, trials or --set)", dir));
    const std::string shard = db.meta("shard");
    if (!seen_shards.insert(shard).second)
      throw std::invalid_argument(fmt::format("{}: shard {} given twice", dir, shard));
    const auto slash = shard.find('/');
    if (slash != std::string::npos) shard_count = std::atoi(shard.c_str() + slash + 1);
    auto r = db.all();
    shard_rows.push_back({path, r.size()});
    rows.insert(rows.end(), std::make_move_iterator(r.begin()), std::make_move_iterator(r.end()));
  }
  const StoredSweep stored = parse_stored_sweep(spec_text, world_text, shards.front());
  const auto& spec = stored.spec;
  const auto& world = stored.world;
  const auto& axes = stored.axes;
  const auto points = grid_points(axes);
  const int trials = stored.trials;
  // Checked shard by shard, so that a message names the sweep.db that is broken.
  {
    std::size_t at = 0;
    for (const auto& [path, n] : shard_rows) {
      const std::vector<Row> part(rows.begin() + static_cast<std::ptrdiff_t>(at),
                                  rows.begin() + static_cast<std::ptrdiff_t>(at + n));
      check_rows(part, points.size(), trials, path);
      at += n;
    }
  }
  SweepSummary sum;
  sum.total = sum.ran = static_cast<std::int64_t>(rows.size());
  std::set<std::pair<std::int64_t, std::int64_t>> have;
  for (const auto& r : rows)
    if (!have.insert({r.point, r.trial}).second)
      throw std::invalid_argument(
          fmt::format("merge: point {} trial {} is in two shards (the same shard run twice?)",
                      r.point, r.trial));
  sum.missing = static_cast<std::int64_t>(points.size()) * trials - sum.total;
  if (sum.missing > 0 && !partial)
    throw std::invalid_argument(fmt::format(
        "merge: {} of the sweep's {} trials are in none of these shards ({} of {} shard folders "
        "given; a shard may also have stopped early: --resume it); pass --partial to merge "
        "what is there",
        sum.missing, static_cast<std::int64_t>(points.size()) * trials, shards.size(),
        shard_count > 0 ? std::to_string(shard_count) : std::string("?")));
  fs::create_directories(out);
  const std::string db_path = (fs::path(out) / "sweep.db").string();
  if (fs::exists(db_path))
    throw std::invalid_argument(fmt::format("{} already holds a sweep", out));
  Db db(db_path);
  db.set_meta("spec", spec_text);
  db.set_meta("world_resolved", world_text);
  db.set_meta("shard", sum.missing > 0 ? "merged-partial" : "merged");
  db.insert(rows);
  write_outputs(db, spec, points, axes, out, world);
  sum.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return sum;
}

SweepPlan detail::plan_sweep(const SweepOptions& o) {
  if (o.trials < 1) throw std::invalid_argument("--trials must be at least 1");
  if (o.shard_count < 1 || o.shard_index < 0 || o.shard_index >= o.shard_count)
    throw std::invalid_argument(
        fmt::format("--shard {}/{}: expected i/n with 0 <= i < n", o.shard_index, o.shard_count));
  for (std::size_t i = 0; i < o.axes.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (o.axes[i].key == o.axes[j].key)
        throw std::invalid_argument(fmt::format(
            "--grid {}: the key is given twice; one axis per key (list every value in one)",
            o.axes[i].key));
  // Bounded before anything is built: every point's world is loaded below.
  double n_points = 1;
  for (const auto& a : o.axes) n_points *= static_cast<double>(a.values.size());
  if (n_points > static_cast<double>(kMaxGridPoints))
    throw std::invalid_argument(fmt::format("--grid: {:.3g} grid points, more than the limit of {}",
                                            n_points, kMaxGridPoints));
  if (n_points * o.trials > static_cast<double>(kMaxSweepTrials))
    throw std::invalid_argument(
        fmt::format("--grid x --trials: {:.3g} trials, more than the limit of {:.0e} (split the "
                    "sweep with --shard, or run fewer trials)",
                    n_points * o.trials, static_cast<double>(kMaxSweepTrials)));
  SweepPlan plan{load_world(o.world, o.sets), grid_points(o.axes), {}, {}, {}, {}};
  // Every point is loaded and validated before anything runs: a bad value in the grid
  // fails now, with its key, not halfway through.
  for (const auto& p : plan.points) {
    auto sets = o.sets;
    sets.insert(sets.end(), p.begin(), p.end());
    try {
      plan.worlds.push_back(load_world(o.world, sets));
    } catch (const WorldError& e) {
      // The grid's values are applied as overrides: name them as the user wrote them.
      std::string msg = e.what();
      for (const auto& kv : p)
        for (std::size_t at = msg.find("--set " + kv); at != std::string::npos;
             at = msg.find("--set " + kv, at))
          msg.replace(at, 6 + kv.size(), "--grid " + kv);
      throw WorldError(msg);
    }
  }
  plan.out = o.out.empty() ? fmt::format("sweeps/{}", plan.base.name) : o.out;
  // The sweep's identity is what its trials run, not where the file was: the resolved
  // world of every point, hashed (FNV-1a, 64 bits). Editing the world file between shards,
  // or between a run and its --resume, or holding another copy on an MPI rank, changes it.
  std::uint64_t h = 1469598103934665603ull;
  for (const auto& w : plan.worlds)
    for (unsigned char c : world_to_json(w).dump()) h = (h ^ c) * 1099511628211ull;
  plan.spec = {{"worlds_fnv1a64", fmt::format("{:016x}", h)},
               {"sets", o.sets},
               {"trials", o.trials},
               {"seed", plan.base.seed},
               {"seed_rule", "trial_seed(world seed, point, trial): splitmix64 chain"}};
  nlohmann::ordered_json axes = nlohmann::ordered_json::array();
  for (const auto& a : o.axes) axes.push_back({{"key", a.key}, {"values", a.values}});
  plan.spec["grid"] = axes;
  if (o.curve_samples != 0) {
    if (o.curve_samples < 2 || o.curve_samples > 1000)
      throw std::invalid_argument(
          fmt::format("--curves {}: must be from 2 to 1000 samples", o.curve_samples));
    double until = o.curve_until;
    if (!(until >= 0) || !std::isfinite(until))
      throw std::invalid_argument("--curves-until: must be a time > 0, s");
    if (until == 0) {
      for (const auto& w : plan.worlds) until = std::max(until, w.stop.max_time);
      if (!std::isfinite(until))
        throw std::invalid_argument(
            "--curves: a grid point's stop.max_time is unlimited, so the curves have no end; "
            "pass --curves-until SECONDS");
    }
    if (until > 1e9)
      throw std::invalid_argument(fmt::format("--curves-until {:g}: at most 1e9 s", until));
    for (int k = 0; k < o.curve_samples; ++k)
      plan.curve_times.push_back(until * (static_cast<double>(k) / (o.curve_samples - 1)));
    plan.spec["curves"] = {{"samples", o.curve_samples}, {"until", until}};
  }
  return plan;
}

namespace {
// Every trial of this shard, in point-then-trial order: index point x trials + trial, taken
// when it is shard_index modulo shard_count.
template <class Visit>
void for_shard_trials(const SweepOptions& o, const SweepPlan& plan, Visit&& visit) {
  for (std::size_t p = 0; p < plan.points.size(); ++p)
    for (int t = 0; t < o.trials; ++t)
      if ((static_cast<std::int64_t>(p) * o.trials + t) % o.shard_count == o.shard_index)
        visit(TrialId{static_cast<std::int64_t>(p), t});
}
}  // namespace

std::vector<TrialId> detail::open_sweep(const SweepOptions& o, const SweepPlan& plan, Db& db,
                                        SweepSummary& sum) {
  if (!db.meta("spec").empty() && db.meta("spec") != plan.spec.dump()) {
    // A stored sweep from another levysim may only differ by the keys that version knew.
    const std::string stored = db.meta("levysim_version");
    const std::string other =
        !stored.empty() && stored != version_string()
            ? fmt::format(
                  "; it was run by levysim {}, this is {}: a newer version's worlds "
                  "carry more keys, so start over with --force",
                  stored, version_string())
            : "";
    throw std::invalid_argument(fmt::format(
        "{}: --resume with a different sweep (the world's content, grid, trials or --set "
        "differ from the stored sweep's){}",
        plan.out, other));
  }
  db.set_meta("spec", plan.spec.dump());
  db.set_meta("world_resolved", world_to_json(plan.base).dump());
  db.set_meta("levysim_version", version_string());  // of the last process that ran trials
  check_rows(db.all(), plan.points.size(), o.trials, db.path());
  const std::string shard = fmt::format("{}/{}", o.shard_index, o.shard_count);
  if (!db.meta("shard").empty() && db.meta("shard") != shard)
    throw std::invalid_argument(fmt::format("{}: --resume with a different --shard", plan.out));
  db.set_meta("shard", shard);
  const auto done = db.done();
  std::vector<TrialId> todo;
  sum.total = 0;
  for_shard_trials(o, plan, [&](TrialId id) {
    ++sum.total;
    if (!done.count({id.point, id.trial})) todo.push_back(id);
  });
  sum.skipped = sum.total - static_cast<std::int64_t>(todo.size());
  return todo;
}

void detail::check_complete(const SweepOptions& o, const SweepPlan& plan, Db& db) {
  const auto done = db.done();
  std::int64_t missing = 0;
  for_shard_trials(o, plan, [&](TrialId id) { missing += !done.count({id.point, id.trial}); });
  if (missing > 0)
    throw std::runtime_error(fmt::format(
        "{}: {} trials of this sweep were handed out but never stored; run it again with "
        "--resume",
        plan.out, missing));
}

// The folder and its database, refusing to overwrite a sweep that is not being resumed.
std::unique_ptr<Db> detail::create_sweep_db(const SweepOptions& o, const SweepPlan& plan) {
  fs::create_directories(plan.out);
  const std::string db_path = (fs::path(plan.out) / "sweep.db").string();
  if (o.force) {
    std::error_code ec;
    for (const char* f : {"sweep.db", "sweep.db-wal", "sweep.db-shm"})
      fs::remove(fs::path(plan.out) / f, ec);
  }
  if (fs::exists(db_path) && !o.resume)
    throw std::invalid_argument(fmt::format(
        "{} already holds a sweep: pass --resume to continue it or --force to start over",
        plan.out));
  return std::make_unique<Db>(db_path);
}

namespace {
std::atomic<std::int64_t> g_trials_started{0};
}
std::int64_t detail::trials_started() {
  return g_trials_started.load();
}

bool detail::run_one(const SweepPlan& plan, TrialId id, const std::atomic<bool>* cancel, Row& row) {
  ++g_trials_started;
  row = Row{id.point,
            id.trial,
            trial_seed(plan.base.seed, static_cast<std::uint64_t>(id.point),
                       static_cast<std::uint64_t>(id.trial)),
            "",
            "",
            {},
            0};
  try {
    const TrialResult r = run_trial(
        plan.worlds[static_cast<std::size_t>(id.point)], row.seed,
        TrialOptions{
            .full_logs = false, .cancel = cancel, .collection_times = !plan.curve_times.empty()});
    if (r.status == Status::Interrupted) return false;
    row.status = to_string(r.status);
    row.failure = r.failure;
    row.metrics = {r.time,
                   r.distance,
                   static_cast<double>(r.rewards_collected),
                   static_cast<double>(r.rewards_total),
                   static_cast<double>(r.visits),
                   static_cast<double>(r.flights),
                   r.efficiency};
    const double wh = r.vehicle.battery ? r.vehicle.electrical_energy / 3600 : kNaN;
    row.metrics.push_back(wh);
    row.metrics.push_back(
        r.vehicle.battery && wh > 0 ? static_cast<double>(r.rewards_collected) / wh : kNaN);
    for (const auto& c : r.clusters) {
      row.clusters.push_back(c.first_detection_time);
      row.clusters.push_back(c.first_collection_time);
    }
    // Rewards collected by each curve time. Pick-ups along a leg are timed from the leg's
    // start, so their order is not guaranteed to the last bit: sorted first.
    std::vector<double> times = r.collection_times;
    std::sort(times.begin(), times.end());
    for (double t : plan.curve_times)
      row.curve.push_back(
          static_cast<double>(std::upper_bound(times.begin(), times.end(), t) - times.begin()));
    row.wall_time = r.wall_time;
  } catch (const std::exception& e) {
    // A trial that throws is recorded with its message; the sweep goes on.
    row.status = "error";
    row.failure = e.what();
    row.metrics.assign(kMetrics.size(), kNaN);
  }
  return true;
}

TrialPool::TrialPool(const SweepPlan& plan, int threads, const std::atomic<bool>* cancel)
    : plan_(plan), cancel_(cancel), live_(std::max(1, threads)) {
  for (int k = 0; k < live_; ++k)
    threads_.emplace_back([this] {
      for (;;) {
        TrialId id;
        {
          std::unique_lock<std::mutex> lock(mu_);
          work_cv_.wait(lock, [&] { return !queue_.empty() || closed_; });
          if (queue_.empty() || (cancel_ && cancel_->load())) break;
          id = queue_.front();
          queue_.pop_front();
          row_cv_.notify_all();  // the owner may be waiting to refill
        }
        Row row;
        if (!run_one(plan_, id, cancel_, row)) continue;  // interrupted: not stored
        std::lock_guard<std::mutex> lock(mu_);
        rows_.push_back(std::move(row));
        row_cv_.notify_all();
      }
      std::lock_guard<std::mutex> lock(mu_);
      --live_;
      row_cv_.notify_all();
    });
}

TrialPool::~TrialPool() {
  // Queued trials are abandoned: the owner leaves early only when it cannot store them
  // (a full disk), and must not wait for work that would be thrown away.
  {
    std::lock_guard<std::mutex> lock(mu_);
    queue_.clear();
  }
  close();
  for (auto& t : threads_) t.join();
}

void TrialPool::add(const std::vector<TrialId>& ids) {
  std::lock_guard<std::mutex> lock(mu_);
  queue_.insert(queue_.end(), ids.begin(), ids.end());
  work_cv_.notify_all();
}

void TrialPool::close() {
  std::lock_guard<std::mutex> lock(mu_);
  closed_ = true;
  work_cv_.notify_all();
}

std::size_t TrialPool::queued() const {
  std::lock_guard<std::mutex> lock(mu_);
  return queue_.size();
}

std::vector<Row> TrialPool::take(std::chrono::milliseconds timeout, std::size_t max,
                                 std::size_t refill_below) {
  std::unique_lock<std::mutex> lock(mu_);
  row_cv_.wait_for(lock, timeout, [&] {
    return !rows_.empty() || live_ == 0 || (!closed_ && queue_.size() < refill_below);
  });
  std::vector<Row> out;
  while (!rows_.empty() && out.size() < max) {
    out.push_back(std::move(rows_.front()));
    rows_.pop_front();
  }
  return out;
}

bool TrialPool::finished() const {
  std::lock_guard<std::mutex> lock(mu_);
  return live_ == 0 && rows_.empty();
}

void detail::commit(Db& db, const std::vector<Row>& rows, SweepSummary& sum, const SweepOptions& o,
                    std::int64_t& written) {
  if (rows.empty()) return;
  for (const auto& r : rows) {
    sum.failed += r.status == "error" || r.status == "lost_control" || r.status == "crashed";
    sum.trial_time += r.wall_time;
  }
  db.insert(rows);
  written += static_cast<std::int64_t>(rows.size());
  if (o.progress) o.progress(sum.skipped + written, sum.total);
}

#ifndef LEVYSIM_HAVE_MPI
bool mpi_built() {
  return false;
}
SweepSummary run_sweep_mpi(const SweepOptions&) {
  throw std::logic_error("this levysim was built without MPI");
}
#endif

bool mpi_launched(int* size) {
  int n = -1;
  bool launched = false;
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"})
    if (const char* e = std::getenv(v)) {
      launched = true;
      n = std::atoi(e);
    }
  for (const char* v : {"PMI_RANK", "PMIX_RANK"})
    if (std::getenv(v)) launched = true;
  if (size) *size = n;
  return launched;
}

int detail::default_threads() {
  // The CPUs this process may run on (taskset, a cgroup, an MPI launcher's binding), which
  // can be fewer than the machine has.
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0 && CPU_COUNT(&set) > 0) return CPU_COUNT(&set);
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

bool detail::bound_to_subset() {
  return default_threads() < static_cast<int>(std::thread::hardware_concurrency());
}

SweepSummary run_sweep(const SweepOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  const SweepPlan plan = plan_sweep(o);
  const auto db = create_sweep_db(o, plan);
  SweepSummary sum;
  const auto todo = open_sweep(o, plan, *db, sum);
  if (o.progress) o.progress(sum.skipped, sum.total);
  std::int64_t written = 0;
  const auto t1 = std::chrono::steady_clock::now();
  {
    // Workers run trials; this thread alone writes the database, in batches.
    const int threads = static_cast<int>(std::min<std::size_t>(
        static_cast<std::size_t>(o.threads > 0 ? o.threads : default_threads()),
        std::max<std::size_t>(1, todo.size())));
    TrialPool pool(plan, threads, o.cancel);
    sum.workers = pool.threads();
    pool.add(todo);
    pool.close();
    while (!pool.finished())
      commit(*db, pool.take(std::chrono::milliseconds(500), 256), sum, o, written);
  }
  sum.run_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  sum.ran = written;
  sum.interrupted = o.cancel && o.cancel->load();
  if (!sum.interrupted) check_complete(o, plan, *db);
  write_outputs(*db, plan.spec, plan.points, o.axes, plan.out, world_to_json(plan.base));
  sum.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return sum;
}

}  // namespace levysim
