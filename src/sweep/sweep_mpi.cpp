// The sweep across MPI ranks. Rank 0 is the scheduler and the only writer: it owns the
// list of trials still to run and sweep.db, and it runs trials on its own threads too.
// Every other rank keeps a queue of trials for its thread pool and, when the queue runs
// low, sends rank 0 its finished rows with a request for more. Only the main thread of a
// process calls MPI (MPI_THREAD_FUNNELED).

#include <mpi.h>

#include <csignal>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>

#include "levysim/io/log.hpp"
#include "levysim/io/world_io.hpp"
#include "levysim/sweep/sweep.hpp"
#include "sweep_internal.hpp"

namespace levysim {
namespace {
using namespace detail;
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

constexpr int kTagReport = 1;  // worker -> 0: [int64 want][rows]; want < 0: finished
constexpr int kTagWork = 2;    // 0 -> worker: pairs of int64 (point, trial); none: no more
constexpr std::size_t kMessageLimit = 1000;  // error text carried from a rank to rank 0

// MPI_Init_thread on construction, MPI_Finalize on destruction (also on the way out of
// an exception, so every rank leaves the job together).
struct MpiSession {
  MpiSession() {
    int provided = 0;
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
    if (provided < MPI_THREAD_FUNNELED)
      throw std::runtime_error("MPI: this MPI library cannot host threads (MPI_THREAD_FUNNELED)");
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    if (size > 1) set_log_rank(rank);  // every log line says which rank wrote it
  }
  ~MpiSession() { MPI_Finalize(); }
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  int rank = 0, size = 1;
};

// Rows travel as bytes between processes of the same build (one binary on every host).
template <class T>
void put(std::string& b, const T& v) {
  b.append(reinterpret_cast<const char*>(&v), sizeof v);
}
void put_str(std::string& b, const std::string& s) {
  put(b, static_cast<std::uint32_t>(s.size()));
  b += s;
}
struct Reader {
  const std::string& b;
  std::size_t at = 0;
  template <class T>
  T get() {
    if (at + sizeof(T) > b.size()) throw std::runtime_error("MPI: truncated message");
    T v;
    std::memcpy(&v, b.data() + at, sizeof v);
    at += sizeof v;
    return v;
  }
  std::string get_str() {
    const auto n = get<std::uint32_t>();
    if (at + n > b.size()) throw std::runtime_error("MPI: truncated message");
    std::string s = b.substr(at, n);
    at += n;
    return s;
  }
};

std::string encode_report(std::int64_t want, const std::vector<Row>& rows) {
  std::string b;
  put(b, want);
  put(b, static_cast<std::uint32_t>(rows.size()));
  for (const auto& r : rows) {
    put(b, r.point);
    put(b, r.trial);
    put(b, r.seed);
    put(b, r.wall_time);
    put_str(b, r.status);
    put_str(b, r.failure);
    put(b, static_cast<std::uint32_t>(r.metrics.size()));
    for (double m : r.metrics) put(b, m);
    put(b, static_cast<std::uint32_t>(r.clusters.size()));
    for (double m : r.clusters) put(b, m);
    put(b, static_cast<std::uint32_t>(r.curve.size()));
    for (double m : r.curve) put(b, m);
  }
  return b;
}

std::vector<Row> decode_report(const std::string& b, std::int64_t& want) {
  Reader in{b};
  want = in.get<std::int64_t>();
  std::vector<Row> rows(in.get<std::uint32_t>());
  for (auto& r : rows) {
    r.point = in.get<std::int64_t>();
    r.trial = in.get<std::int64_t>();
    r.seed = in.get<std::uint64_t>();
    r.wall_time = in.get<double>();
    r.status = in.get_str();
    r.failure = in.get_str();
    r.metrics.resize(in.get<std::uint32_t>());
    for (double& m : r.metrics) m = in.get<double>();
    r.clusters.resize(in.get<std::uint32_t>());
    for (double& m : r.clusters) m = in.get<double>();
    r.curve.resize(in.get<std::uint32_t>());
    for (double& m : r.curve) m = in.get<double>();
  }
  return rows;
}

std::string receive(int source, int tag, int* from = nullptr) {
  MPI_Status st;
  MPI_Probe(source, tag, MPI_COMM_WORLD, &st);
  int bytes = 0;
  MPI_Get_count(&st, MPI_BYTE, &bytes);
  std::string b(static_cast<std::size_t>(bytes), '\0');
  MPI_Recv(b.data(), bytes, MPI_BYTE, st.MPI_SOURCE, tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  if (from) *from = st.MPI_SOURCE;
  return b;
}

void send(const std::string& b, int dest, int tag) {
  MPI_Send(b.data(), static_cast<int>(b.size()), MPI_BYTE, dest, tag, MPI_COMM_WORLD);
}

// A rank bound to some cores (mpirun binds to a core by default) uses those; an unbound
// one shares its host's cores with the other ranks there.
int threads_per_rank() {
  if (bound_to_subset()) return default_threads();
  MPI_Comm node;
  MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, 0, MPI_INFO_NULL, &node);
  int here = 1;
  MPI_Comm_size(node, &here);
  MPI_Comm_free(&node);
  return std::max(1, default_threads() / std::max(1, here));
}

// A test hook: LEVYSIM_FAULT_KILL_RANK=r:n makes worker rank r die by SIGKILL once it
// has reported n rows, as a crashed host would.
std::int64_t kill_after(int rank) {
  const char* e = std::getenv("LEVYSIM_FAULT_KILL_RANK");
  int r = -1;
  long long n = -1;
  if (e && std::sscanf(e, "%d:%lld", &r, &n) == 2 && r == rank && r > 0) return n;
  return -1;
}

bool cancelled(const SweepOptions& o) {
  return o.cancel && o.cancel->load();
}

// Rank 0: schedules, commits and runs trials of its own.
void schedule(const SweepOptions& o, const SweepPlan& plan, Db& db,
              const std::vector<TrialId>& todo, int local_threads, int workers, int ranks,
              SweepSummary& sum) {
  std::size_t next = 0;
  // Guided self-scheduling: chunks shrink as the work runs out, so the last trials spread
  // over every rank instead of queuing behind one.
  auto chunk = [&](std::int64_t want) {
    std::vector<TrialId> c;
    if (cancelled(o) || want <= 0) return c;
    const std::size_t left = todo.size() - next;
    const std::size_t guided =
        std::max<std::size_t>(1, left / (2 * static_cast<std::size_t>(workers)));
    const std::size_t n = std::min({left, guided, static_cast<std::size_t>(want)});
    c.assign(todo.begin() + static_cast<std::ptrdiff_t>(next),
             todo.begin() + static_cast<std::ptrdiff_t>(next + n));
    next += n;
    return c;
  };
  std::int64_t written = 0;
  if (o.progress) o.progress(sum.skipped, sum.total);
  int remote = ranks - 1;
  bool local_open = true;
  const auto local = static_cast<std::size_t>(local_threads);
  TrialPool pool(plan, local_threads, o.cancel);
  for (;;) {
    bool worked = false;
    for (;;) {
      int flag = 0;
      MPI_Status st;
      MPI_Iprobe(MPI_ANY_SOURCE, kTagReport, MPI_COMM_WORLD, &flag, &st);
      if (!flag) break;
      int from = 0;
      std::int64_t want = 0;
      const auto rows = decode_report(receive(st.MPI_SOURCE, kTagReport, &from), want);
      if (want > 0) {
        // Reply first: the rank is waiting, the commit is not.
        std::string ids;
        for (const auto& id : chunk(want)) put(ids, id.point), put(ids, id.trial);
        send(ids, from, kTagWork);
      } else if (want < 0) {
        --remote;
      }
      commit(db, rows, sum, o, written);
      worked = true;
    }
    if (local_open) {
      if (cancelled(o) || next == todo.size()) {
        pool.close();
        local_open = false;
      } else if (pool.queued() < local) {
        pool.add(chunk(static_cast<std::int64_t>(2 * local - pool.queued())));
      }
    }
    // Also the idle wait: at most 2 ms before the next look at the network (ranks ask
    // for more while they still have about 10 ms of work queued).
    commit(db, pool.take(milliseconds(worked ? 0 : 2), 256, local_open ? local : 0), sum, o,
           written);
    if (remote == 0 && !local_open && pool.finished()) break;
  }
  sum.ran = written;
}

// Every other rank: asks for trials, runs them, reports rows.
void work(const SweepOptions& o, const SweepPlan& plan, int rank, int threads) {
  TrialPool pool(plan, threads, o.cancel);
  const auto n = static_cast<std::size_t>(threads);
  const std::int64_t die_after = kill_after(rank);
  std::vector<Row> outbox;
  std::int64_t sent = 0;
  double trial_time = 0;
  std::size_t trials = 0;
  bool no_more = false;
  auto last_send = Clock::now();
  auto collect = [&](std::vector<Row> rows) {
    for (auto& r : rows) {
      trial_time += r.wall_time;
      ++trials;
      outbox.push_back(std::move(r));
    }
    return !rows.empty();
  };
  for (;;) {
    // Keep about 20 ms of work queued per thread (at least two trials), and ask for more
    // at half of that, so the round trip to rank 0 hides behind running trials even when
    // trials are short.
    const double mean = trials ? trial_time / static_cast<double>(trials) : 0;
    const std::size_t per_thread =
        mean > 0 ? std::clamp<std::size_t>(static_cast<std::size_t>(0.02 / mean), 2, 4096) : 2;
    const std::size_t ahead = n * per_thread;
    const std::size_t queued = pool.queued();
    const std::int64_t want =
        !no_more && queued < (ahead + 1) / 2 ? static_cast<std::int64_t>(ahead - queued) : 0;
    collect(pool.take(milliseconds(want > 0 ? 0 : 100), 4096, no_more ? 0 : (ahead + 1) / 2));
    const bool finished = no_more && pool.finished();
    if (want > 0 || finished || outbox.size() >= 256 ||
        (!outbox.empty() && Clock::now() - last_send >= milliseconds(100))) {
      send(encode_report(finished ? -1 : want, outbox), 0, kTagReport);
      sent += static_cast<std::int64_t>(outbox.size());
      outbox.clear();
      last_send = Clock::now();
      if (die_after >= 0 && sent >= die_after) std::raise(SIGKILL);
      if (finished) break;
      if (want > 0) {
        // Wait for the reply without MPI's busy polling (a blocking receive spins, and
        // would take its core from the trial threads); keep collecting rows meanwhile.
        for (;;) {
          int flag = 0;
          MPI_Iprobe(0, kTagWork, MPI_COMM_WORLD, &flag, MPI_STATUS_IGNORE);
          if (flag) break;
          if (!collect(pool.take(milliseconds(1), 4096)))
            std::this_thread::sleep_for(milliseconds(1));
        }
        const std::string b = receive(0, kTagWork);
        Reader in{b};
        std::vector<TrialId> ids(b.size() / (2 * sizeof(std::int64_t)));
        for (auto& id : ids) id = {in.get<std::int64_t>(), in.get<std::int64_t>()};
        if (ids.empty()) {
          no_more = true;
          pool.close();
        } else {
          pool.add(ids);
        }
      }
    }
    if (!no_more && cancelled(o)) {
      no_more = true;
      pool.close();
    }
  }
}

int exit_code_of(const std::exception_ptr& e) {
  try {
    std::rethrow_exception(e);
  } catch (const WorldError&) {
    return 2;
  } catch (const std::invalid_argument&) {
    return 2;
  } catch (...) {
    return 1;
  }
}

std::string message_of(const std::exception_ptr& e) {
  try {
    std::rethrow_exception(e);
  } catch (const std::exception& x) {
    return x.what();
  } catch (...) {
    return "unknown error";
  }
}

}  // namespace

bool mpi_built() {
  return true;
}

SweepSummary run_sweep_mpi(const SweepOptions& o) {
  const auto t0 = Clock::now();
  MpiSession mpi;
  if (mpi.size == 1) {
    SweepSummary s = run_sweep(o);
    return s;
  }
  // Setup on every rank; then all agree to go on or to stop, so that no rank waits for a
  // peer that has already given up.
  std::exception_ptr failure;
  SweepPlan plan;
  std::unique_ptr<Db> db;
  SweepSummary sum;
  std::vector<TrialId> todo;
  int threads = 1;
  try {
    plan = plan_sweep(o);
    threads = o.threads > 0 ? o.threads : threads_per_rank();
    if (mpi.rank == 0) {
      db = create_sweep_db(o, plan);
      todo = open_sweep(o, plan, *db, sum);
    }
  } catch (...) {
    failure = std::current_exception();
  }
  const int code = failure ? exit_code_of(failure) : 0;
  int worst = 0;
  MPI_Allreduce(&code, &worst, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  if (worst != 0) {
    std::string text(kMessageLimit, '\0');
    if (failure) std::strncpy(text.data(), message_of(failure).c_str(), kMessageLimit - 1);
    std::vector<char> all(mpi.rank == 0 ? kMessageLimit * static_cast<std::size_t>(mpi.size) : 1);
    std::vector<int> codes(static_cast<std::size_t>(mpi.size));
    MPI_Gather(text.data(), static_cast<int>(kMessageLimit), MPI_CHAR, all.data(),
               static_cast<int>(kMessageLimit), MPI_CHAR, 0, MPI_COMM_WORLD);
    MPI_Gather(&code, 1, MPI_INT, codes.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
    if (mpi.rank != 0) throw SweepAborted(worst);
    if (failure) std::rethrow_exception(failure);
    for (int r = 1; r < mpi.size; ++r)
      if (codes[static_cast<std::size_t>(r)] != 0) {
        const std::string m = fmt::format("MPI rank {}: {}", r, all.data() + r * kMessageLimit);
        if (codes[static_cast<std::size_t>(r)] == 2) throw std::invalid_argument(m);
        throw std::runtime_error(m);
      }
  }
  // Every rank must run the same worlds: a world file edited on one host, or another
  // copy of a vehicle preset, would mix trials of different worlds in one sweep.
  const std::uint64_t hash =
      std::stoull(plan.spec["worlds_fnv1a64"].get<std::string>(), nullptr, 16);
  std::uint64_t lo = 0, hi = 0;
  MPI_Allreduce(&hash, &lo, 1, MPI_UINT64_T, MPI_MIN, MPI_COMM_WORLD);
  MPI_Allreduce(&hash, &hi, 1, MPI_UINT64_T, MPI_MAX, MPI_COMM_WORLD);
  if (lo != hi) {
    if (mpi.rank != 0) throw SweepAborted(2);
    throw std::invalid_argument(
        "MPI ranks loaded different worlds (the world file, a vehicle preset or the levysim "
        "version differs between hosts); nothing was run");
  }
  int workers = 0;
  MPI_Allreduce(&threads, &workers, 1, MPI_INT, MPI_SUM, MPI_COMM_WORLD);
  sum.rank = mpi.rank;
  sum.ranks = mpi.size;
  sum.workers = workers;
  // A failure on any rank from here on (a full disk on rank 0, a broken message) would
  // leave the others waiting for ever: say why, then end every rank.
  try {
    if (mpi.rank == 0) {
      const auto t1 = Clock::now();
      schedule(o, plan, *db, todo, threads, workers, mpi.size, sum);
      sum.run_time = std::chrono::duration<double>(Clock::now() - t1).count();
      sum.interrupted = cancelled(o);
      if (!sum.interrupted) check_complete(o, plan, *db);
      write_outputs(*db, plan.spec, plan.points, o.axes, plan.out, world_to_json(plan.base));
    } else {
      work(o, plan, mpi.rank, threads);
      sum.interrupted = cancelled(o);
    }
  } catch (const std::exception& e) {
    log_error("levysim: MPI rank {}: {}; stopping every rank", mpi.rank, e.what());
    MPI_Abort(MPI_COMM_WORLD, 1);
  }
  sum.wall_time = std::chrono::duration<double>(Clock::now() - t0).count();
  return sum;
}

}  // namespace levysim
