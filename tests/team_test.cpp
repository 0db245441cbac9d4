// Teams (World::team): several members share one reward field. These tests check the
// shared-field rules by brute force over whole runs, the re-plan when a target disappears
// against an analytic answer, and that the team's machinery leaves a single searcher's
// outputs byte for byte as they were.
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "levysim/core/rng.hpp"
#include "levysim/core/search.hpp"
#include "levysim/core/trial.hpp"
#include "levysim/io/output.hpp"
#include "levysim/io/world_io.hpp"
#include "run_files.hpp"

namespace levysim {
namespace {

World shipped(const std::string& name, std::vector<std::string> sets = {}) {
  return load_world(std::string(LEVYSIM_SOURCE_DIR) + "/worlds/" + name + ".yaml", sets);
}

std::string all_logs(const World& w, const TrialResult& r) {
  std::string s;
  for (const char* log : {"trajectory", "flights", "events", "rewards"}) s += log_csv(w, r, log);
  nlohmann::ordered_json j = summary_json(w, r);
  j.erase("wall_time");
  return s + j.dump();
}

// A single searcher through the team's machinery (every move pending, its rows held back
// until committed) writes exactly what the single searcher writes.
TEST(Team, OneMemberThroughTheTeamMachineryWritesTheSameBytes) {
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases = {
      {"paper_two_clusters", {}},
      {"paper_single_cluster", {}},
      {"paper_four_clusters_3d", {"stop.max_time=2000"}},
      {"viswanathan_destructive", {}},
      {"viswanathan_nondestructive", {"stop.max_time=3000"}},
      {"paper_two_clusters", {"search.drift.velocity=[0.4, -0.3]", "search.drift.noise=0.2"}},
      {"poisson_field", {"stop.max_time=2000"}},
      {"paper_two_clusters", {"search.collect=arrival"}},
      {"paper_two_clusters", {"search.collect=path"}},
      {"paper_two_clusters", {"search.policy=ballistic"}},
      {"urban_blocks", {"stop.max_time=3000"}},
      {"urban_blocks", {"stop.max_time=3000", "search.line_of_sight=false"}},
      {"forest", {"stop.max_time=3000", "search.collect=arrival"}},
      {"hills", {"stop.max_time=2000"}},
  };
  for (const auto& [name, sets] : cases) {
    const World w = shipped(name, sets);
    for (std::uint64_t seed : {1u, 7u}) {
      const TrialResult a = run_trial(w, seed);
      const TrialResult b = run_trial(w, seed, TrialOptions{.team_engine = true});
      EXPECT_EQ(all_logs(w, a), all_logs(w, b)) << name << " " << fmt::format("{}", sets);
    }
  }
}

// A member's position at time t on its own polyline (rows in time order).
Vec3 position_at(const std::vector<TrajectoryPoint>& rows, double t) {
  auto it = std::upper_bound(rows.begin(), rows.end(), t,
                             [](double x, const TrajectoryPoint& r) { return x < r.t; });
  if (it == rows.begin()) return rows.front().p;
  if (it == rows.end()) return rows.back().p;
  const auto& b = *it;
  const auto& a = *(it - 1);
  if (b.t == a.t) return a.p;
  return a.p + (t - a.t) / (b.t - a.t) * (b.p - a.p);
}

struct Audit {
  int passes_of_collected = 0;  // forage segments that crossed a ball emptied by another
  int cut_approaches = 0;       // approaches whose target another member collected first
};

// The team model's invariants over a whole run (open worlds, no drift): each reward
// collected once, by a member standing within c of it; per member a time-ordered polyline
// at search speed; detections only of alive rewards, at r_d, where the member is; no
// forage segment enters the r_d ball of a reward alive at that moment; an approach whose
// target another member collects ends there and then.
Audit check_team_run(const World& w, const TrialResult& r) {
  Audit out;
  const double rd = w.search.detection_radius, rc = w.search.collect_radius;
  const double v = w.search.speed;
  const int n = w.team.size;
  EXPECT_EQ(static_cast<int>(r.team.size()), n);
  std::vector<std::vector<TrajectoryPoint>> rows(static_cast<std::size_t>(n));
  for (const auto& p : r.trajectory) {
    EXPECT_GE(p.agent, 0);
    EXPECT_LT(p.agent, n);
    rows[static_cast<std::size_t>(p.agent)].push_back(p);
  }
  double distance = 0;
  for (int k = 0; k < n; ++k) {
    const auto& m = rows[static_cast<std::size_t>(k)];
    EXPECT_FALSE(m.empty());
    double d = 0;
    for (std::size_t i = 1; i < m.size(); ++i) {
      EXPECT_GE(m[i].t, m[i - 1].t) << "member " << k << " row " << i;
      const double step = (m[i].p - m[i - 1].p).norm();
      EXPECT_NEAR(step, v * (m[i].t - m[i - 1].t), 1e-9 * (1 + step)) << "member " << k;
      d += step;
    }
    EXPECT_DOUBLE_EQ(m.back().t, r.time) << "every member stops at the team's end";
    EXPECT_NEAR(d, r.team[static_cast<std::size_t>(k)].distance, 1e-6 * (1 + d));
    distance += r.team[static_cast<std::size_t>(k)].distance;
  }
  EXPECT_NEAR(r.distance, distance, 1e-9 * distance);

  // Collections: once each, where the collector is.
  std::map<RewardId, std::pair<double, int>> collected;  // reward -> (time, member)
  std::vector<std::int64_t> per_member(static_cast<std::size_t>(n), 0);
  double last = -1;
  for (const auto& e : r.events) {
    EXPECT_GE(e.t, last) << "events are written in time order";
    last = e.t;
    if (e.kind != EventKind::Collect) continue;
    EXPECT_TRUE(collected.emplace(e.reward, std::pair{e.t, e.agent}).second)
        << "reward " << e.reward << " collected twice";
    EXPECT_LE((r.rewards[static_cast<std::size_t>(e.reward)].position - e.p).norm(), rc + 1e-9);
    EXPECT_LE((position_at(rows[static_cast<std::size_t>(e.agent)], e.t) - e.p).norm(), 1e-6);
    ++per_member[static_cast<std::size_t>(e.agent)];
  }
  EXPECT_EQ(static_cast<std::int64_t>(collected.size()), r.rewards_collected);
  for (int k = 0; k < n; ++k)
    EXPECT_EQ(per_member[static_cast<std::size_t>(k)], r.team[static_cast<std::size_t>(k)].rewards);
  auto gone_by = [&](RewardId id, double t) {  // collected at or before t
    const auto it = collected.find(id);
    return it != collected.end() && it->second.first <= t;
  };

  // Detections and approaches only of alive rewards; an approach cut where its target went.
  std::vector<std::vector<const Event*>> own(static_cast<std::size_t>(n));
  for (const auto& e : r.events) own[static_cast<std::size_t>(e.agent)].push_back(&e);
  for (int k = 0; k < n; ++k) {
    const auto& ev = own[static_cast<std::size_t>(k)];
    for (std::size_t i = 0; i < ev.size(); ++i) {
      const Event& e = *ev[i];
      const Vec3& q = r.rewards[static_cast<std::size_t>(std::max(e.reward, 0))].position;
      if (e.kind == EventKind::Detect) {
        EXPECT_FALSE(gone_by(e.reward, e.t - 1e-12)) << "detected a collected reward";
        EXPECT_NEAR((q - e.p).norm(), rd, 1e-9);
        EXPECT_LE((position_at(rows[static_cast<std::size_t>(k)], e.t) - e.p).norm(), 1e-6);
      }
      if (e.kind == EventKind::Approach) {
        EXPECT_FALSE(gone_by(e.reward, e.t - 1e-12)) << "approached a collected reward";
        const auto it = collected.find(e.reward);
        // Collected by someone, unless the trial ended on the way.
        if (it == collected.end()) {
          EXPECT_TRUE(i + 1 < ev.size() && ev[i + 1]->kind == EventKind::End)
              << "reward " << e.reward << " approached, never collected";
        }
        // The next thing this member does (past its own pick-ups on the way, under
        // collect: path) happens when the other collected it.
        std::size_t j = i + 1;
        while (j < ev.size() &&
               (ev[j]->kind == EventKind::Collect || ev[j]->kind == EventKind::ClusterFound ||
                ev[j]->kind == EventKind::ClusterDepleted))
          ++j;
        if (it != collected.end() && it->second.second != k && j < ev.size()) {
          ++out.cut_approaches;
          EXPECT_DOUBLE_EQ(ev[j]->t, it->second.first)
              << "member " << k << " went on towards reward " << e.reward;
        }
      }
    }
  }

  // No forage segment enters the r_d ball of a reward while it is alive.
  for (int k = 0; k < n; ++k) {
    const auto& m = rows[static_cast<std::size_t>(k)];
    for (std::size_t s = 1; s < m.size(); ++s) {
      if (m[s].mode != Mode::Forage) continue;
      const Vec3 a = m[s - 1].p, b = m[s].p;
      const double len = (b - a).norm();
      if (len == 0) continue;
      const Vec3 d = (b - a) / len;
      for (std::size_t i = 0; i < r.rewards.size(); ++i) {
        const Vec3 w0 = r.rewards[i].position - a;
        const double along = w0.dot(d), perp2 = w0.squaredNorm() - along * along;
        if (perp2 >= rd * rd) continue;
        const double half = std::sqrt(rd * rd - perp2);
        const double u_in = std::max(0.0, along - half), u_out = std::min(len, along + half);
        // Touching the ball's edge at the segment's end is the detection itself.
        if (u_out - u_in <= 1e-9) continue;
        const double t_in = m[s - 1].t + u_in / v;
        const auto id = static_cast<RewardId>(i);
        EXPECT_TRUE(gone_by(id, t_in + 1e-9))
            << "member " << k << " segment " << s << " missed alive reward " << i;
        if (gone_by(id, t_in + 1e-9)) ++out.passes_of_collected;
      }
    }
  }
  return out;
}

TEST(Team, SharedFieldRulesHoldOverWholeRuns) {
  Audit total;
  for (const char* collect : {"picked", "arrival", "path"})
    for (int size : {2, 4, 8}) {
      const World w = shipped("paper_two_clusters",
                              {fmt::format("team.size={}", size),
                               fmt::format("search.collect={}", collect), "stop.max_time=4000"});
      for (std::uint64_t seed : {1u, 2u, 3u}) {
        SCOPED_TRACE(fmt::format("{} size {} seed {}", collect, size, seed));
        const TrialResult r = run_trial(w, seed);
        const Audit a = check_team_run(w, r);
        total.passes_of_collected += a.passes_of_collected;
        total.cut_approaches += a.cut_approaches;
      }
    }
  // Dense clusters: members meet in them, so the interactions these rules are about happen.
  EXPECT_GT(total.cut_approaches, 20);
  EXPECT_GT(total.passes_of_collected, 100);
}

TEST(Team, SharedFieldRulesHoldInThreeDimensionsAndWithSpreadStarts) {
  const World w =
      shipped("paper_four_clusters_3d", {"team.size=5", "team.spread=20", "stop.max_time=3000"});
  for (std::uint64_t seed : {4u, 5u}) {
    SCOPED_TRACE(seed);
    const TrialResult r = run_trial(w, seed);
    check_team_run(w, r);
    for (const auto& m : r.team) EXPECT_LE((m.start - w.start).norm(), 20.0);
    EXPECT_NE(r.team[0].start, r.team[1].start);
  }
}

// Member 1 stands 2 m from the only nearby reward, member 0 stands 8 m from it: both see it
// at t = 0 and set out; member 1 collects it at (2 - c) / v, and member 0 stops there and
// then, (8 - (2 - c)) m short of it... and looks again.
TEST(Team, AnApproachStopsWhereAnotherMemberCollectsItsTarget) {
  const std::string yaml = R"(
arena: {min: [-100, -100], max: [100, 100]}
rewards: {points: [[10, 0], [90, 90]]}
search: {detection_radius: 10, collect_radius: 0.5, speed: 2}
team: {size: 2, starts: [[2, 0], [12, 0]]}
stop: {max_time: 10}
)";
  const World w = load_world_text(yaml, "w.yaml");
  const TrialResult r = run_trial(w, 1);
  const double t1 = (2 - 0.5) / 2;
  std::vector<const Event*> zero, one;
  for (const auto& e : r.events) (e.agent == 0 ? zero : one).push_back(&e);
  ASSERT_GE(one.size(), 3u);
  EXPECT_EQ(one[1]->kind, EventKind::Approach);
  EXPECT_EQ(one[2]->kind, EventKind::Collect);
  EXPECT_DOUBLE_EQ(one[2]->t, t1);
  ASSERT_GE(zero.size(), 3u);
  EXPECT_EQ(zero[0]->kind, EventKind::ModeCollect);
  EXPECT_EQ(zero[1]->kind, EventKind::Approach);
  EXPECT_EQ(zero[1]->reward, 0);
  // Nothing else within r_d: back to Mode A at the moment of the collection, 1.5 m on.
  EXPECT_EQ(zero[2]->kind, EventKind::ModeForage);
  EXPECT_DOUBLE_EQ(zero[2]->t, t1);
  EXPECT_NEAR(zero[2]->p.x(), 2 + 2 * t1, 1e-12);
  EXPECT_NEAR(zero[2]->p.y(), 0, 1e-12);
  EXPECT_EQ(r.team[1].rewards, 1);
  EXPECT_EQ(r.team[0].rewards, 0);
}

// In non-destructive foraging the members never interact: member 0 of a team flies exactly
// the single searcher's path (its streams are the trial's), whatever the others do.
TEST(Team, NonDestructiveMembersDoNotInteractAndMemberZeroIsTheSingleSearcher) {
  const World one = shipped("viswanathan_nondestructive", {"stop.max_time=2000"});
  const World team = shipped("viswanathan_nondestructive", {"stop.max_time=2000", "team.size=3"});
  const TrialResult a = run_trial(one, 11);
  const TrialResult b = run_trial(team, 11);
  std::vector<TrajectoryPoint> zero;
  for (const auto& p : b.trajectory)
    if (p.agent == 0) zero.push_back(p);
  ASSERT_EQ(zero.size(), a.trajectory.size());
  for (std::size_t i = 0; i < zero.size(); ++i) {
    EXPECT_EQ(zero[i].t, a.trajectory[i].t);
    EXPECT_EQ(zero[i].p, a.trajectory[i].p);
  }
  EXPECT_EQ(b.team[0].visits, a.visits);
  EXPECT_EQ(b.team[0].flights, a.flights);
  EXPECT_GT(b.team[1].visits, 0);
}

TEST(Team, EachMemberDrawsFromItsOwnStreams) {
  EXPECT_EQ(member_seed(42, 0), 42u);
  EXPECT_NE(member_seed(42, 1), member_seed(42, 2));
  EXPECT_NE(member_seed(42, 1), 42u);
  const World w = shipped("paper_two_clusters", {"team.size=2", "stop.max_time=500"});
  const TrialResult r = run_trial(w, 3);
  // Same start, different streams: the first flights part ways at once.
  std::vector<Vec3> second(2, Vec3::Constant(kNaN));
  std::vector<int> seen(2, 0);
  for (const auto& p : r.trajectory)
    if (++seen[static_cast<std::size_t>(p.agent)] == 2)
      second[static_cast<std::size_t>(p.agent)] = p.p;
  EXPECT_GT((second[0] - second[1]).norm(), 1.0);
}

TEST(Team, MixedTeamsUseEachMembersOwnSearchKeys) {
  const std::string yaml = R"(
rewards: {clusters: [{center: [50, 50], radius: 10, count: 50}]}
search: {mu: 2.0, speed: 2}
team:
  size: 3
  members: [{}, {search: {speed: 4}}, {search: {policy: ballistic}}]
stop: {max_time: 300}
)";
  const World w = load_world_text(yaml, "w.yaml");
  EXPECT_EQ(w.member_search(0).speed, 2);
  EXPECT_EQ(w.member_search(1).speed, 4);
  EXPECT_EQ(w.member_search(1).mu, 2.0);  // the world's keys under the member's own
  EXPECT_EQ(w.member_search(2).policy, Policy::Ballistic);
  EXPECT_EQ(w.member_search(1).min_flight, 10);  // resolved as the world's are
  const TrialResult r = run_trial(w, 2);
  // Constant speeds: distance = speed * time for each.
  EXPECT_NEAR(r.team[0].distance, 2 * r.time, 1e-6);
  EXPECT_NEAR(r.team[1].distance, 4 * r.time, 1e-6);
}

using test::world_error;

TEST(Team, BadTeamsAreRefusedWithTheirKey) {
  const std::string base = "rewards: {clusters: [{center: [50, 50], radius: 10, count: 5}]}\n";
  const std::vector<std::tuple<std::string, std::string, std::string>> cases = {
      {"team: {size: 0}\n", "team.size", "from 1 to 256"},
      {"team: {size: 257}\n", "team.size", "from 1 to 256"},
      {"team: {size: 2, starts: [[0, 0]]}\n", "team.starts", "has 1 positions but team.size is 2"},
      {"team: {size: 2, starts: [[0, 0], [500, 0]]}\n", "team.starts[1]", "outside the arena"},
      {"team: {size: 2, spread: -1}\n", "team.spread", ">= 0"},
      {"team: {size: 2, spread: 3, starts: [[0, 0], [1, 1]]}\n", "team.spread", "one or the other"},
      {"team: {size: 2, members: [{}, {}, {}]}\n", "team.members", "has 3 entries"},
      {"team: {size: 2, members: [{}, {search: {mu: 4}}]}\n", "team.members[1].search.mu",
       "(1, 3]"},
      {"team: {size: 2, members: [{}, {search: {foraging: non_destructive}}]}\n",
       "team.members[1].search.foraging", "share one reward field"},
      {"team: {size: 2, members: [{}, {serch: {}}]}\n", "team.members[1].serch", "did you mean"},
      {"team: {size: 12}\nsearch: {policy: lawnmower}\n", "team.size",
       "12 members sweep with the lawnmower, but its pattern has 10 lanes"},
      {"team: {size: 2}\nagent: {type: quadrotor}\n", "team.starts", "needs team.starts"},
      // Lawnmowers with their own detection radius: their own lanes.
      {"team: {size: 3, members: [{}, {search: {policy: lawnmower, detection_radius: 150}},\n"
       "  {search: {policy: lawnmower}}]}\n",
       "team.members[1].search.policy",
       "2 members sweep with the lawnmower, but its pattern has 1"},
      // A team of one is drawn within its spread too.
      {"team: {size: 1, spread: 1e13}\n", "team.spread", "cannot be placed"},
      {"team: {size: 2, starts: [[0, 0], [50, 50]]}\n"
       "obstacles: [{box: {center: [50, 50], size: [4, 4]}}]\n",
       "team.starts[1]", "lies inside"},
  };
  for (const auto& [yaml, key, text] : cases) {
    const std::string msg = world_error(base + yaml);
    EXPECT_NE(msg.find("w.yaml:"), std::string::npos) << msg;
    EXPECT_NE(msg.find(key), std::string::npos) << yaml << " -> " << msg;
    EXPECT_NE(msg.find(text), std::string::npos) << yaml << " -> " << msg;
  }
  EXPECT_EQ(world_error(base + "team: {size: 4, spread: 5}\n"), "");
  // An empty starts list is the default, as written in the README's key list.
  EXPECT_EQ(world_error(base + "team: {size: 4, starts: [], spread: 0, members: []}\n"), "");
}

// A team's lawnmowers split the pattern's lanes into runs of consecutive lanes, one run
// each: together exactly the single lawnmower's pattern. Four of them, sweeping their
// strips at once, find the paper's two clusters in well under a quarter of one lawnmower's
// time (which collects the first cluster it finds before it sweeps on: 3214 s against
// 65 s), under the shared-field rules.
TEST(Team, LawnmowersShareTheLanes) {
  for (const auto& [name, sets] : std::vector<std::pair<std::string, std::vector<std::string>>>{
           {"paper_two_clusters", {"search.policy=lawnmower"}},
           {"paper_four_clusters_3d", {"search.policy=lawnmower"}}}) {
    const World w = shipped(name, sets);
    const auto all = lawnmower_waypoints(w, w.start);
    EXPECT_EQ(lawnmower_lanes(w) * 2, static_cast<long>(all.size())) << name;
    for (int parts : {2, 3, 4, 7}) {
      std::vector<Vec3> joined;
      for (int k = 0; k < parts; ++k) {
        // Each part from its end nearer the world's start: put it back in pattern order.
        auto p = lawnmower_part(w, all.front(), k, parts);
        const long lanes = static_cast<long>(p.size()) / 2;
        EXPECT_GE(lanes, lawnmower_lanes(w) / parts) << name << " " << k << "/" << parts;
        EXPECT_LE(lanes, lawnmower_lanes(w) / parts + 1) << name << " " << k << "/" << parts;
        if (!p.empty() && p.front() != all[joined.size()]) std::reverse(p.begin(), p.end());
        joined.insert(joined.end(), p.begin(), p.end());
      }
      EXPECT_EQ(joined, all) << name << " in " << parts << " parts";
    }
  }
  const World one =
      shipped("paper_two_clusters", {"search.policy=lawnmower", "stop.when=all_clusters_found"});
  const World four =
      shipped("paper_two_clusters",
              {"search.policy=lawnmower", "stop.when=all_clusters_found", "team.size=4",
               "team.starts=[[-100, 100], [-100, 60], [-100, 0], [-100, -40]]"});
  const TrialResult r1 = run_trial(one, 1), r4 = run_trial(four, 1);
  EXPECT_EQ(r1.status, Status::Completed);
  EXPECT_EQ(r4.status, Status::Completed);
  EXPECT_LT(r4.time, 0.25 * r1.time);
  EXPECT_NE(r4.clusters[0].first_member, r4.clusters[1].first_member) << "found in two strips";
  check_team_run(four, r4);
}

TEST(Team, ATeamsWorldRoundTripsThroughItsJson) {
  const World w = load_world_text(R"(
team:
  size: 3
  starts: [[0, 0], [10, 0], [0, 10]]
  members: [{}, {search: {mu: 1.5}}]
)",
                                  "w.yaml");
  const World back = load_world_text(world_to_json(w).dump(), "summary.json");
  EXPECT_EQ(world_to_json(back).dump(), world_to_json(w).dump());
  EXPECT_EQ(back.team.size, 3);
  EXPECT_EQ(back.member_search(1).mu, 1.5);
  EXPECT_EQ(back.team.starts[2], Vec3(0, 10, 0));
  // A single searcher's JSON has no `team`: a sweep's identity is unchanged.
  EXPECT_FALSE(world_to_json(shipped("paper_two_clusters")).contains("team"));
}

}  // namespace
}  // namespace levysim

namespace levysim {
namespace {

// all_clusters_found is met when the last cluster is registered: the trial stops at that
// moment, by that member (it used to stop after the finder's next move, an approach later).
TEST(Team, AllClustersFoundStopsWhenTheLastClusterIsFound) {
  for (int size : {1, 4}) {
    const World w = shipped("paper_two_clusters",
                            {"stop.when=all_clusters_found", fmt::format("team.size={}", size)});
    for (std::uint64_t seed : {1u, 2u, 3u}) {
      const TrialResult r = run_trial(w, seed);
      ASSERT_EQ(r.status, Status::Completed);
      const auto& last = r.clusters[static_cast<std::size_t>(r.arrival_order.back())];
      EXPECT_EQ(r.time, last.first_detection_time) << "size " << size << " seed " << seed;
      EXPECT_EQ(r.stopped_by, last.first_member);
      EXPECT_EQ(r.events.back().kind, EventKind::End);
    }
  }
}

}  // namespace
}  // namespace levysim

namespace levysim {
namespace {

// A cluster registered by a pick-up on the way (collect: path among obstacles) meets
// all_clusters_found inside a move: the trial ends when that move ends, with its rows and
// its end where the searcher is (a stop raised inside the move once re-flew it from the
// origin).
TEST(Team, AStopRuleMetInsideAMoveEndsTheTrialWhereTheSearcherIs) {
  const World w = load_world_text(R"(
arena: {min: [-50, -50], max: [50, 50]}
start: [10, 10]
rewards: {clusters: [{center: [18, 10], radius: 0.01, count: 1}, {center: [12, 14], radius: 0.01, count: 1}]}
obstacles: [{box: {center: [10.5, 11.2], size: [0.4, 0.4]}}]
search: {detection_radius: 10, collect_radius: 5, collect: path, speed: 2}
stop: {max_time: 1000, when: all_clusters_found}
)",
                                  "w.yaml");
  const TrialResult r = run_trial(w, 1);
  EXPECT_EQ(r.status, Status::Completed);
  ASSERT_GE(r.trajectory.size(), 2u);
  for (std::size_t i = 1; i < r.trajectory.size(); ++i) {
    EXPECT_GE(r.trajectory[i].t, r.trajectory[i - 1].t);
    EXPECT_NEAR((r.trajectory[i].p - r.trajectory[i - 1].p).norm(),
                2 * (r.trajectory[i].t - r.trajectory[i - 1].t), 1e-9);
  }
  EXPECT_EQ(r.events.back().kind, EventKind::End);
  EXPECT_EQ(r.events.back().p, r.trajectory.back().p);
  EXPECT_EQ(r.time, r.trajectory.back().t);
}

}  // namespace
}  // namespace levysim
