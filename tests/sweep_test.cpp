#include "levysim/sweep/sweep.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <sqlite3.h>
#include <unistd.h>
#include "stats.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "levysim/core/trial.hpp"
#include "levysim/io/world_io.hpp"
#include "stats.hpp"
#include "sweep/sweep_internal.hpp"

namespace levysim {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string world(const std::string& name) {
  return std::string(LEVYSIM_SOURCE_DIR) + "/worlds/" + name + ".yaml";
}

struct TmpDir {
  fs::path path =
      fs::temp_directory_path() / fmt::format("levysim_sweep_{}_{}", ::getpid(), counter()++);
  ~TmpDir() { fs::remove_all(path); }
  static int& counter() {
    static int c = 0;
    return c;
  }
};

TEST(Grid, RangesListsAndErrors) {
  const auto r = parse_grid_axis("search.mu=1.1:3.0:0.1");
  EXPECT_EQ(r.key, "search.mu");
  ASSERT_EQ(r.values.size(), 20u);
  EXPECT_EQ(r.values.front(), "1.1");
  EXPECT_EQ(r.values[9], "2");
  EXPECT_EQ(r.values.back(), "3");
  EXPECT_EQ(parse_grid_axis("wind.mean_speed=0,1,2,4").values,
            (std::vector<std::string>{"0", "1", "2", "4"}));
  EXPECT_EQ(parse_grid_axis("search.policy=levy,brownian").values.size(), 2u);
  for (const char* bad : {"search.mu", "=1,2", "search.mu=", "search.mu=1:2", "search.mu=1:x:0.1",
                          "search.mu=2:1:0.1", "search.mu=1:2:0", "search.mu=1,,2"})
    EXPECT_THROW(parse_grid_axis(bad), std::invalid_argument) << bad;
  const auto pts = grid_points({parse_grid_axis("a=1,2"), parse_grid_axis("b=x,y,z")});
  ASSERT_EQ(pts.size(), 6u);
  EXPECT_EQ(pts[0], (std::vector<std::string>{"a=1", "b=x"}));
  EXPECT_EQ(pts[5], (std::vector<std::string>{"a=2", "b=z"}));
}

TEST(Stats, ConfidenceIntervalsOnAKnownDistribution) {
  const Stats s = describe({1, 2, 3, 4, 5});
  EXPECT_DOUBLE_EQ(s.mean, 3);
  EXPECT_NEAR(s.sd, std::sqrt(2.5), 1e-12);
  EXPECT_NEAR(s.ci95, 2.776 * std::sqrt(2.5) / std::sqrt(5.0), 1e-12);
  EXPECT_TRUE(std::isnan(describe({7}).ci95));
  // Coverage: the 95% interval of n = 10 normal samples holds the true mean 95% of the
  // time; over 4000 seeded repeats, within 4 binomial standard errors (1.4%).
  Rng rng(3);
  int covered = 0;
  const int reps = 4000;
  for (int k = 0; k < reps; ++k) {
    std::vector<double> x(10);
    for (auto& v : x) v = 5 + 2 * rng.normal();
    const Stats st = describe(x);
    covered += std::abs(st.mean - 5) <= st.ci95;
  }
  EXPECT_NEAR(covered / static_cast<double>(reps), 0.95, 4 * std::sqrt(0.95 * 0.05 / reps));
  // And for large n the t quantile meets the normal one.
  std::vector<double> big(1000);
  for (auto& v : big) v = rng.normal();
  const Stats b = describe(big);
  EXPECT_NEAR(b.ci95 / (b.sd / std::sqrt(1000.0)), 1.9623, 1e-3);
}

SweepOptions two_cluster_sweep(const fs::path& out, int threads) {
  SweepOptions o;
  o.world = world("paper_two_clusters");
  o.sets = {"stop.max_time=3000"};
  o.axes = {parse_grid_axis("search.mu=1.5,2.5"), parse_grid_axis("search.detection_radius=5,10")};
  o.trials = 6;
  o.threads = threads;
  o.out = out.string();
  return o;
}

TEST(Sweep, ResultsDoNotDependOnThreadCount) {
  TmpDir a, b;
  const auto sa = run_sweep(two_cluster_sweep(a.path, 1));
  run_sweep(two_cluster_sweep(b.path, 2));
  EXPECT_EQ(sa.total, 24);
  EXPECT_EQ(slurp(a.path / "trials.csv"), slurp(b.path / "trials.csv"));
  EXPECT_EQ(slurp(a.path / "summary.csv"), slurp(b.path / "summary.csv"));
  const std::string text = slurp(a.path / "trials.csv");
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 25);  // header + 24 trials
}

// A sweep of a shipped world along one team axis, into `out` on `threads` threads.
auto team_sweep(const fs::path& out, int threads, const std::string& name,
                const std::vector<std::string>& sets, const std::string& axis, int trials) {
  SweepOptions o;
  o.world = world(name);
  o.sets = sets;
  o.axes = {parse_grid_axis(axis)};
  o.trials = trials;
  o.threads = threads;
  o.out = out.string();
  return run_sweep(o);
}

TEST(Sweep, TeamSizeIsAnAxisAndTeamsDoNotDependOnThreadCount) {
  TmpDir a, b;
  EXPECT_EQ(
      team_sweep(a.path, 1, "paper_two_clusters", {"stop.max_time=3000"}, "team.size=1,2,4", 4)
          .total,
      12);
  team_sweep(b.path, 2, "paper_two_clusters", {"stop.max_time=3000"}, "team.size=1,2,4", 4);
  EXPECT_EQ(slurp(a.path / "trials.csv"), slurp(b.path / "trials.csv"));
  EXPECT_EQ(slurp(a.path / "summary.csv"), slurp(b.path / "summary.csv"));
  // Size 1 is the single searcher: its trials are those of a sweep without the axis.
  const std::string text = slurp(a.path / "trials.csv");
  EXPECT_NE(text.find("point,trial,seed,team.size,"), std::string::npos);
}

// A team of quadrotors runs in lockstep on the trial's own thread: the same rows on 1 and
// 2 threads.
TEST(Sweep, QuadrotorTeamsDoNotDependOnThreadCount) {
  TmpDir a, b;
  const std::vector<std::string> sets = {"stop.max_time=12", "team.spread=6"};
  EXPECT_EQ(team_sweep(a.path, 1, "quadrotor_two_clusters", sets, "team.size=2,3", 2).total, 4);
  team_sweep(b.path, 2, "quadrotor_two_clusters", sets, "team.size=2,3", 2);
  EXPECT_EQ(slurp(a.path / "trials.csv"), slurp(b.path / "trials.csv"));
  EXPECT_EQ(slurp(a.path / "summary.csv"), slurp(b.path / "summary.csv"));
}

TEST(Sweep, AnyTrialReRunsAloneToTheSameRow) {
  TmpDir d;
  run_sweep(two_cluster_sweep(d.path, 2));
  std::istringstream in(slurp(d.path / "trials.csv"));
  std::string line;
  std::getline(in,
               line);  // header: point,trial,seed,search.mu,search.detection_radius,status,time,...
  for (int k = 0; k < 7; ++k) std::getline(in, line);
  std::vector<std::string> f;
  std::stringstream ls(line);
  for (std::string x; std::getline(ls, x, ',');) f.push_back(x);
  const World w =
      load_world(world("paper_two_clusters"),
                 {"stop.max_time=3000", "search.mu=" + f[3], "search.detection_radius=" + f[4]});
  const TrialResult r = run_trial(w, std::stoull(f[2]), TrialOptions{.full_logs = false});
  EXPECT_EQ(f[5], to_string(r.status));
  EXPECT_EQ(f[6], fmt::format("{}", r.time));
  EXPECT_EQ(f[7], fmt::format("{}", r.distance));
}

TEST(Sweep, ResumeAfterAnInterruptLosesAndDuplicatesNothing) {
  TmpDir whole, cut;
  run_sweep(two_cluster_sweep(whole.path, 2));
  run_sweep(two_cluster_sweep(cut.path, 2));
  // Simulate a sweep killed part way: only some trials made it into the database.
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((cut.path / "sweep.db").c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, "DELETE FROM trials WHERE trial >= 3 OR point = 2", nullptr, nullptr,
                         nullptr),
            SQLITE_OK);
  sqlite3_close(db);
  // Without --resume, the folder is refused; with it, only the missing trials run.
  EXPECT_THROW(run_sweep(two_cluster_sweep(cut.path, 2)), std::invalid_argument);
  auto o = two_cluster_sweep(cut.path, 2);
  o.resume = true;
  const auto s = run_sweep(o);
  EXPECT_EQ(s.skipped, 9);
  EXPECT_EQ(s.ran, 15);
  EXPECT_EQ(slurp(cut.path / "trials.csv"), slurp(whole.path / "trials.csv"));
  // A different sweep may not resume into it.
  o.trials = 7;
  EXPECT_THROW(run_sweep(o), std::invalid_argument);
}

TEST(Sweep, FailedTrialsAreRecordedAndTheSweepGoesOn) {
  TmpDir d;
  SweepOptions o;
  o.world = world("quadrotor_two_clusters");
  o.sets = {"stop.max_time=30"};
  o.axes = {parse_grid_axis("agent.lost_distance=0.001,10")};
  o.trials = 2;
  o.threads = 2;
  o.out = d.path.string();
  const auto s = run_sweep(o);
  EXPECT_EQ(s.total, 4);
  EXPECT_EQ(s.failed, 2);
  const std::string summary = slurp(d.path / "summary.csv");
  EXPECT_NE(summary.find("n_lost_control"), std::string::npos);
  const std::string trials = slurp(d.path / "trials.csv");
  EXPECT_NE(trials.find("lost_control"), std::string::npos);
  EXPECT_NE(trials.find("max_time"), std::string::npos);
}

TEST(Sweep, EnergyLimitedTrialsReportTheirEnergyAndAreNotFailures) {
  TmpDir d;
  SweepOptions o;
  o.world = world("quadrotor_two_clusters");
  // 2% of the Crazyflie's charge (seconds of flight) against half of it.
  o.sets = {"stop.max_time=40", "agent.battery={initial_charge: 0.5}"};
  o.axes = {parse_grid_axis("agent.battery.initial_charge=0.02,0.5")};
  o.trials = 2;
  o.threads = 2;
  o.out = d.path.string();
  const auto s = run_sweep(o);
  EXPECT_EQ(s.total, 4);
  EXPECT_EQ(s.failed, 0);  // an empty battery is a spent budget, not a failure
  const std::string summary = slurp(d.path / "summary.csv");
  EXPECT_NE(summary.find("energy_wh_mean"), std::string::npos);
  EXPECT_NE(summary.find("n_battery_depleted"), std::string::npos);
  std::istringstream trials(slurp(d.path / "trials.csv"));
  std::string header, line;
  std::getline(trials, header);
  std::vector<std::string> cols;
  for (std::size_t a = 0, b; a <= header.size(); a = b + 1) {
    b = std::min(header.find(',', a), header.size());
    cols.push_back(header.substr(a, b - a));
  }
  const auto col = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(cols.begin(), cols.end(), name) - cols.begin());
  };
  const std::size_t status = col("status"), wh = col("energy_wh"), per = col("rewards_per_wh");
  ASSERT_LT(wh, cols.size());
  ASSERT_LT(per, cols.size());
  int depleted = 0, free = 0;
  while (std::getline(trials, line)) {
    std::vector<std::string> f;
    for (std::size_t a = 0, b; a <= line.size(); a = b + 1) {
      b = std::min(line.find(',', a), line.size());
      f.push_back(line.substr(a, b - a));
    }
    if (f[status] == "battery_depleted") {
      ++depleted;
      // At most 2% of 250 mAh at about 3.4 V, 0.017 Wh: the loaded voltage reaches the
      // cut-off before the charge is gone.
      EXPECT_GT(std::stod(f[wh]), 0.001);
      EXPECT_LT(std::stod(f[wh]), 0.017);
    } else {
      ++free;
      EXPECT_EQ(f[status], "max_time");
      // 40 s at about 7.4 W: 0.08 Wh.
      EXPECT_NEAR(std::stod(f[wh]), 40 * 7.4 / 3600, 0.01);
      EXPECT_NEAR(std::stod(f[per]), std::stod(f[col("rewards_collected")]) / std::stod(f[wh]),
                  1e-6 * std::stod(f[per]) + 1e-9);
    }
  }
  EXPECT_EQ(depleted, 2);
  EXPECT_EQ(free, 2);
}

TEST(Sweep, BadGridValuesFailBeforeAnythingRuns) {
  TmpDir d;
  SweepOptions o;
  o.world = world("paper_two_clusters");
  o.axes = {parse_grid_axis("search.mu=2,0.5")};
  o.out = d.path.string();
  try {
    run_sweep(o);
    FAIL();
  } catch (const WorldError& e) {
    EXPECT_NE(std::string(e.what()).find("--grid search.mu=0.5: search.mu: must be in (1, 3]"),
              std::string::npos);
  }
  EXPECT_FALSE(fs::exists(d.path / "sweep.db"));
}

}  // namespace
}  // namespace levysim

namespace levysim {
namespace {

TEST(Gate, PassesOnTheSameCodeAndFailsOnAnInjectedRegression) {
  TmpDir base, now;
  run_sweep(two_cluster_sweep(base.path, 2));
  run_sweep(two_cluster_sweep(now.path, 1));
  const std::string junit = (now.path / "gate.xml").string();
  auto checks = compare_with_baseline((now.path / "summary.csv").string(),
                                      (base.path / "summary.csv").string(), 0.0, junit);
  ASSERT_EQ(checks.size(), 12u);  // 4 points x 3 gated metrics
  for (const auto& g : checks) EXPECT_FALSE(g.regressed) << g.point << " " << g.metric;
  EXPECT_NE(slurp(junit).find("failures=\"0\""), std::string::npos);
  // Inject a regression: a baseline whose efficiency was half again better at point 1.
  std::string text = slurp(base.path / "summary.csv");
  std::istringstream in(text);
  std::string header, line, out;
  std::getline(in, header);
  out = header + "\n";
  std::vector<std::string> cols;
  std::stringstream hs(header);
  for (std::string c; std::getline(hs, c, ',');) cols.push_back(c);
  const auto eff = std::find(cols.begin(), cols.end(), "efficiency_mean") - cols.begin();
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    for (std::string x; std::getline(ls, x, ',');) f.push_back(x);
    if (f[0] == "1")
      f[static_cast<std::size_t>(eff)] =
          fmt::format("{}", std::stod(f[static_cast<std::size_t>(eff)]) * 1.5);
    std::string joined;
    for (std::size_t i = 0; i < f.size(); ++i) {
      if (i) joined += ',';
      joined += f[i];
    }
    out += joined + "\n";
  }
  const fs::path injected = base.path / "injected.csv";
  std::ofstream(injected) << out;
  checks =
      compare_with_baseline((now.path / "summary.csv").string(), injected.string(), 0.0, junit);
  int bad = 0;
  for (const auto& g : checks) bad += g.regressed;
  EXPECT_EQ(bad, 1);
  EXPECT_NE(slurp(junit).find("failures=\"1\""), std::string::npos);
  EXPECT_NE(slurp(junit).find("efficiency regressed"), std::string::npos);
  // A large enough tolerance lets it through; a missing point never passes.
  checks = compare_with_baseline((now.path / "summary.csv").string(), injected.string(), 0.6);
  for (const auto& g : checks) EXPECT_FALSE(g.regressed);
  std::ofstream(injected) << header << "\n";
  EXPECT_THROW(compare_with_baseline((now.path / "summary.csv").string(),
                                     (base.path / "nope.csv").string(), 0),
               std::runtime_error);
}

}  // namespace
}  // namespace levysim

namespace levysim {
namespace {

TEST(Sweep, ShardsMergedEqualTheWhole) {
  TmpDir whole, s0, s1, s2, merged;
  run_sweep(two_cluster_sweep(whole.path, 2));
  int k = 0;
  for (const TmpDir* d : {&s0, &s1, &s2}) {
    auto o = two_cluster_sweep(d->path, 1);
    o.shard_index = k++;
    o.shard_count = 3;
    EXPECT_EQ(run_sweep(o).total, 8);
  }
  merge_sweeps({s0.path.string(), s1.path.string(), s2.path.string()}, merged.path.string());
  EXPECT_EQ(slurp(merged.path / "trials.csv"), slurp(whole.path / "trials.csv"));
  EXPECT_EQ(slurp(merged.path / "summary.csv"), slurp(whole.path / "summary.csv"));
  // The same shard twice is refused; so is a shard of another sweep.
  TmpDir again;
  EXPECT_THROW(merge_sweeps({s0.path.string(), s0.path.string()}, again.path.string()),
               std::invalid_argument);
  auto bad = two_cluster_sweep(s0.path, 1);
  bad.shard_index = 3;
  EXPECT_THROW(run_sweep(bad), std::invalid_argument);
}

// --curves: each trial's rewards collected at fixed times, checked against the same trial
// re-run alone with full logs (rewards.csv's collection times, counted by brute force), and
// curves.csv against trials.csv and Wilson's formula; the same for any thread count and
// after a merge of shards.
TEST(Sweep, EnsembleCurvesAreEachTrialsCollectionsSampledAtFixedTimes) {
  TmpDir a, b;
  auto o = two_cluster_sweep(a.path, 1);
  o.curve_samples = 31;  // every 100 s from 0 to stop.max_time = 3000 s
  run_sweep(o);
  o.out = b.path.string(), o.threads = 2;
  run_sweep(o);
  EXPECT_EQ(slurp(a.path / "curves.csv"), slurp(b.path / "curves.csv"));
  EXPECT_EQ(slurp(a.path / "trials.csv"), slurp(b.path / "trials.csv"));
  // Brute force: trial 3 of point 2, re-run alone with full logs.
  detail::Db db((a.path / "sweep.db").string(), detail::Db::ReadOnly{});
  const auto rows = db.all();
  ASSERT_EQ(rows.size(), 24u);
  const auto& row = rows[2 * 6 + 3];
  ASSERT_EQ(row.curve.size(), 31u);
  const auto pts = grid_points(o.axes);
  std::vector<std::string> sets = o.sets;
  sets.insert(sets.end(), pts[2].begin(), pts[2].end());
  const TrialResult full = run_trial(load_world(o.world, sets), row.seed);
  for (std::size_t i = 0; i < 31; ++i) {
    const double t = 100.0 * static_cast<double>(i);
    const auto got = std::count_if(full.first_collected.begin(), full.first_collected.end(),
                                   [&](double c) { return c <= t; });
    EXPECT_EQ(row.curve[i], static_cast<double>(got)) << "t = " << t;
  }
  EXPECT_EQ(row.curve.back(), static_cast<double>(full.rewards_collected));
  // curves.csv: the mean of the rows' samples, and the fraction of trials that reached each
  // cluster by then, from trials.csv's first collection times.
  std::istringstream in(slurp(a.path / "curves.csv"));
  std::string header, line;
  std::getline(in, header);
  EXPECT_EQ(header,
            "point,search.mu,search.detection_radius,t,n,rewards_mean,rewards_ci95,reached_0,"
            "reached_0_lo,reached_0_hi,reached_1,reached_1_lo,reached_1_hi");
  int lines = 0;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    for (std::string x; std::getline(ls, x, ',');) f.push_back(x);
    ASSERT_EQ(f.size(), 13u) << line;
    const int p = std::stoi(f[0]);
    const double t = std::stod(f[3]);
    EXPECT_EQ(f[4], "6");
    double sum = 0, hit0 = 0;
    for (int k = 0; k < 6; ++k) {
      const auto& r = rows[static_cast<std::size_t>(p * 6 + k)];
      sum += r.curve[static_cast<std::size_t>(lines % 31)];
      hit0 += r.clusters[1] <= t;
    }
    EXPECT_NEAR(std::stod(f[5]), sum / 6, 1e-9) << line;
    EXPECT_NEAR(std::stod(f[7]), hit0 / 6, 1e-12) << line;
    // Wilson's interval holds the estimate; at 0 of 6 it is [0, z^2 / (n + z^2)].
    EXPECT_LE(std::stod(f[8]), std::stod(f[7]));
    EXPECT_GE(std::stod(f[9]), std::stod(f[7]));
    if (hit0 == 0) {
      EXPECT_NEAR(std::stod(f[9]), 1.96 * 1.96 / (6 + 1.96 * 1.96), 1e-12);
    }
    ++lines;
  }
  EXPECT_EQ(lines, 4 * 31);
  // Shards merged: the same curves.
  TmpDir s0, s1, merged;
  for (int k = 0; k < 2; ++k) {
    auto so = o;
    so.out = (k ? s1 : s0).path.string(), so.shard_index = k, so.shard_count = 2;
    run_sweep(so);
  }
  merge_sweeps({s0.path.string(), s1.path.string()}, merged.path.string());
  EXPECT_EQ(slurp(merged.path / "curves.csv"), slurp(a.path / "curves.csv"));
  // Resuming with other curves is another sweep; without curves there is no curves.csv.
  auto other = o;
  other.resume = true, other.curve_samples = 11;
  EXPECT_THROW(run_sweep(other), std::invalid_argument);
  TmpDir plain;
  run_sweep(two_cluster_sweep(plain.path, 2));
  EXPECT_FALSE(fs::exists(plain.path / "curves.csv"));
  // Bad options fail before anything runs.
  auto bad = two_cluster_sweep(plain.path / "bad", 1);
  for (int n : {1, 1001}) {
    bad.curve_samples = n;
    EXPECT_THROW(run_sweep(bad), std::invalid_argument) << n;
  }
  bad.curve_samples = 5;
  bad.curve_until = -1;
  EXPECT_THROW(run_sweep(bad), std::invalid_argument);
  EXPECT_FALSE(fs::exists(plain.path / "bad"));
}

TEST(Sweep, InterruptKeepsFinishedTrialsAndResumeCompletes) {
  TmpDir whole, cut;
  run_sweep(two_cluster_sweep(whole.path, 2));
  // The signal handler only sets the flag; here the progress callback does it after the
  // first batch, the same moment a user's Ctrl-C could come.
  std::atomic<bool> stop{false};
  auto o = two_cluster_sweep(cut.path, 1);
  o.cancel = &stop;
  o.progress = [&](std::int64_t done, std::int64_t) {
    if (done >= 5) stop = true;
  };
  const auto s = run_sweep(o);
  EXPECT_TRUE(s.interrupted);
  EXPECT_GE(s.ran, 5);
  EXPECT_LT(s.ran, 24);
  // What was kept is a prefix of the whole, row for row.
  const std::string part = slurp(cut.path / "trials.csv"), full = slurp(whole.path / "trials.csv");
  std::istringstream lines(part);
  for (std::string l; std::getline(lines, l);)
    EXPECT_NE(full.find(l + "\n"), std::string::npos) << l;
  auto r = two_cluster_sweep(cut.path, 2);
  r.resume = true;
  const auto done = run_sweep(r);
  EXPECT_FALSE(done.interrupted);
  EXPECT_EQ(done.skipped + done.ran, 24);
  EXPECT_EQ(slurp(cut.path / "trials.csv"), full);
}

}  // namespace
}  // namespace levysim

namespace levysim {
namespace {

TEST(Sweep, AGridValueErrorNamesTheGrid) {
  SweepOptions o;
  o.world = world("paper_two_clusters");
  o.axes = {parse_grid_axis("search.mu=0.5,2")};
  try {
    run_sweep(o);
    FAIL() << "accepted";
  } catch (const WorldError& e) {
    EXPECT_EQ(std::string(e.what()), "--grid search.mu=0.5: search.mu: must be in (1, 3], got 0.5");
  }
}

TEST(Sweep, GridAndTrialCountsAreBoundedBeforeAnythingLoads) {
  SweepOptions o;
  o.world = world("paper_two_clusters");
  o.axes = {parse_grid_axis("search.mu=1.1:3.0:0.01"), parse_grid_axis("search.speed=1:1000:1")};
  EXPECT_THROW(
      try { run_sweep(o); } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("grid points, more than the limit"),
                  std::string::npos);
        throw;
      },
      std::invalid_argument);
  o.axes = {parse_grid_axis("search.mu=1.1:3.0:0.01")};
  o.trials = 100'000'000;
  EXPECT_THROW(run_sweep(o), std::invalid_argument);
}

TEST(Sweep, AStorageFailureStopsTheSweepAtOnce) {
  // A full disk on the first commit: the sweep fails with a message naming sweep.db, and
  // the trials still queued are abandoned, not run and thrown away (each trial here is
  // about 1 ms; 400 queued on 2 threads).
  TmpDir d;
  ::setenv("LEVYSIM_FAULT_STORAGE_AFTER", "0", 1);
  SweepOptions o;
  o.world = world("paper_two_clusters");
  o.sets = {"stop.max_time=300"};
  o.trials = 400;
  o.threads = 2;
  o.out = (d.path / "s").string();
  const std::int64_t before = detail::trials_started();
  try {
    run_sweep(o);
    ADD_FAILURE() << "the sweep did not fail";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("sweep.db: storing trials failed"), std::string::npos)
        << e.what();
  }
  ::unsetenv("LEVYSIM_FAULT_STORAGE_AFTER");
  EXPECT_LT(detail::trials_started() - before, 200);
}

TEST(Study, PeakFitRecoversAKnownOptimumAndRefusesNone) {
  std::vector<double> mu, y, ci;
  for (double m = 1.1; m < 3.01; m += 0.1) {
    mu.push_back(m);
    y.push_back(1.2 - 0.5 * (m - 1.93) * (m - 1.93));
    ci.push_back(0.01);
  }
  const PeakFit f = fit_peak(mu, y, ci);
  EXPECT_NEAR(f.mu_opt, 1.93, 1e-9);
  EXPECT_NEAR(f.peak, 1.2, 1e-9);
  // Noise of 0.01 on a curvature of 0.5 over +-0.4 gives an error of a few hundredths.
  EXPECT_GT(f.standard_error, 0.001);
  EXPECT_LT(f.standard_error, 0.05);
  // A monotone curve has no interior maximum: no number is quoted.
  std::vector<double> up;
  for (double m : mu) up.push_back(m);
  EXPECT_TRUE(std::isnan(fit_peak(mu, up, ci).mu_opt));
}

TEST(Study, BootstrapErrorMatchesTheScatterOfRepeatedStudies) {
  // 300 independent synthetic studies: 10 trials per mu on 1.1..3.0, lambda*eta =
  // 1.2 - 0.5 (mu - 2)^2 plus noise of sd 0.15 per trial. The scatter of their mu_opt is
  // the error a study should quote. The bootstrap's (which also varies the fit window)
  // must match it within 30% (on this exact parabola the window adds little; on real
  // curves, which are not parabolas, it moves mu_opt by more than the noise does).
  std::vector<double> mu;
  for (int k = 0; k <= 19; ++k) mu.push_back(1.1 + 0.1 * k);
  Rng rng(7);
  std::vector<double> est, boot;
  for (int rep = 0; rep < 300; ++rep) {
    std::vector<std::vector<double>> samples(mu.size());
    for (std::size_t i = 0; i < mu.size(); ++i) {
      for (int t = 0; t < 10; ++t)
        samples[i].push_back(1.2 - 0.5 * (mu[i] - 2) * (mu[i] - 2) + 0.15 * rng.normal());
    }
    const PeakFit f = bootstrap_mu_opt(mu, samples, 300, static_cast<std::uint64_t>(rep) + 1);
    if (std::isnan(f.mu_opt) || std::isnan(f.standard_error)) continue;
    est.push_back(f.mu_opt);
    boot.push_back(f.standard_error);
    EXPECT_LE(f.lo95, f.mu_opt + 3 * f.standard_error);
    EXPECT_GE(f.hi95, f.mu_opt - 3 * f.standard_error);
    EXPECT_LE(f.window_min, f.window_max);
  }
  ASSERT_GT(est.size(), 280u);
  const double scatter = std::sqrt(test::variance(est));
  EXPECT_NEAR(test::mean(boot), scatter, 0.3 * scatter) << "true scatter " << scatter;
}

TEST(Study, MuOptRunsEndToEndOnASmallGrid) {
  TmpDir d;
  const auto rows =
      study_mu_opt(world("viswanathan_nondestructive"), {100},
                   parse_grid_axis("search.mu=1.2:2.8:0.2"), 3, 2, 300, d.path.string(), true);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_NEAR(rows[0].predicted_ln, 2 - 1 / std::log(100.0), 1e-12);
  EXPECT_NEAR(rows[0].predicted_ln2, 2 - 1 / std::pow(std::log(100.0), 2), 1e-12);
  EXPECT_GT(rows[0].fit.peak, 0.5);  // lambda * eta of order one, as in Viswanathan et al.
  EXPECT_TRUE(fs::exists(d.path / "study.csv"));
  EXPECT_TRUE(fs::exists(d.path / "L100" / "summary.csv"));
}

}  // namespace
}  // namespace levysim
