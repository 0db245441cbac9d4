#include "levysim/core/trial.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "levysim/core/agent_kinematic.hpp"
#include "levysim/core/levy.hpp"
#include "levysim/io/output.hpp"
#include "levysim/io/world_io.hpp"
#include "run_files.hpp"
#include "stats.hpp"

namespace levysim {
namespace {

namespace fs = std::filesystem;

World paper(const std::string& name, std::vector<std::string> sets = {}) {
  return load_world(std::string(LEVYSIM_SOURCE_DIR) + "/worlds/" + name + ".yaml", sets);
}

double segment_distance(const Vec3& q, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((q - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - q).norm();
}

// The model's invariants, checked by brute force on the logs of a destructive run.
void check_destructive_invariants(const World& w, const TrialResult& r) {
  const double rd = w.search.detection_radius, rc = w.search.collect_radius;
  auto alive_at = [&](std::size_t i, double t) {
    return std::isnan(r.first_collected[i]) || r.first_collected[i] > t;
  };
  // 1. No forage segment passes closer than r_d to a reward alive at the time.
  for (std::size_t k = 1; k < r.trajectory.size(); ++k) {
    const auto& a = r.trajectory[k - 1];
    const auto& b = r.trajectory[k];
    if (b.mode != Mode::Forage) continue;
    for (std::size_t i = 0; i < r.rewards.size(); ++i) {
      if (!alive_at(i, b.t)) continue;
      ASSERT_GE(segment_distance(r.rewards[i].position, a.p, b.p), rd - 1e-9)
          << "reward " << i << " missed on segment " << k;
    }
  }
  // 2. Detections happen at exactly r_d; collections within collect_radius; each reward
  //    collected once; after mode_forage nothing alive is within r_d.
  std::vector<int> collected(r.rewards.size(), 0);
  std::int64_t n_collect = 0;
  for (const auto& e : r.events) {
    if (e.kind == EventKind::Detect) {
      ASSERT_NEAR((r.rewards[e.reward].position - e.p).norm(), rd, 1e-9);
    }
    if (e.kind == EventKind::Collect) {
      ASSERT_LE((r.rewards[e.reward].position - e.p).norm(), rc + 1e-9);
      ASSERT_EQ(++collected[e.reward], 1) << "reward " << e.reward << " collected twice";
      ++n_collect;
    }
    if (e.kind == EventKind::ModeForage) {
      for (std::size_t i = 0; i < r.rewards.size(); ++i) {
        if (alive_at(i, e.t)) {
          ASSERT_GT((r.rewards[i].position - e.p).norm(), rd);
        }
      }
    }
  }
  EXPECT_EQ(n_collect, r.rewards_collected);
  EXPECT_EQ(r.visits, r.rewards_collected);
}

TEST(Trial, PaperWorldsKeepTheModelInvariants) {
  for (const char* name : {"paper_single_cluster", "paper_two_clusters"}) {
    const World w = paper(name);
    const TrialResult r = run_trial(w, 1);
    EXPECT_EQ(r.status, Status::Completed) << name;
    EXPECT_EQ(r.rewards_collected, r.rewards_total);
    check_destructive_invariants(w, r);
  }
  const World w3 = paper("paper_four_clusters_3d", {"stop.max_time=8000"});
  const TrialResult r3 = run_trial(w3, 2);
  EXPECT_EQ(r3.status, Status::MaxTime);
  EXPECT_DOUBLE_EQ(r3.time, 8000.0);
  check_destructive_invariants(w3, r3);
}

TEST(Trial, OtherPoliciesAndBoundariesKeepTheInvariants) {
  for (const auto& sets :
       std::vector<std::vector<std::string>>{{"search.policy=ballistic"},
                                             {"search.policy=brownian"},
                                             {"search.policy=lawnmower"},
                                             {"arena.boundary=reflect"},
                                             {"search.mu=1.2", "search.max_flight=300"}}) {
    const World w = paper("paper_two_clusters", sets);
    const TrialResult r = run_trial(w, 3);
    check_destructive_invariants(w, r);
  }
}

TEST(Trial, ModeAAndModeBInOrderOnAHandBuiltWorld) {
  // The lawnmower is deterministic: start (0, 0); lanes at y = 5, 15, ... (r_d = 5);
  // one reward at (50, 5) on the first lane.
  const World w = load_world_text(R"(
dimensions: 2
arena: {min: [0, 0], max: [100, 100]}
start: [0, 0]
rewards: {points: [[50, 5]]}
search: {policy: lawnmower, detection_radius: 5, collect_radius: 0.5, speed: 2}
)",
                                  "hand");
  const TrialResult r = run_trial(w, 1);
  ASSERT_EQ(r.status, Status::Completed);
  std::vector<EventKind> kinds;
  for (const auto& e : r.events) kinds.push_back(e.kind);
  EXPECT_EQ(kinds,
            (std::vector<EventKind>{EventKind::Detect, EventKind::ModeCollect, EventKind::Approach,
                                    EventKind::Collect, EventKind::End}));
  // Detected where the lane meets the detection circle: 5 m to the lane, 45 m along it.
  EXPECT_DOUBLE_EQ(r.events[0].t, 50.0 / 2);
  EXPECT_NEAR(r.events[0].p.x(), 45.0, 1e-12);
  // Collected collect_radius short of it.
  EXPECT_DOUBLE_EQ(r.events[3].t, (50.0 + 4.5) / 2);
  EXPECT_NEAR(r.events[3].p.x(), 49.5, 1e-12);
  EXPECT_EQ(r.flights_log.back().end, LegEnd::Detection);
}

TEST(Trial, ReturnsToForagingWhenNothingIsLeftInRange) {
  // Two rewards 30 m apart: collect one, go back to Mode A, find the other by search.
  const World w = load_world_text(R"(
dimensions: 2
arena: {min: [0, 0], max: [100, 100]}
start: [0, 0]
rewards: {points: [[50, 5], [80, 5]]}
search: {policy: lawnmower, detection_radius: 5}
)",
                                  "hand");
  const TrialResult r = run_trial(w, 1);
  ASSERT_EQ(r.status, Status::Completed);
  int forage = 0;
  for (const auto& e : r.events) forage += e.kind == EventKind::ModeForage;
  EXPECT_EQ(forage, 1);
  EXPECT_EQ(r.rewards_collected, 2);
}

// Ballistic first-detection distance in a uniform field: exponential, mean lambda.
std::vector<double> free_paths(int dims, double density, double extent, int fields, int per_field) {
  const World w = load_world_text(
      fmt::format(
          "dimensions: {}\narena: {{min: [{}], max: [{}], boundary: periodic}}\nstart: [{}]\n"
          "rewards: {{poisson: {{density: {}}}}}\nsearch: {{detection_radius: 1}}\n",
          dims, fmt::join(std::vector<double>(dims, 0.0), ","),
          fmt::join(std::vector<double>(dims, extent), ","),
          fmt::join(std::vector<double>(dims, extent / 2), ","), density),
      "free_path");
  std::vector<double> out;
  for (int f = 0; f < fields; ++f) {
    const RewardField field(w, place_rewards(w, 100 + f));
    KinematicAgent agent(w);
    Rng rng(200 + f);
    std::vector<Sighting> seen;
    for (int i = 0; i < per_field; ++i) {
      AgentState s;
      do {
        for (int j = 0; j < dims; ++j) s.p[j] = rng.uniform(0, extent);
        field.within(s.p, 1.0, seen);
      } while (!seen.empty());  // the law holds given no target in the starting ball
      Sensing sense{1.0, {}, 1.0, {}, 0};
      const auto m = agent.move(s, random_direction(rng, dims), kInf, field, sense, 1e9,
                                Mode::Forage, nullptr);
      EXPECT_EQ(m.end, LegEnd::Detection);
      out.push_back(m.executed);
    }
  }
  return out;
}

TEST(Trial, BallisticFreePathIsExponentialWithMeanLambda2D) {
  const double rho = 0.005, lambda = mean_free_path(rho, 1.0, 2);  // 100 m
  const auto x = free_paths(2, rho, 2000, 10, 300);
  const double n = static_cast<double>(x.size());
  EXPECT_NEAR(test::mean(x), lambda, 4 * lambda / std::sqrt(n));
  EXPECT_LT(test::ks_statistic(x, [&](double l) { return 1 - std::exp(-l / lambda); }),
            test::ks_critical_001(x.size()));
}

TEST(Trial, BallisticFreePathIsExponentialWithMeanLambda3D) {
  const double rho = 0.01, lambda = mean_free_path(rho, 1.0, 3);  // 31.8 m
  const auto x = free_paths(3, rho, 200, 6, 500);
  const double n = static_cast<double>(x.size());
  EXPECT_NEAR(test::mean(x), lambda, 4 * lambda / std::sqrt(n));
  EXPECT_LT(test::ks_statistic(x, [&](double l) { return 1 - std::exp(-l / lambda); }),
            test::ks_critical_001(x.size()));
}

TEST(Trial, NonDestructiveRevisitsOnlyAfterLeavingRestartDistance) {
  const World w = load_world_text(R"(
dimensions: 2
arena: {min: [-50, -50], max: [50, 50], boundary: periodic}
rewards: {poisson: {density: 0.01}}
search: {detection_radius: 2, restart_distance: 3, foraging: non_destructive, min_flight: 1}
stop: {max_time: 5000, when: max_time}
)",
                                  "ndf");
  const TrialResult r = run_trial(w, 4);
  EXPECT_EQ(r.status, Status::MaxTime);
  EXPECT_GT(r.visits, r.rewards_collected);  // revisits happen
  // Between two visits of the same reward the searcher went farther than r_o from it:
  // check on the trajectory vertices (the farthest point of a segment is a vertex).
  RewardField field(w, r.rewards);
  std::vector<double> last_visit(r.rewards.size(), -1);
  std::size_t v = 0;
  for (const auto& e : r.events) {
    if (e.kind != EventKind::Visit) continue;
    const double prev = last_visit[e.reward];
    if (prev >= 0) {
      double far = 0;
      for (; v < r.trajectory.size() && r.trajectory[v].t <= e.t; ++v)
        if (r.trajectory[v].t >= prev)
          far = std::max(far, field.offset_to(r.trajectory[v].p, e.reward).norm());
      EXPECT_GT(far, 3.0) << "reward " << e.reward << " revisited at " << e.t;
    }
    last_visit[e.reward] = e.t;
    v = 0;
  }
}

TEST(Trial, NonDestructiveVisitsEndAtTheReward) {
  // Viswanathan's searcher flies to the target itself: every visit is made at distance 0
  // (not collect_radius short), and the next flight starts there.
  const World w = paper("viswanathan_nondestructive", {"search.collect_radius=0.6"});
  const TrialResult r = run_trial(w, 3);
  const RewardField field(w, r.rewards);
  int visits = 0;
  for (std::size_t k = 0; k < r.events.size(); ++k) {
    const auto& e = r.events[k];
    if (e.kind != EventKind::Visit) continue;
    ++visits;
    ASSERT_LT(field.offset_to(e.p, e.reward).norm(), 1e-9) << "visit " << visits;
  }
  EXPECT_GT(visits, 100);
  // After a visit Mode B looks again among the rewards that are not hidden, so no flight
  // starts inside another reward's r_d ball: every detection is at exactly r_d.
  for (const auto& e : r.events) {
    if (e.kind == EventKind::Detect) {
      ASSERT_NEAR(field.offset_to(e.p, e.reward).norm(), w.search.detection_radius, 1e-9);
    }
  }
  // A dense field, where rewards within r_d of each other are the rule.
  const World dense = load_world_text(R"(
dimensions: 2
arena: {min: [-25, -25], max: [25, 25], boundary: truncate}
rewards: {poisson: {density: 0.4}}
search: {detection_radius: 1, restart_distance: 2, foraging: non_destructive, speed: 1}
stop: {max_time: 1200, when: max_time}
)",
                                      "dense");
  const TrialResult d = run_trial(dense, 1);
  const RewardField dense_field(dense, d.rewards);
  for (const auto& e : d.events) {
    if (e.kind == EventKind::Detect) {
      ASSERT_NEAR(dense_field.offset_to(e.p, e.reward).norm(), 1.0, 1e-9) << "t = " << e.t;
    }
  }
  for (const auto& f : d.flights_log)
    ASSERT_FALSE(f.end == LegEnd::Detection && f.executed_length == 0) << "flight " << f.index;
}

TEST(Trial, PickedRuleCollectsOnlyThePickedReward) {
  // The paper's Mode B: one collection per approach, of the approached reward; `arrival`
  // collects more per approach in a dense cluster; `path` collects what it passes.
  const World w = paper("paper_two_clusters", {"stop.max_time=3000"});
  for (std::uint64_t seed : {1, 2, 3}) {
    const TrialResult r = run_trial(w, seed);
    RewardId target = kNone;
    int approaches = 0, collects = 0;
    for (const auto& e : r.events) {
      if (e.kind == EventKind::Approach) target = e.reward, ++approaches;
      if (e.kind == EventKind::Collect) {
        ++collects;
        ASSERT_EQ(e.reward, target) << "seed " << seed << " at t = " << e.t;
        target = kNone;  // one collection per approach
      }
    }
    // The last approach may be cut by the time limit.
    EXPECT_EQ(collects, approaches - (r.status == Status::MaxTime ? 1 : 0));
    EXPECT_GT(collects, 300);
    check_destructive_invariants(w, r);
  }
  World arrival = w, path = w;
  arrival.search.collect = CollectRule::Arrival;
  path.search.collect = CollectRule::Path;
  auto per_approach = [](const TrialResult& r) {
    double a = 0, c = 0;
    for (const auto& e : r.events) {
      a += e.kind == EventKind::Approach;
      c += e.kind == EventKind::Collect;
    }
    return c / a;
  };
  EXPECT_GT(per_approach(run_trial(arrival, 1)), 1.2);
  const TrialResult rp = run_trial(path, 1);
  EXPECT_GT(per_approach(rp), 1.2);
  check_destructive_invariants(path, rp);
  // `path`: no reward alive at the time comes within collect_radius of a segment.
  for (std::size_t k = 1; k < rp.trajectory.size(); ++k) {
    const auto& a = rp.trajectory[k - 1];
    const auto& b = rp.trajectory[k];
    for (std::size_t i = 0; i < rp.rewards.size(); ++i) {
      const double tc = rp.first_collected[i];
      if (!std::isnan(tc) && tc <= b.t) continue;
      ASSERT_GT(segment_distance(rp.rewards[i].position, a.p, b.p), w.search.collect_radius - 1e-9)
          << "reward " << i << " passed on segment " << k;
    }
  }
}

TEST(Trial, PickedRuleAgreesWithAnIndependentImplementationOfThePaper) {
  // An independent implementation of the paper's rule (pick one reward in range, go to
  // it, collect only it) completes paper_two_clusters in 7048 +- 118 s (mean and standard
  // error over 200 seeds). levysim's default must agree within 4 combined standard errors.
  const World w = paper("paper_two_clusters");
  std::vector<double> t;
  for (std::uint64_t seed = 1; seed <= 200; ++seed) {
    const TrialResult r = run_trial(w, seed, TrialOptions{.full_logs = false});
    ASSERT_EQ(r.status, Status::Completed);
    t.push_back(r.time);
  }
  const double m = test::mean(t), se = std::sqrt(test::variance(t) / static_cast<double>(t.size()));
  EXPECT_NEAR(m, 7048, 4 * std::hypot(se, 118.0)) << "levysim: " << m << " +- " << se;
}

TEST(Trial, FirstCollectionTimeIsTheClustersFirstCollection) {
  // In the 3D world clusters 1 and 2 lie closer than r_d: cluster 2 is often "detected"
  // from inside cluster 1. Its first collection comes only when one of its rewards is
  // collected, at or after the detection.
  const World w = paper("paper_four_clusters_3d", {"stop.max_time=20000"});
  int early = 0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const TrialResult r = run_trial(w, seed);
    std::vector<double> first(r.clusters.size(), kNaN);
    std::vector<double> dist(r.clusters.size(), kNaN);
    for (const auto& e : r.events)
      if (e.kind == EventKind::Collect && std::isnan(first[e.cluster])) first[e.cluster] = e.t;
    for (std::size_t c = 0; c < r.clusters.size(); ++c) {
      const auto& cs = r.clusters[c];
      if (std::isnan(first[c])) {
        EXPECT_TRUE(std::isnan(cs.first_collection_time));
        continue;
      }
      EXPECT_EQ(cs.first_collection_time, first[c]) << "seed " << seed << " cluster " << c;
      EXPECT_GE(cs.first_collection_time, cs.first_detection_time);
      EXPECT_GE(cs.first_collection_distance, cs.first_detection_distance);
      early += cs.first_collection_time > cs.first_detection_time + 100;
    }
  }
  EXPECT_GT(early, 0);  // the two definitions do differ
}

TEST(Trial, SameSeedGivesByteIdenticalFilesOtherSeedsDiffer) {
  const fs::path tmp = fs::temp_directory_path() / fmt::format("levysim_det_{}", ::getpid());
  const World w = paper("paper_two_clusters");
  const auto a = test::run_files(w, 5, tmp / "a");
  const auto b = test::run_files(w, 5, tmp / "b");
  const auto c = test::run_files(w, 6, tmp / "c");
  ASSERT_EQ(a.size(), 5u);
  for (const auto& [name, text] : a) {
    EXPECT_EQ(text, b.at(name)) << name;
    EXPECT_NE(text, c.at(name)) << name;
  }
  fs::remove_all(tmp);
}

TEST(Trial, GoldenSummaryPinsAShortRun) {
  // A change that moves any number here changes what users get for the same seed: if it
  // is meant, update the pins and say so in the commit.
  const World w = paper("paper_two_clusters", {"stop.max_time=2000"});
  const TrialResult r = run_trial(w, 1, TrialOptions{.full_logs = false});
  EXPECT_EQ(r.status, Status::MaxTime);
  EXPECT_EQ(r.flights, 32);
  EXPECT_EQ(r.rewards_collected, 523);
  EXPECT_NEAR(r.clusters[1].first_detection_time, 544.2283678635403, 1e-9);
  EXPECT_NEAR(r.clusters[1].first_collection_time, 548.9783678635403, 1e-9);
  EXPECT_TRUE(std::isnan(r.clusters[0].first_detection_time));
  EXPECT_TRUE(std::isnan(r.clusters[0].first_collection_time));
}

TEST(Trial, ArrivalRuleReproducesTheRunsOfBeforeTheCollectKey) {
  // `search.collect: arrival` is what levysim did before the key existed (and before the
  // default became the paper's `picked`): these are the pins of that version.
  const World w = paper("paper_two_clusters", {"stop.max_time=2000", "search.collect=arrival"});
  const TrialResult r = run_trial(w, 1, TrialOptions{.full_logs = false});
  EXPECT_EQ(r.status, Status::MaxTime);
  EXPECT_EQ(r.flights, 41);
  EXPECT_EQ(r.rewards_collected, 1000);
  EXPECT_NEAR(r.clusters[1].first_detection_time, 544.2283678635403, 1e-9);
  EXPECT_NEAR(r.clusters[1].depleted_time, 1886.543304360554, 1e-9);
  EXPECT_TRUE(std::isnan(r.clusters[0].first_detection_time));
}

TEST(Trial, SummaryLogsMatchFullLogs) {
  const World w = paper("paper_two_clusters");
  const TrialResult full = run_trial(w, 8);
  const TrialResult lean = run_trial(w, 8, TrialOptions{.full_logs = false});
  EXPECT_EQ(full.time, lean.time);
  EXPECT_EQ(full.flights, lean.flights);
  EXPECT_EQ(full.rewards_collected, lean.rewards_collected);
  EXPECT_TRUE(lean.trajectory.empty() && lean.events.empty());
}

TEST(Trial, MuAHairAboveOneWithUnboundedFlightsEndsCleanlyInEveryBoundaryMode) {
  // Flights of up to 1e300 m and more: each ends at a wall, a detection or the time limit,
  // and every logged position is finite and inside the arena.
  for (const char* b : {"truncate", "reflect", "periodic"}) {
    const World w =
        paper("paper_single_cluster", {"search.mu=1.000001", "search.max_flight=.inf",
                                       fmt::format("arena.boundary={}", b), "stop.max_time=20000"});
    const TrialResult r = run_trial(w, 2);
    EXPECT_TRUE(r.status == Status::MaxTime || r.status == Status::Completed) << b;
    EXPECT_LE(r.time, 20000.0) << b;
    EXPECT_TRUE(std::isfinite(r.distance)) << b;
    for (const auto& p : r.trajectory)
      for (int i = 0; i < 2; ++i)
        ASSERT_TRUE(p.p[i] >= w.arena.min[i] - 1e-6 && p.p[i] <= w.arena.max[i] + 1e-6)
            << b << " at t = " << p.t;
  }
}

TEST(Trial, FullLogsStopAtTheirRowLimitInsideAFlight) {
  // One ballistic flight in an empty periodic arena wraps for ever, two trajectory rows a
  // wrap: with full logs it ends `log_limit` near the limit, inside the flight, instead of
  // growing until memory runs out.
  const World w =
      paper("paper_single_cluster",
            {"search.policy=ballistic", "arena.boundary=periodic", "rewards.clusters[0].count=0",
             "stop.max_time=1e12", "stop.when=max_time"});
  const TrialResult r = run_trial(w, 1, TrialOptions{.full_logs = true, .max_log_rows = 20000});
  EXPECT_EQ(r.status, Status::LogLimit);
  EXPECT_EQ(r.flights, 1);
  EXPECT_GE(r.trajectory.size(), 20000u);
  EXPECT_LT(r.trajectory.size(), 20000u + 2 * 4096 + 2);
  EXPECT_LT(r.time, 1e12);
  // Summary logs have no such limit (nothing grows): the same run would go on to 1e12 s.
}

TEST(Trial, StopsAtMaxFlights) {
  const TrialResult r = run_trial(paper("paper_two_clusters", {"stop.max_flights=10"}), 1);
  EXPECT_EQ(r.status, Status::MaxFlights);
  EXPECT_EQ(r.flights, 10);
}

TEST(Trial, AllClustersFoundRecordsArrivalOrder) {
  const TrialResult r =
      run_trial(paper("paper_four_clusters_3d", {"stop.when=all_clusters_found"}), 1);
  ASSERT_EQ(r.status, Status::Completed);
  ASSERT_EQ(r.arrival_order.size(), 4u);
  double prev = 0;
  for (int c : r.arrival_order) {
    EXPECT_GE(r.clusters[c].first_detection_time, prev);
    prev = r.clusters[c].first_detection_time;
  }
}

}  // namespace
}  // namespace levysim
