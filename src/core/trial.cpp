#include "levysim/core/trial.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "levysim/core/agent.hpp"
#include "levysim/core/search.hpp"

namespace levysim {

namespace {

class Trial {
 public:
  Trial(const World& w, std::uint64_t seed, const TrialOptions& opt)
      : w_(w),
        opt_(opt),
        obstacles_(make_obstacle_query(w)),
        field_(w, place_rewards(w, seed)),
        policy_(w),
        rng_(seed, Stream::Search),
        destructive_(w.search.foraging == Foraging::Destructive) {
    r_.seed = seed;
    if (opt.policy) r_.custom_policy = opt.policy_name.empty() ? "custom" : opt.policy_name;
    r_.rewards_total = static_cast<std::int64_t>(field_.size());
    r_.clusters.resize(w.rewards.clusters.size());
    for (std::size_t k = 0; k < w.rewards.clusters.size(); ++k)
      r_.clusters[k].count = w.rewards.clusters[k].count;
    if (!destructive_) visited_.assign(field_.size(), 0);
    if (opt.full_logs) r_.first_collected.assign(field_.size(), kNaN);
    s_.p = w.start;
    agent_ = make_agent(w, seed);
    if (obstacles_) {
      agent_->set_obstacles(obstacles_.get());
      policy_.set_blocked([a = agent_.get()](int k, const Vec3& p, const Vec3& d) {
        return a->blocked_at_once(k, p, d);
      });
      if (agent_->keeps_clearance()) policy_.set_at_obstacle(0);
    }
    if (opt.full_logs) agent_->set_vehicle_log(&r_.vehicle_log);
    agent_->set_cancel(opt.cancel);
    if (opt.full_logs) agent_->set_log_check([this] { return check_logs(); });
    sense_.radius = w.search.detection_radius;
    sense_.restart_distance = w.search.restart_distance;
    // A reward is passed by where the searcher detected it, on its r_d ball: the ball it
    // must leave is a nanometre wider, or a rounding hair would release it there at once.
    sense_.pass_distance = w.search.detection_radius + 1e-9 * (1 + w.search.detection_radius);
    if (destructive_ && w.search.collect == CollectRule::Path)
      agent_->set_pickup(w.search.collect_radius,
                         [this](const Pickup& k) { take(k.id, k.t, k.p, k.distance); });
  }

  TrialResult run() {
    const auto t0 = std::chrono::steady_clock::now();
    traj_ = opt_.full_logs ? &r_.trajectory : nullptr;
    agent_->begin(s_, traj_);
    // Rewards already within r_d at the entry: Mode B from the start.
    field_.within(s_.p, w_.search.detection_radius, seen_);
    keep_visible(seen_);
    if (!seen_.empty()) {
      sight_all(seen_);
      collect_from(pick(seen_));
    }
    while (!finished()) forage();
    event(EventKind::End, kNone);

    r_.time = s_.t;
    r_.distance = s_.distance;
    r_.efficiency = s_.distance > 0 ? static_cast<double>(r_.visits) / s_.distance : 0.0;
    if (opt_.full_logs) {
      r_.rewards.reserve(field_.size());
      for (std::size_t i = 0; i < field_.size(); ++i)
        r_.rewards.push_back(field_.reward(static_cast<RewardId>(i)));
    }
    r_.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (const auto v = agent_->vehicle_metrics()) {
      r_.quadrotor = true;
      r_.vehicle = *v;
    }
    return std::move(r_);
  }

 private:
  // True when the trial must end; sets the status.
  bool finished() {
    if (stopped_) return true;
    if (opt_.cancel && opt_.cancel->load(std::memory_order_relaxed))
      return stop(Status::Interrupted);
    const bool all = r_.rewards_total > 0 && r_.rewards_collected == r_.rewards_total;
    bool done = false;
    switch (w_.stop.when) {
      case StopWhen::AllCollected:
        done = all;
        break;
      case StopWhen::AllClustersFound:
        done = r_.arrival_order.size() == r_.clusters.size();
        break;
      case StopWhen::MaxTime:
        done = all && destructive_;
        break;  // nothing left to find
    }
    if (done) return stop(Status::Completed);
    if (s_.t >= w_.stop.max_time) return stop(Status::MaxTime);
    // Last: a trial that met its stop rule on this check reports that, not the log limit.
    if (opt_.full_logs && check_logs()) return stop(Status::LogLimit);
    return false;
  }

  // Hands full chunks of the logs to the sink, if any, and says whether the logs have
  // reached their row limit (counting the rows already handed over).
  bool check_logs() {
    if (auto* sink = opt_.log_sink) {
      if (r_.trajectory.size() >= kLogChunk) {
        sink->trajectory(r_.trajectory, r_.vehicle_log);
        sent_trajectory_ += r_.trajectory.size();
        r_.trajectory.clear();
        r_.vehicle_log.clear();
      }
      if (r_.events.size() >= kLogChunk) {
        sink->events(r_.events);
        sent_events_ += r_.events.size();
        r_.events.clear();
      }
      if (r_.flights_log.size() >= kLogChunk) {
        sink->flights(r_.flights_log);
        r_.flights_log.clear();
      }
    }
    log_full_ = log_full_ || sent_trajectory_ + r_.trajectory.size() >= opt_.max_log_rows ||
                sent_events_ + r_.events.size() >= opt_.max_log_rows;
    return log_full_;
  }

  bool stop(Status s) {
    r_.status = s;
    stopped_ = true;
    return true;
  }

  // Mode A: one flight of the policy, cut by a detection.
  void forage() {
    if (r_.flights >= w_.stop.max_flights) {
      stop(Status::MaxFlights);
      return;
    }
    const FlightPlan plan = opt_.policy ? outside_flight() : policy_.next_flight(s_.p, rng_);
    FlightRecord rec{r_.flights, s_.t, s_.p, plan.length, 0.0, LegEnd::Completed};
    ++r_.flights;
    const double t0 = s_.t;
    MoveResult m =
        agent_->forage(s_, plan.direction, plan.length, field_, sense_, w_.stop.max_time, traj_);
    rec.duration = s_.t - t0;
    rec.commanded = m.believed;
    rec.ground = m.displacement;
    r_.drift_sum += m.displacement - m.believed;
    r_.drift_time += rec.duration;
    rec.executed_length = m.executed;
    r_.executed_total += m.executed;
    if (std::isfinite(plan.length) && plan.length > 0) {
      r_.commanded_log.add(plan.length * inv_min_flight_);
      ++r_.finite_flights;
    }
    rec.end = m.end;
    // (A vehicle keeping clearance: every direction is checked; its test ignores k.)
    policy_.set_at_obstacle(m.end == LegEnd::Obstacle   ? m.obstacle
                            : agent_->keeps_clearance() ? 0
                                                        : -1);
    if (opt_.full_logs) r_.flights_log.push_back(rec);
    if (m.end == LegEnd::Failed) {
      fail();
      return;
    }
    if (m.end == LegEnd::Detection) {
      policy_.interrupted(s_.p);
      event(EventKind::Detect, m.hit.id);
      sight(m.hit.id);
      collect_from(m.hit.id);
    }
  }

  // A flight from TrialOptions::policy, checked: a bad one would silently bend the model.
  FlightPlan outside_flight() {
    const FlightPlan f = opt_.policy(s_.p, rng_);
    const double n = f.direction.norm();
    if (!f.direction.allFinite() || !(std::abs(n - 1.0) <= 1e-9))
      throw std::invalid_argument(fmt::format(
          "policy: flight {}: the direction must be a unit vector, got |d| = {}", r_.flights, n));
    if (w_.dimensions == 2 && f.direction.z() != 0.0)
      throw std::invalid_argument(
          fmt::format("policy: flight {}: a 2D world needs z = 0 in the direction, got {}",
                      r_.flights, f.direction.z()));
    if (!(f.length > 0))
      throw std::invalid_argument(fmt::format(
          "policy: flight {}: the length must be > 0 (or inf), got {}", r_.flights, f.length));
    return f;
  }

  // Goes to reward id until it is within `radius` of it. False if the time ran out or the
  // vehicle failed (finished() or the status then says which).
  bool approach(RewardId id, double radius) {
    // Mode B picks only visible rewards, and a detection is where one becomes visible:
    // the line is free. Were it not, going on would pass through a wall silently.
    if (obstacles_ && !obstacles_->visible(s_.p, field_.reward(id).position))
      throw std::logic_error(fmt::format(
          "levysim bug: the approach to reward {} at t = {} s is blocked by an obstacle", id,
          s_.t));
    event(EventKind::Approach, id);
    const MoveResult m = agent_->approach(s_, field_.offset_to(s_.p, id), radius, field_, sense_,
                                          w_.stop.max_time, traj_);
    if (m.end == LegEnd::Failed) fail();
    return m.end == LegEnd::Completed;
  }

  void fail() {
    const Failure f = agent_->failure();
    r_.failure = f.message;
    stop(f.kind == FailureKind::Crashed           ? Status::Crashed
         : f.kind == FailureKind::BatteryDepleted ? Status::BatteryDepleted
                                                  : Status::LostControl);
  }

  // Mode B, entered with `target` within r_d.
  void collect_from(RewardId target) {
    event(EventKind::ModeCollect, target);
    // A flown vehicle detects on a physics step and stands at the step's end: if the line of
    // sight closed within the rest of the step (a gap between obstacles narrower than a
    // step), the reward is hidden again from here, and the search goes on.
    if (obstacles_ && w_.search.line_of_sight && agent_->keeps_clearance() &&
        !obstacles_->visible(s_.p, field_.reward(target).position)) {
      event(EventKind::ModeForage, kNone);
      return;
    }
    // Without line of sight a reward is detected through obstacles; one whose straight
    // approach is blocked is passed by (ignored until the searcher leaves its r_d ball), and
    // Mode B looks among the others in range.
    if (obstacles_ && !w_.search.line_of_sight &&
        !obstacles_->visible(s_.p, field_.reward(target).position)) {
      pass(target);
      if (!look_again(target)) {
        event(EventKind::ModeForage, kNone);
        return;
      }
    }
    if (!destructive_) {
      // Non-destructive (Viswanathan et al.): fly to the reward itself and visit it; it is
      // then blind to the searcher until the searcher is r_o away. Every visited reward
      // keeps that rule, not only the last: two rewards within r_d of each other would
      // otherwise hold the searcher in an endless back-and-forth. Then look again, as in
      // DF, among the rewards in range that are not hidden: a flight started inside
      // another reward's ball would "detect" it at once, at the wrong distance.
      for (;;) {
        if (!approach(target, 0.0)) return;  // finished() reports it
        take(target);
        if (!hidden(target)) sense_.hidden.push_back(target);
        if (finished()) return;
        if (!look_again(target)) break;
      }
      event(EventKind::ModeForage, kNone);
      return;
    }
    for (;;) {
      // Under `path` the target may have been picked up on the way already.
      if (field_.alive(target)) {
        if (!approach(target, w_.search.collect_radius)) return;  // finished() reports it
        if (field_.alive(target)) take(target);
        if (w_.search.collect == CollectRule::Arrival) {
          field_.within(s_.p, w_.search.collect_radius, seen_);
          keep_visible(seen_);
          by_id(seen_);  // collected in id order (a few at most)
          for (const auto& v : seen_) take(v.id);
        }
      }
      if (finished()) return;
      if (!look_again(target)) break;
    }
    event(EventKind::ModeForage, kNone);
  }

  // Mode B's look again: the available rewards within r_d (alive, and in NDF not hidden)
  // are sighted and one is picked uniformly into `target`. False when there are none.
  bool look_again(RewardId& target) {
    field_.within(s_.p, w_.search.detection_radius, seen_);
    if (!sense_.hidden.empty() || !sense_.passed.empty())
      std::erase_if(seen_, [&](const Sighting& v) { return hidden(v.id); });
    keep_visible(seen_);
    if (seen_.empty()) return false;
    sight_all(seen_);
    target = pick(seen_);
    return true;
  }

  // Among obstacles, only the rewards with a free straight line from here count: they are
  // the ones seen, and the line is the approach (a blocked reward is not picked).
  // Without line of sight the blocked ones were sensed all the same: they are registered
  // (sight_all), then passed by.
  void keep_visible(std::vector<Sighting>& v) {
    if (!obstacles_) return;
    if (!w_.search.line_of_sight) sight_all(v);
    std::erase_if(v, [&](const Sighting& x) {
      if (obstacles_->visible(s_.p, field_.reward(x.id).position)) return false;
      if (!w_.search.line_of_sight) pass(x.id);
      return true;
    });
  }

  // A reward sensed (line_of_sight: false) whose approach is blocked: undetectable until the
  // searcher is farther than r_d from it (Sensing::passed).
  void pass(RewardId id) {
    if (!hidden(id) && field_.alive(id)) sense_.passed.push_back(id);
  }

  // Hidden by the restart rule (NDF) or passed by.
  bool hidden(RewardId id) const {
    return std::find(sense_.hidden.begin(), sense_.hidden.end(), id) != sense_.hidden.end() ||
           std::find(sense_.passed.begin(), sense_.passed.end(), id) != sense_.passed.end();
  }

  // Collects (DF) or visits (NDF) a reward where the searcher is now.
  void take(RewardId id) { take(id, s_.t, s_.p, s_.distance); }

  // The same at a given time, position and distance travelled (a pick-up on the way).
  void take(RewardId id, double t, const Vec3& p, double distance) {
    const auto i = static_cast<std::size_t>(id);
    bool first = true;
    if (destructive_) {
      field_.remove(id);
    } else {
      first = !visited_[i];
      visited_[i] = 1;
    }
    // Among obstacles a reward hidden from every look can still be collected on the way
    // (collect: path) or on arrival once its line is free: its cluster is then found there.
    // (Without obstacles a reward within c was within r_d of a look, and sighted there.)
    if (obstacles_) sight(id, t, p, distance);
    ++r_.visits;
    event(destructive_ ? EventKind::Collect : EventKind::Visit, id, t, p);
    if (!first) return;
    ++r_.rewards_collected;
    if (opt_.full_logs) r_.first_collected[i] = t;
    if (opt_.collection_times) r_.collection_times.push_back(t);
    const int c = field_.reward(id).cluster;
    if (c < 0) return;
    auto& cs = r_.clusters[static_cast<std::size_t>(c)];
    if (cs.collected == 0) {
      cs.first_collection_time = t;
      cs.first_collection_distance = distance;
    }
    if (++cs.collected == cs.count) {
      cs.depleted_time = t;
      event(EventKind::ClusterDepleted, id, t, p);
    }
  }

  static void by_id(std::vector<Sighting>& v) {
    std::sort(v.begin(), v.end(), [](const Sighting& a, const Sighting& b) { return a.id < b.id; });
  }

  // A uniform pick among the sighted rewards, by rank of id: the same reward whatever the
  // grid layout or list order (nth_element, not a full sort).
  RewardId pick(std::vector<Sighting>& v) {
    const auto k = static_cast<std::ptrdiff_t>(rng_.below(v.size()));
    std::nth_element(v.begin(), v.begin() + k, v.end(),
                     [](const Sighting& a, const Sighting& b) { return a.id < b.id; });
    return v[static_cast<std::size_t>(k)].id;
  }

  // sight() for each, in id order, but only the rewards of clusters not yet found can
  // change anything: just those are sorted (usually none).
  void sight_all(const std::vector<Sighting>& v) {
    if (static_cast<std::size_t>(found_clusters_) == r_.clusters.size()) return;
    fresh_.clear();
    for (const auto& s : v) {
      const int c = field_.reward(s.id).cluster;
      if (c >= 0 && std::isnan(r_.clusters[static_cast<std::size_t>(c)].first_detection_time))
        fresh_.push_back(s.id);
    }
    std::sort(fresh_.begin(), fresh_.end());
    for (RewardId id : fresh_) sight(id);
  }

  // A reward is within r_d: the first of its cluster marks the cluster's arrival.
  void sight(RewardId id) { sight(id, s_.t, s_.p, s_.distance); }
  void sight(RewardId id, double t, const Vec3& p, double distance) {
    const int c = field_.reward(id).cluster;
    if (c < 0) return;
    auto& cs = r_.clusters[static_cast<std::size_t>(c)];
    if (!std::isnan(cs.first_detection_time)) return;
    cs.first_detection_time = t;
    cs.first_detection_distance = distance;
    ++found_clusters_;
    r_.arrival_order.push_back(c);
    event(EventKind::ClusterFound, id, t, p);
  }

  void event(EventKind k, RewardId id) { event(k, id, s_.t, s_.p); }
  void event(EventKind k, RewardId id, double t, const Vec3& p) {
    if (!opt_.full_logs) return;
    const int c = id == kNone ? -1 : field_.reward(id).cluster;
    r_.events.push_back({t, k, id, c, p});
  }

  const World& w_;
  TrialOptions opt_;
  std::unique_ptr<ObstacleQuery> obstacles_;  // null without obstacles
  RewardField field_;
  SearchPolicy policy_;
  std::unique_ptr<Agent> agent_;
  int found_clusters_ = 0;
  std::vector<RewardId> fresh_;  // sight_all's scratch
  Rng rng_;
  bool destructive_;
  AgentState s_;
  Sensing sense_;
  TrialResult r_;
  std::vector<TrajectoryPoint>* traj_ = nullptr;
  std::vector<Sighting> seen_;
  std::vector<std::uint8_t> visited_;
  bool stopped_ = false;
  bool log_full_ = false;
  std::size_t sent_trajectory_ = 0, sent_events_ = 0;
  double inv_min_flight_ = 1.0 / w_.search.min_flight;
};

}  // namespace

TrialResult run_trial(const World& world, std::uint64_t seed, const TrialOptions& options) {
  return Trial(world, seed, options).run();
}

}  // namespace levysim
