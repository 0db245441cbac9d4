#include "levysim/core/trial.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "levysim/core/agent.hpp"
#include "levysim/core/agent_kinematic.hpp"
#include "levysim/core/search.hpp"
#include "lockstep.hpp"

namespace levysim {

namespace {

// One trial, of a single searcher or a team sharing the reward field. Each member runs
// the same state machine: a move (a Mode A flight, or a Mode B approach) is computed in
// place from its committed state, then left pending; the trial commits the pending move
// that ends first (ties by member index) and runs what follows it (a detection, an
// arrival, the next flight). Members interact only through the field, and a collection can
// only remove rewards, so exactly two kinds of pending move can be wrong: a flight whose
// detection was collected meanwhile (flown again from its start, same plan, when it comes
// up) and an approach whose target was (cut at the moment of the collection, where the
// member looks again). A single searcher commits each move at once: its run is the same
// sequence of operations as it always was.
//
// A team of flown vehicles (a Fleet: one physical world, where they can touch) cannot
// compute a move ahead: each member runs the single searcher's sequence, committing each
// move at once, on a stack of its own (detail::Lockstep), and every physics step of every
// member hands over between its forces and its new state. The world steps once all have;
// then each member in index order reads its state and runs what follows, up to its next
// step. Events at one step are thus ordered by member index, as in the event-driven team.
class Trial {
 public:
  Trial(const World& w, std::uint64_t seed, const TrialOptions& opt)
      : w_(w),
        opt_(opt),
        obstacles_(make_obstacle_query(w)),
        field_(w, place_rewards(w, seed)),
        destructive_(w.search.foraging == Foraging::Destructive),
        team_(w.team.size > 1 || opt.team_engine) {
    if (w.team.size > 1) fleet_ = make_fleet(w, [this] { return lockstep_.sync(); });
    flown_ = fleet_ != nullptr;
    lazy_ = team_ && !flown_;
    r_.seed = seed;
    if (opt.policy) r_.custom_policy = opt.policy_name.empty() ? "custom" : opt.policy_name;
    r_.rewards_total = static_cast<std::int64_t>(field_.size());
    r_.clusters.resize(w.rewards.clusters.size());
    for (std::size_t k = 0; k < w.rewards.clusters.size(); ++k)
      r_.clusters[k].count = w.rewards.clusters[k].count;
    if (!destructive_) visited_.assign(field_.size(), 0);
    if (opt.full_logs) r_.first_collected.assign(field_.size(), kNaN);
    std::optional<Rng> spread;
    if (w.team.spread > 0) spread.emplace(seed, Stream::Team);
    for (int k = 0; k < w.team.size; ++k) {
      Vec3 start = w.start;
      if (!w.team.starts.empty()) start = w.team.starts[static_cast<std::size_t>(k)];
      if (spread) {
        // validate() refused a spread whose draws are almost never kept.
        std::optional<Vec3> p;
        for (int tries = 0; !(p = draw_spread_start(w, obstacles_.get(), *spread)); ++tries)
          if (tries > 10'000'000)
            throw std::runtime_error("team.spread: no start found in 10 million draws");
        start = *p;
        // Vehicles of a team start apart (validate() checked that such draws are found).
        for (int tries = 0; flown_ && too_close(w, start, k); ++tries) {
          if (tries > 10'000'000)
            throw std::runtime_error("team.spread: no start found in 10 million draws");
          if (const auto q = draw_spread_start(w, obstacles_.get(), *spread)) start = *q;
        }
      }
      members_.push_back(std::make_unique<Member>(*this, k, seed, start));
    }
    r_.team.resize(members_.size());
    ends_.assign(members_.size(), kInf);
  }

  TrialResult run() {
    const auto t0 = std::chrono::steady_clock::now();
    if (flown_) {
      for (auto& a : members_) lockstep_.add([this, m = a.get()] { fly_member(*m); });
      lockstep_.run([this] { fleet_->step(); });
      if (!stopped_) throw std::logic_error("levysim bug: a flown team ended without a stop");
    } else {
      run_events();
    }
    // The others stop where they are at that moment.
    const double end = members_[static_cast<std::size_t>(r_.stopped_by)]->s.t;
    for (auto& a : members_) {
      if (a->next == Next::None) continue;
      // (Only a team has moves pending here: a single searcher stops between moves.)
      if (lazy_) redo(*a, end);
      commit_rows(*a);
      if (a->next == Next::Flight) record_flight(*a);
      a->next = Next::None;
    }
    for (auto& a : members_) event(*a, EventKind::End, kNone);

    r_.time = end;
    for (std::size_t k = 0; k < members_.size(); ++k) {
      const Member& a = *members_[k];
      r_.distance += a.s.distance;
      r_.team[k].start = a.start;
      r_.team[k].distance = a.s.distance;
      if (a.failed) {
        r_.team[k].failed = a.failed;
        r_.team[k].failure = a.failure;
      }
    }
    r_.efficiency = r_.distance > 0 ? static_cast<double>(r_.visits) / r_.distance : 0.0;
    if (opt_.full_logs) {
      r_.rewards.reserve(field_.size());
      for (std::size_t i = 0; i < field_.size(); ++i)
        r_.rewards.push_back(field_.reward(static_cast<RewardId>(i)));
    }
    r_.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (const auto v = members_[0]->agent->vehicle_metrics()) {
      r_.quadrotor = true;
      r_.vehicle = *v;
      if (members_.size() > 1) r_.vehicle = team_metrics();
    }
    return std::move(r_);
  }

 private:
  enum class Next { None, Flight, Approach };  // a member's pending move
  enum class After { Visit, Collect };         // what follows its approach (NDF, DF)
  struct Member;

  // A single searcher, or a team of independent agents: event by event, the earliest
  // pending move first.
  void run_events() {
    for (auto& a : members_) {
      a->agent->begin(a->s, log(*a));
      commit_rows(*a);
    }
    // Rewards already within r_d at the entry: Mode B from the start.
    for (auto& a : members_)
      if (!stopped_) look_at_start(*a);
    while (!stopped_) {
      Member& a = earliest();
      // A pick-up on the way (collect: path) by a move computed ahead: taken now, unless
      // another member took that reward first. A stop rule it meets is noticed at the next
      // member's decision, as a single searcher notices it when its move ends.
      if (a.next_pickup < a.pickups.size()) {
        take_pickup(a);
        pending(a);
        continue;
      }
      // A detection another member collected meanwhile: the flight goes on past it.
      if (lazy_ && a.next == Next::Flight && a.m.end == LegEnd::Detection &&
          !field_.alive(a.m.hit.id)) {
        redo(a, w_.stop.max_time);
        continue;
      }
      end_move(a);
    }
  }

  // Member a's pending move has ended: its rows go to the logs, and what follows it runs.
  void end_move(Member& a) {
    commit_rows(a);
    const Next n = a.next;
    a.next = Next::None;
    pending(a);
    if (n == Next::Flight)
      after_flight(a);
    else
      after_approach(a);
  }

  // A flown member's whole run, on its own stack (run()'s lockstep): the single searcher's
  // sequence, each move committed as it ends.
  void fly_member(Member& a) {
    a.agent->begin(a.s, log(a));
    commit_rows(a);
    if (!stopped_) look_at_start(a);
    while (a.next != Next::None) end_move(a);
    commit_rows(a);
  }

  // A spread start of a flown team closer to an earlier member's than two vehicle
  // diameters (4 collision radii): the vehicles would start touching, or nearly.
  bool too_close(const World& w, const Vec3& p, int k) const {
    const double min = 4 * w.agent.vehicle.collision_radius;
    for (int j = 0; j < k; ++j)
      if ((members_[static_cast<std::size_t>(j)]->start - p).norm() < min) return true;
    return false;
  }

  // A team of vehicles' totals: sums of energy and steps, the worst of the maxima, the
  // means weighted by each member's steps, the lowest remaining charge and voltage.
  QuadrotorMetrics team_metrics() const {
    QuadrotorMetrics t;
    double track = 0, nav = 0, att = 0;
    t.remaining_charge = 1;
    t.battery_voltage = kInf;
    for (const auto& a : members_) {
      const QuadrotorMetrics m = *a->agent->vehicle_metrics();
      const auto n = static_cast<double>(m.physics_steps);
      t.energy += m.energy;
      t.physics_steps += m.physics_steps;
      track += m.mean_tracking_error * n;
      nav += m.mean_navigation_error * n;
      att += m.mean_attitude_error * n;
      t.max_tracking_error = std::max(t.max_tracking_error, m.max_tracking_error);
      t.max_tilt = std::max(t.max_tilt, m.max_tilt);
      t.max_attitude_error = std::max(t.max_attitude_error, m.max_attitude_error);
      t.attitude_estimated = m.attitude_estimated;
      t.battery = m.battery;
      t.electrical_energy += m.electrical_energy;
      t.remaining_charge = std::min(t.remaining_charge, m.remaining_charge);
      t.battery_voltage = std::min(t.battery_voltage, m.battery_voltage);
    }
    const double n = std::max<double>(1, static_cast<double>(t.physics_steps));
    t.mean_tracking_error = track / n;
    t.mean_navigation_error = nav / n;
    t.mean_attitude_error = att / n;
    if (!t.battery) t.battery_voltage = 0;
    return t;
  }

  struct Member {
    Member(Trial& t, int k, std::uint64_t trial_seed, const Vec3& at)
        : index(k), start(at), rng(member_seed(trial_seed, k), Stream::Search) {
      const World& tw = t.w_;
      if (&tw.member_search(k) != &tw.search) {
        own = std::make_unique<World>(tw);
        own->search = tw.member_search(k);
        own->team = TeamDef{};
      }
      w = own ? own.get() : &tw;
      if (t.flown_) {
        agent = t.fleet_->member(*w, member_seed(trial_seed, k), k, at);
        agent->set_abort([&t, this] { return t.stopped_ || cut; });
      } else {
        agent = make_agent(*w, member_seed(trial_seed, k));
      }
      if (t.lazy_) kinematic = dynamic_cast<KinematicAgent*>(agent.get());
      // A team's lawnmowers share the pattern's lanes: the k-th of them sweeps part k.
      int part = 0, parts = 0;
      for (int j = 0; j < tw.team.size; ++j) {
        if (tw.member_search(j).policy != Policy::Lawnmower) continue;
        if (j < k) ++part;
        ++parts;
      }
      policy = std::make_unique<SearchPolicy>(*w, at, part, parts);
      s.p = at;
      if (t.obstacles_) {
        agent->set_obstacles(t.obstacles_.get());
        policy->set_blocked([g = agent.get()](int j, const Vec3& p, const Vec3& d) {
          return g->blocked_at_once(j, p, d);
        });
        if (agent->keeps_clearance()) policy->set_at_obstacle(0);
      }
      if (t.opt_.full_logs) agent->set_vehicle_log(t.team_ ? &vrows : &t.r_.vehicle_log);
      agent->set_cancel(t.opt_.cancel);
      if (t.opt_.full_logs) agent->set_log_check([&t] { return t.check_logs(); });
      sense.radius = w->search.detection_radius;
      sense.restart_distance = w->search.restart_distance;
      // A reward is passed by where the searcher detected it, on its r_d ball: the ball it
      // must leave is a nanometre wider, or a rounding hair would release it there at once.
      sense.pass_distance = w->search.detection_radius + 1e-9 * (1 + w->search.detection_radius);
      inv_min_flight = 1.0 / w->search.min_flight;
      if (t.destructive_ && w->search.collect == CollectRule::Path)
        agent->set_pickup(w->search.collect_radius, [&t, this](const Pickup& p) {
          // An approach's own target is collected on arrival (after_approach), where its
          // path enters that ball: not as a pick-up, which can come an ulp before it.
          if (next == Next::Approach && p.id == target) return;
          // A team computes a move ahead: its pick-ups are events of their own, taken in
          // time order with the others' (the field is not touched until then).
          if (t.lazy_) {
            pickups.push_back(p);
            return;
          }
          // A flown team's events of one step come in member order: a pick-up is taken at
          // the end of its step, where the member is then (at most a step's travel past
          // where its path entered the ball), so that none comes before an earlier
          // member's event of the same step.
          if (t.flown_) {
            if (!t.stopped_) t.take_on_the_way(*this, {p.id, s.t, s.p, s.distance});
            return;
          }
          t.take_on_the_way(*this, p);
        });
    }

    int index;
    Vec3 start;
    std::unique_ptr<World> own;  // with this member's own search keys, when it has them
    const World* w = nullptr;
    std::unique_ptr<Agent> agent;
    KinematicAgent* kinematic = nullptr;  // in a team: rewound to fly a move again
    std::unique_ptr<SearchPolicy> policy;
    Rng rng;
    AgentState s;
    Sensing sense;
    double inv_min_flight = 1;

    // The pending move.
    Next next = Next::None;
    After after = After::Collect;
    FlightPlan plan{};
    FlightRecord rec{};
    RewardId target = kNone;
    double radius = 0;
    MoveResult m;
    bool cut = false;  // the approach was cut where another member collected its target
    // In a team: the state before the pending move, and the rows it logged.
    AgentState s0;
    Sensing sense0;
    std::optional<KinematicAgent::Rewind> agent0;
    std::vector<TrajectoryPoint> rows;
    // In a team: the pending move's pick-ups on the way (collect: path), in the order met,
    // and the next one to take.
    std::vector<Pickup> pickups;
    std::size_t next_pickup = 0;
    std::vector<VehicleSample> vrows;  // a flown member's samples, one per row
    // A flown member that failed itself, or was hit by one that did.
    std::optional<Status> failed;
    std::string failure;
  };

  // Where a member's moves log their rows: the trial's log for a single searcher, the
  // member's own until the move is committed in a team; null without logs.
  std::vector<TrajectoryPoint>* log(Member& a) {
    if (!opt_.full_logs) return nullptr;
    return team_ ? &a.rows : &r_.trajectory;
  }

  void commit_rows(Member& a) {
    if (!team_ || a.rows.empty()) return;
    for (auto& row : a.rows) row.agent = a.index;
    r_.trajectory.insert(r_.trajectory.end(), a.rows.begin(), a.rows.end());
    a.rows.clear();
    r_.vehicle_log.insert(r_.vehicle_log.end(), a.vrows.begin(), a.vrows.end());
    a.vrows.clear();
  }

  // The member whose pending move ends first (ties: the lowest index). The end times sit
  // in one array (+inf: nothing pending), so the scan reads a cache line or two.
  Member& earliest() {
    std::size_t best = 0;
    for (std::size_t k = 1; k < ends_.size(); ++k)
      if (ends_[k] < ends_[best]) best = k;
    if (members_[best]->next == Next::None)
      throw std::logic_error("levysim bug: no member has a pending move");
    return *members_[best];
  }

  // Records when member a's pending move ends (after it is set, flown again or taken).
  // Records when member a's next event comes: its pending move's next pick-up on the way,
  // or the end of that move.
  void pending(Member& a) {
    double t = a.next == Next::None ? kInf : a.s.t;
    if (a.next_pickup < a.pickups.size()) t = std::min(t, a.pickups[a.next_pickup].t);
    ends_[idx(a)] = t;
  }

  // Takes member a's next pending pick-up, unless another member took that reward first.
  void take_pickup(Member& a) {
    const Pickup p = a.pickups[a.next_pickup++];
    if (field_.alive(p.id)) take_on_the_way(a, p);
  }

  // A pick-up on the way (collect: path), inside a move: a stop rule met here is noticed
  // when a move ends (the move cannot be cut here, its later pick-ups being made already).
  void take_on_the_way(Member& a, const Pickup& p) {
    in_pickup_ = true;
    take(a, p.id, p.t, p.p, p.distance);
    in_pickup_ = false;
  }

  // Keeps what a member's next move changes, so that it can be flown again (a team only).
  void save(Member& a) {
    if (!lazy_) return;
    a.s0 = a.s;
    a.sense0 = a.sense;
    if (a.kinematic) a.agent0 = a.kinematic->rewind_point();
    a.rows.clear();
  }

  // Flies a member's pending move again from its start against the field as it is now,
  // ending by time t_limit at the latest.
  void redo(Member& a, double t_limit) {
    a.s = a.s0;
    a.sense = a.sense0;
    if (a.kinematic && a.agent0) a.kinematic->rewind(*a.agent0);
    a.rows.clear();
    fly(a, t_limit);
  }

  // Flies member a's move (a.next: the flight a.plan, or the approach to a.target) from
  // where it stands, ending by time t_limit at the latest, and leaves it pending.
  void fly(Member& a, double t_limit) {
    a.pickups.clear();
    a.next_pickup = 0;
    if (a.next == Next::Flight)
      a.m = a.agent->forage(a.s, a.plan.direction, a.plan.length, field_, a.sense, t_limit, log(a));
    else
      a.m = a.agent->approach(a.s, field_.offset_to(a.s.p, a.target), a.radius, field_, a.sense,
                              t_limit, log(a));
    pending(a);
  }

  void look_at_start(Member& a) {
    field_.within(a.s.p, a.w->search.detection_radius, seen_);
    keep_visible(a, seen_);
    if (!seen_.empty()) {
      sight_all(a, seen_);
      enter_collect(a, pick(a, seen_));
      return;
    }
    next_flight(a);
  }

  // True when the trial must end; sets the status.
  bool finished(Member& a) {
    if (stopped_) return true;
    if (opt_.cancel && opt_.cancel->load(std::memory_order_relaxed))
      return stop(a, Status::Interrupted);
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
    if (done) return stop(a, Status::Completed);
    if (a.s.t >= w_.stop.max_time) return stop(a, Status::MaxTime);
    // Last: a trial that met its stop rule on this check reports that, not the log limit.
    if (opt_.full_logs && check_logs()) return stop(a, Status::LogLimit);
    return false;
  }

  // Hands full chunks of the logs to the sink, if any, and says whether the logs have
  // reached their row limit (counting the rows already handed over, and in a team the
  // rows of moves not yet committed).
  bool check_logs() {
    // A flown member's rows are final as they are logged (a flown move is never flown
    // again): into the logs now, so that memory stays bounded within a long move.
    if (flown_)
      for (auto& m : members_) commit_rows(*m);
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
    std::size_t pending = 0;
    if (lazy_)
      for (const auto& a : members_) pending += a->rows.size();
    log_full_ = log_full_ ||
                sent_trajectory_ + r_.trajectory.size() + pending >= opt_.max_log_rows ||
                sent_events_ + r_.events.size() >= opt_.max_log_rows;
    return log_full_;
  }

  bool stop(Member& a, Status s) {
    if (stopped_) return true;     // the first stop holds (a flown team's members go on to it)
    if (flown_) lockstep_.halt();  // no more physics steps: the others stop where they are
    r_.status = s;
    r_.stopped_by = a.index;
    stopped_ = true;
    return true;
  }

  // Back to Mode A: the next flight, unless the trial ends here.
  void next_flight(Member& a) {
    if (finished(a)) return;
    if (r_.team[idx(a)].flights >= w_.stop.max_flights) {
      stop(a, Status::MaxFlights);
      return;
    }
    a.plan = opt_.policy ? outside_flight(a) : a.policy->next_flight(a.s.p, a.rng);
    a.rec =
        FlightRecord{r_.team[idx(a)].flights, a.s.t, a.s.p, a.plan.length, 0.0, LegEnd::Completed};
    a.rec.agent = a.index;
    ++r_.team[idx(a)].flights;
    ++r_.flights;
    save(a);
    a.next = Next::Flight;
    fly(a, w_.stop.max_time);
  }

  static std::size_t idx(const Member& a) { return static_cast<std::size_t>(a.index); }

  // A flight's record and its share of the totals.
  void record_flight(Member& a) {
    FlightRecord& rec = a.rec;
    const MoveResult& m = a.m;
    rec.duration = a.s.t - rec.t_start;
    rec.commanded = m.believed;
    rec.ground = m.displacement;
    r_.drift_sum += m.displacement - m.believed;
    r_.drift_time += rec.duration;
    rec.executed_length = m.executed;
    r_.executed_total += m.executed;
    if (std::isfinite(a.plan.length) && a.plan.length > 0) {
      r_.commanded_log.add(a.plan.length * a.inv_min_flight);
      ++r_.finite_flights;
    }
    // A vehicle that another one's touch crashed: its move was stopped there, and failed.
    rec.end = a.failed && m.end == LegEnd::Stopped ? LegEnd::Failed : m.end;
    if (opt_.full_logs) r_.flights_log.push_back(rec);
  }

  // Mode A: a flight, cut by a detection, has ended.
  void after_flight(Member& a) {
    const MoveResult& m = a.m;
    // (A vehicle keeping clearance: every direction is checked; its test ignores k.)
    a.policy->set_at_obstacle(m.end == LegEnd::Obstacle    ? m.obstacle
                              : a.agent->keeps_clearance() ? 0
                                                           : -1);
    record_flight(a);
    if (m.end == LegEnd::Failed) {
      fail(a);
      return;
    }
    if (m.end == LegEnd::Detection) {
      a.policy->interrupted(a.s.p);
      event(a, EventKind::Detect, m.hit.id);
      sight(a, m.hit.id);
      enter_collect(a, m.hit.id);
      return;
    }
    next_flight(a);
  }

  // A flight from TrialOptions::policy, checked: a bad one would silently bend the model.
  FlightPlan outside_flight(Member& a) {
    const FlightPlan f = opt_.policy(a.s.p, a.rng);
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

  // Mode B: sets out for reward id until within `radius` of it; after_approach follows.
  void approach(Member& a, RewardId id, double radius, After after) {
    if (stopped_) return;  // a look (or a collection's sighting) met the stop rule
    // Mode B picks only visible rewards, and a detection is where one becomes visible:
    // the line is free. Were it not, going on would pass through a wall silently.
    if (obstacles_ && !obstacles_->visible(a.s.p, field_.reward(id).position))
      throw std::logic_error(fmt::format(
          "levysim bug: the approach to reward {} at t = {} s is blocked by an obstacle", id,
          a.s.t));
    event(a, EventKind::Approach, id);
    a.target = id;
    a.radius = radius;
    a.after = after;
    a.cut = false;
    save(a);
    a.next = Next::Approach;
    fly(a, w_.stop.max_time);
  }

  void fail(Member& a) {
    const Failure f = a.agent->failure();
    const Status s = f.kind == FailureKind::Crashed           ? Status::Crashed
                     : f.kind == FailureKind::BatteryDepleted ? Status::BatteryDepleted
                                                              : Status::LostControl;
    if (!stopped_)
      r_.failure = team_ ? fmt::format("member {}: {}", a.index, f.message) : f.message;
    if (team_) {
      a.failed = s;
      a.failure = f.message;
    }
    // Vehicles that touch all crash, at the same step.
    for (const auto& h : f.touched) {
      if (h.member < 0 || static_cast<std::size_t>(h.member) >= members_.size()) continue;
      Member& b = *members_[static_cast<std::size_t>(h.member)];
      if (!b.failed) {
        b.failed = Status::Crashed;
        b.failure = fmt::format("crashed: hit member {} at {:.2f} m/s", a.index, h.speed);
      }
    }
    stop(a, s);
  }

  // Mode B, entered with `target` within r_d.
  void enter_collect(Member& a, RewardId target) {
    if (stopped_) return;  // the detection met the stop rule
    event(a, EventKind::ModeCollect, target);
    // A flown vehicle detects on a physics step and stands at the step's end: if the line of
    // sight closed within the rest of the step (a gap between obstacles narrower than a
    // step), the reward is hidden again from here, and the search goes on.
    if (obstacles_ && a.w->search.line_of_sight && a.agent->keeps_clearance() &&
        !obstacles_->visible(a.s.p, field_.reward(target).position)) {
      back_to_forage(a);
      return;
    }
    // Without line of sight a reward is detected through obstacles; one whose straight
    // approach is blocked is passed by (ignored until the searcher leaves its r_d ball), and
    // Mode B looks among the others in range.
    if (obstacles_ && !a.w->search.line_of_sight &&
        !obstacles_->visible(a.s.p, field_.reward(target).position)) {
      pass(a, target);
      if (!look_again(a, target)) {
        back_to_forage(a);
        return;
      }
    }
    go_to(a, target);
  }

  // Mode B's loop, from its top: to the target (NDF: the reward itself; DF: within the
  // collect radius, unless `path` picked it up on the way already).
  void go_to(Member& a, RewardId target) {
    if (!destructive_) {
      approach(a, target, 0.0, After::Visit);
      return;
    }
    if (field_.alive(target)) {
      approach(a, target, a.w->search.collect_radius, After::Collect);
      return;
    }
    look_on(a, target);
  }

  void after_approach(Member& a) {
    const MoveResult& m = a.m;
    const RewardId target = a.target;
    if (m.end == LegEnd::Failed) {
      fail(a);
      return;
    }
    if (!destructive_) {
      // Non-destructive (Viswanathan et al.): fly to the reward itself and visit it; it is
      // then blind to the searcher until the searcher is r_o away. Every visited reward
      // keeps that rule, not only the last: two rewards within r_d of each other would
      // otherwise hold the searcher in an endless back-and-forth. Then look again, as in
      // DF, among the rewards in range that are not hidden: a flight started inside
      // another reward's ball would "detect" it at once, at the wrong distance.
      if (m.end != LegEnd::Completed) {
        next_flight(a);  // finished() reports it
        return;
      }
      take(a, target);
      if (!hidden(a, target)) a.sense.hidden.push_back(target);
      look_on(a, target);
      return;
    }
    if (a.cut) {
      // Another member collected the target on the way: look again from here.
      a.cut = false;
      look_on(a, target);
      return;
    }
    if (m.end != LegEnd::Completed) {
      next_flight(a);  // finished() reports it
      return;
    }
    if (field_.alive(target)) take(a, target);
    if (a.w->search.collect == CollectRule::Arrival) {
      field_.within(a.s.p, a.w->search.collect_radius, seen_);
      keep_visible(a, seen_);
      by_id(seen_);  // collected in id order (a few at most)
      for (const auto& v : seen_) take(a, v.id);
    }
    look_on(a, target);
  }

  // The end of Mode B's loop: unless the trial ends, look again, and go on or leave.
  void look_on(Member& a, RewardId target) {
    if (finished(a)) return;
    if (!look_again(a, target)) {
      back_to_forage(a);
      return;
    }
    go_to(a, target);
  }

  void back_to_forage(Member& a) {
    event(a, EventKind::ModeForage, kNone);
    next_flight(a);
  }

  // Mode B's look again: the available rewards within r_d (alive, and in NDF not hidden)
  // are sighted and one is picked uniformly into `target`. False when there are none.
  bool look_again(Member& a, RewardId& target) {
    field_.within(a.s.p, a.w->search.detection_radius, seen_);
    if (!a.sense.hidden.empty() || !a.sense.passed.empty())
      std::erase_if(seen_, [&](const Sighting& v) { return hidden(a, v.id); });
    keep_visible(a, seen_);
    if (seen_.empty()) return false;
    sight_all(a, seen_);
    target = pick(a, seen_);
    return true;
  }

  // Among obstacles, only the rewards with a free straight line from here count: they are
  // the ones seen, and the line is the approach (a blocked reward is not picked).
  // Without line of sight the blocked ones were sensed all the same: they are registered
  // (sight_all), then passed by.
  void keep_visible(Member& a, std::vector<Sighting>& v) {
    if (!obstacles_) return;
    if (!a.w->search.line_of_sight) sight_all(a, v);
    std::erase_if(v, [&](const Sighting& x) {
      if (obstacles_->visible(a.s.p, field_.reward(x.id).position)) return false;
      if (!a.w->search.line_of_sight) pass(a, x.id);
      return true;
    });
  }

  // A reward sensed (line_of_sight: false) whose approach is blocked: undetectable until the
  // searcher is farther than r_d from it (Sensing::passed).
  void pass(Member& a, RewardId id) {
    if (!hidden(a, id) && field_.alive(id)) a.sense.passed.push_back(id);
  }

  // Hidden by the restart rule (NDF) or passed by.
  static bool hidden(const Member& a, RewardId id) {
    const auto& h = a.sense.hidden;
    const auto& p = a.sense.passed;
    return std::find(h.begin(), h.end(), id) != h.end() ||
           std::find(p.begin(), p.end(), id) != p.end();
  }

  // Collects (DF) or visits (NDF) a reward where the member is now.
  void take(Member& a, RewardId id) { take(a, id, a.s.t, a.s.p, a.s.distance); }

  // The same at a given time, position and distance travelled (a pick-up on the way).
  void take(Member& a, RewardId id, double t, const Vec3& p, double distance) {
    const auto i = static_cast<std::size_t>(id);
    bool first = true;
    if (destructive_) {
      field_.remove(id);
      // A member on its way to this reward stops now and looks again there.
      if (lazy_)
        for (auto& b : members_)
          if (b.get() != &a && b->next == Next::Approach && b->target == id && b->s.t > t) {
            redo(*b, t);
            b->cut = true;
          }
      // A flown member ends its approach at its next physics step (Agent::set_abort).
      if (flown_)
        for (auto& b : members_)
          if (b.get() != &a && b->next == Next::Approach && b->target == id) b->cut = true;
    } else {
      first = !visited_[i];
      visited_[i] = 1;
    }
    // Among obstacles a reward hidden from every look can still be collected on the way
    // (collect: path) or on arrival once its line is free: its cluster is then found there.
    // (Without obstacles a reward within c was within r_d of a look, and sighted there.)
    if (obstacles_) sight(a, id, t, p, distance);
    ++r_.visits;
    ++r_.team[idx(a)].visits;
    event(a, destructive_ ? EventKind::Collect : EventKind::Visit, id, t, p);
    if (!first) return;
    ++r_.rewards_collected;
    ++r_.team[idx(a)].rewards;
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
      event(a, EventKind::ClusterDepleted, id, t, p);
    }
  }

  static void by_id(std::vector<Sighting>& v) {
    std::sort(v.begin(), v.end(), [](const Sighting& a, const Sighting& b) { return a.id < b.id; });
  }

  // A uniform pick among the sighted rewards, by rank of id: the same reward whatever the
  // grid layout or list order (nth_element, not a full sort).
  static RewardId pick(Member& a, std::vector<Sighting>& v) {
    const auto k = static_cast<std::ptrdiff_t>(a.rng.below(v.size()));
    std::nth_element(v.begin(), v.begin() + k, v.end(),
                     [](const Sighting& x, const Sighting& y) { return x.id < y.id; });
    return v[static_cast<std::size_t>(k)].id;
  }

  // sight() for each, in id order, but only the rewards of clusters not yet found can
  // change anything: just those are sorted (usually none).
  void sight_all(Member& a, const std::vector<Sighting>& v) {
    if (static_cast<std::size_t>(found_clusters_) == r_.clusters.size()) return;
    fresh_.clear();
    for (const auto& s : v) {
      const int c = field_.reward(s.id).cluster;
      if (c >= 0 && std::isnan(r_.clusters[static_cast<std::size_t>(c)].first_detection_time))
        fresh_.push_back(s.id);
    }
    std::sort(fresh_.begin(), fresh_.end());
    for (RewardId id : fresh_) sight(a, id);
  }

  // A reward is within r_d: the first of its cluster marks the cluster's arrival.
  void sight(Member& a, RewardId id) { sight(a, id, a.s.t, a.s.p, a.s.distance); }
  void sight(Member& a, RewardId id, double t, const Vec3& p, double distance) {
    const int c = field_.reward(id).cluster;
    if (c < 0) return;
    auto& cs = r_.clusters[static_cast<std::size_t>(c)];
    if (!std::isnan(cs.first_detection_time)) return;
    cs.first_detection_time = t;
    cs.first_detection_distance = distance;
    cs.first_member = a.index;
    ++found_clusters_;
    r_.arrival_order.push_back(c);
    event(a, EventKind::ClusterFound, id, t, p);
    // `all_clusters_found` is met at this moment: the trial stops here, not after the
    // member's next move.
    if (w_.stop.when == StopWhen::AllClustersFound &&
        static_cast<std::size_t>(found_clusters_) == r_.clusters.size() && !stopped_ && !in_pickup_)
      stop(a, Status::Completed);
  }

  void event(Member& a, EventKind k, RewardId id) { event(a, k, id, a.s.t, a.s.p); }
  void event(Member& a, EventKind k, RewardId id, double t, const Vec3& p) {
    if (!opt_.full_logs) return;
    const int c = id == kNone ? -1 : field_.reward(id).cluster;
    r_.events.push_back({t, k, id, c, p, a.index});
  }

  const World& w_;
  TrialOptions opt_;
  std::unique_ptr<ObstacleQuery> obstacles_;  // null without obstacles
  RewardField field_;
  bool destructive_;
  bool team_;           // more than one member
  bool flown_ = false;  // a team of vehicles in one physical world (fleet_), in lockstep
  bool lazy_ = false;   // a team of independent agents: moves computed ahead, left pending
  detail::Lockstep lockstep_;
  std::unique_ptr<Fleet> fleet_;  // before members_: their vehicles are bodies of its world
  std::vector<std::unique_ptr<Member>> members_;
  std::vector<double> ends_;  // per member, when its pending move ends (+inf: none)
  int found_clusters_ = 0;
  std::vector<RewardId> fresh_;  // sight_all's scratch
  TrialResult r_;
  std::vector<Sighting> seen_;
  std::vector<std::uint8_t> visited_;
  bool stopped_ = false;
  bool in_pickup_ = false;  // take() called from a path pick-up, inside a move
  bool log_full_ = false;
  std::size_t sent_trajectory_ = 0, sent_events_ = 0;
};

}  // namespace

TrialResult run_trial(const World& world, std::uint64_t seed, const TrialOptions& options) {
  return Trial(world, seed, options).run();
}

}  // namespace levysim
