#include "levysim/core/rewards.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "levysim/core/levy.hpp"

namespace levysim {
namespace {

bool inside(const World& w, const Vec3& p) {
  for (int i = 0; i < w.dimensions; ++i)
    if (p[i] < w.arena.min[i] || p[i] > w.arena.max[i]) return false;
  return true;
}

// p brought into the periodic arena [min, max) per axis.
Vec3 wrap(const World& w, Vec3 p) {
  for (int i = 0; i < w.dimensions; ++i) {
    const double lo = w.arena.min[i], size = w.arena.max[i] - lo;
    double x = std::fmod(p[i] - lo, size);
    if (x < 0) x += size;
    p[i] = x < size ? lo + x : lo;  // x + size can round up to size
  }
  return p;
}

// Uniform in the unit disc (2D) or ball (3D), by radius transform (no rejection).
Vec3 in_unit_ball(Rng& rng, int dims) {
  const Vec3 dir = random_direction(rng, dims);
  const double u = rng.uniform();
  return dir * (dims == 2 ? std::sqrt(u) : std::cbrt(u));
}

long floor_div(long a, long n) {
  return a >= 0 ? a / n : -((-a + n - 1) / n);
}

}  // namespace

namespace {

// Whether the plain method is safe: on every axis the arena reaches at least the radius
// (4 sigma for Gaussians) from the centre on one side, so a whole orthant of the disc lies
// inside and at least 1/2^dims of the draws are kept. True for every sensible world; the
// layouts it draws are the ones levysim always drew.
bool plain_ok(const World& w, const ClusterDef& c) {
  const double r = c.distribution == ClusterShape::Uniform ? c.radius : 4 * c.radius;
  for (int i = 0; i < w.dimensions; ++i)
    if (std::max(c.center[i] - w.arena.min[i], w.arena.max[i] - c.center[i]) < r) return false;
  return true;
}

// The box where a uniform cluster's disc/ball and the arena overlap.
void overlap_box(const World& w, const ClusterDef& c, Vec3& lo, Vec3& hi) {
  lo = hi = Vec3::Zero();
  for (int i = 0; i < w.dimensions; ++i) {
    lo[i] = std::max(w.arena.min[i], c.center[i] - c.radius);
    hi[i] = std::min(w.arena.max[i], c.center[i] + c.radius);
  }
}

// The share of an n^dims lattice of cell centres in the box [lo, hi] for which `keep` holds.
template <class Keep>
double lattice_share(const Vec3& lo, const Vec3& hi, int dims, int n, Keep&& keep) {
  long in = 0, all = 0;
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b)
      for (int k = 0; k < (dims == 3 ? n : 1); ++k) {
        const int idx[3] = {a, b, k};
        Vec3 p = Vec3::Zero();
        for (int i = 0; i < dims; ++i) p[i] = lo[i] + (hi[i] - lo[i]) * (idx[i] + 0.5) / n;
        in += keep(p);
        ++all;
      }
  return static_cast<double>(in) / static_cast<double>(all);
}

// validate()'s and `levysim validate`'s free shares draw from this fixed stream: the same
// answer for every seed and every run.
constexpr std::uint64_t kFreeShareSeed = 0x0b57ac1e5ull;

double normal_cdf(double x) {
  return 0.5 * std::erfc(-x / std::sqrt(2.0));
}

}  // namespace

double cluster_acceptance(const World& w, const ClusterDef& c) {
  if (w.arena.boundary == Boundary::Periodic) return 1.0;
  if (c.distribution == ClusterShape::Gaussian) {
    if (plain_ok(w, c)) return std::pow(0.5, w.dimensions);  // a lower bound
    double worst = 1;
    for (int i = 0; i < w.dimensions; ++i)
      worst = std::min(worst, normal_cdf((w.arena.max[i] - c.center[i]) / c.radius) -
                                  normal_cdf((w.arena.min[i] - c.center[i]) / c.radius));
    return worst;
  }
  if (plain_ok(w, c)) return std::pow(0.5, w.dimensions);
  // The share of the overlap box inside the disc, on a 32^dims lattice of cell centres.
  Vec3 lo, hi;
  overlap_box(w, c, lo, hi);
  return lattice_share(lo, hi, w.dimensions, 32, [&](const Vec3& p) {
    return (p - c.center).squaredNorm() <= c.radius * c.radius;
  });
}

double disc_arena_share(const World& w, const ClusterDef& c) {
  // Over the disc's (ball's) bounding box: the share of the cells in the disc that are in
  // the arena too.
  const Vec3 lo = c.center - Vec3::Constant(c.radius), hi = c.center + Vec3::Constant(c.radius);
  auto in_disc = [&](const Vec3& p) { return (p - c.center).squaredNorm() <= c.radius * c.radius; };
  auto in_both = [&](const Vec3& p) {
    for (int i = 0; i < w.dimensions; ++i)
      if (p[i] < w.arena.min[i] || p[i] > w.arena.max[i]) return false;
    return in_disc(p);
  };
  return lattice_share(lo, hi, w.dimensions, 64, in_both) /
         lattice_share(lo, hi, w.dimensions, 64, in_disc);
}

double arena_free_fraction(const World& w, const ObstacleQuery& obstacles, int samples) {
  Rng rng(kFreeShareSeed, Stream::Rewards);
  int free = 0;
  for (int i = 0; i < samples; ++i) {
    Vec3 p = Vec3::Zero();
    for (int j = 0; j < w.dimensions; ++j) p[j] = rng.uniform(w.arena.min[j], w.arena.max[j]);
    free += obstacles.inside(p) < 0;
  }
  return static_cast<double>(free) / samples;
}

namespace {

// One draw of cluster c, restricted to the arena as place_rewards documents; `spend` is
// called once per attempt (and throws when the budget is gone).
template <class Spend>
Vec3 draw_in_cluster(const World& w, const ClusterDef& c, Rng& rng, Spend&& spend) {
  const int dims = w.dimensions;
  const bool periodic = w.arena.boundary == Boundary::Periodic;
  Vec3 p;
  if (periodic || plain_ok(w, c)) {
    // On a torus a cluster near an edge continues across it: its points wrap. Behind
    // walls, points that would fall outside the arena are drawn again, so the count
    // holds.
    do {
      spend();
      if (c.distribution == ClusterShape::Uniform) {
        p = c.center + c.radius * in_unit_ball(rng, dims);
      } else {
        p = c.center;
        for (int j = 0; j < dims; ++j) p[j] += c.radius * rng.normal();
      }
      if (periodic) p = wrap(w, p);
    } while (!inside(w, p));
  } else if (c.distribution == ClusterShape::Uniform) {
    // Uniform in the overlap box, kept inside the disc: uniform in disc and arena.
    Vec3 lo, hi;
    overlap_box(w, c, lo, hi);
    do {
      spend();
      p = Vec3::Zero();
      for (int j = 0; j < dims; ++j) p[j] = rng.uniform(lo[j], hi[j]);
    } while ((p - c.center).squaredNorm() > c.radius * c.radius);
  } else {
    // Independent axes: each coordinate drawn within the arena's bounds.
    p = Vec3::Zero();
    for (int j = 0; j < dims; ++j) {
      do {
        spend();
        p[j] = c.center[j] + c.radius * rng.normal();
      } while (p[j] < w.arena.min[j] || p[j] > w.arena.max[j]);
    }
  }
  return p;
}

}  // namespace

double cluster_free_fraction(const World& w, const ClusterDef& c, const ObstacleQuery& obstacles,
                             int samples) {
  Rng rng(kFreeShareSeed, Stream::Rewards);
  int free = 0;
  for (int i = 0; i < samples; ++i) free += obstacles.inside(draw_in_cluster(w, c, rng, [] {})) < 0;
  return static_cast<double>(free) / samples;
}

std::vector<Reward> place_rewards(const World& w, std::uint64_t seed) {
  Rng rng(seed, Stream::Rewards);
  std::vector<Reward> out;
  out.reserve(static_cast<std::size_t>(w.total_rewards()));
  const int dims = w.dimensions;
  // Rewards are never placed inside obstacles: a draw that falls in one is drawn again.
  // (Worlds without obstacles draw exactly as before.)
  const auto obstacles = make_obstacle_query(w);
  auto blocked = [&](const Vec3& p) { return obstacles && obstacles->inside(p) >= 0; };
  for (std::size_t k = 0; k < w.rewards.clusters.size(); ++k) {
    const auto& c = w.rewards.clusters[k];
    // Bounded effort: a cluster that keeps too few draws is an error, never a hang.
    const double budget = 1e6 + 1e4 * static_cast<double>(c.count);
    double draws = 0;
    auto spend = [&] {
      if (++draws > budget)
        throw std::runtime_error(fmt::format(
            "rewards.clusters[{}]: gave up placing its rewards after {:.3g} draws (almost none "
            "fall inside the arena{})",
            k, draws, obstacles ? " and outside the obstacles" : ""));
    };
    for (std::int64_t i = 0; i < c.count; ++i) {
      Vec3 p = draw_in_cluster(w, c, rng, spend);
      while (blocked(p)) p = draw_in_cluster(w, c, rng, spend);
      out.push_back({p, static_cast<std::int32_t>(k)});
    }
  }
  const std::int64_t n_poisson = w.poisson_count();
  const double budget = 1e6 + 1e4 * static_cast<double>(n_poisson);
  double draws = 0;
  for (std::int64_t i = 0; i < n_poisson; ++i) {
    Vec3 p = Vec3::Zero();
    do {
      if (++draws > budget)
        throw std::runtime_error(fmt::format(
            "rewards.poisson: gave up placing its rewards after {:.3g} draws (almost none fall "
            "outside the obstacles)",
            draws));
      for (int j = 0; j < dims; ++j) p[j] = rng.uniform(w.arena.min[j], w.arena.max[j]);
    } while (blocked(p));
    out.push_back({p, -1});
  }
  for (const auto& p : w.rewards.points) out.push_back({p, -1});
  return out;
}

RewardField::RewardField(const World& w, std::vector<Reward> rewards, double cell_size)
    : dims_(w.dimensions),
      periodic_(w.arena.boundary == Boundary::Periodic),
      min_(w.arena.min),
      size_(w.arena.max - w.arena.min),
      rewards_(std::move(rewards)) {
  if (cell_size <= 0) {
    // About two rewards per cell at the mean density balances cells visited against
    // candidates tested; never below r_d, where a query would visit many empty cells.
    const double density = static_cast<double>(rewards_.size()) / w.arena_measure();
    const double per_cell = density > 0 ? std::pow(2.0 / density, 1.0 / dims_) : kInf;
    cell_size = std::max(w.search.detection_radius, per_cell);
  }
  // At most ~4M cells in all.
  double total = 1;
  for (int i = 0; i < 3; ++i) {
    n_[i] = 1;
    if (i < dims_)
      n_[i] = static_cast<int>(std::clamp(std::floor(size_[i] / cell_size), 1.0, 4194304.0));
    total *= n_[i];
  }
  const double shrink = std::pow(std::max(1.0, total / 4194304.0), 1.0 / dims_);
  for (int i = 0; i < 3; ++i) {
    if (i < dims_) n_[i] = std::max(1, static_cast<int>(n_[i] / shrink));
    // Cells tile the arena exactly, so periodic images shift by whole cells.
    cell_[i] = i < dims_ ? size_[i] / n_[i] : 1.0;
    inv_cell_[i] = 1.0 / cell_[i];
  }

  const std::size_t n_cells = static_cast<std::size_t>(n_[0]) * n_[1] * n_[2];
  std::vector<std::uint32_t> cell_of(rewards_.size());
  cell_start_.assign(n_cells + 1, 0);
  for (std::size_t r = 0; r < rewards_.size(); ++r) {
    std::size_t c = 0;
    for (int i = dims_ - 1; i >= 0; --i) {
      const long idx = std::clamp(
          static_cast<long>(std::floor((rewards_[r].position[i] - min_[i]) * inv_cell_[i])), 0L,
          static_cast<long>(n_[i] - 1));
      c = c * n_[i] + static_cast<std::size_t>(idx);
    }
    cell_of[r] = static_cast<std::uint32_t>(c);
    ++cell_start_[c + 1];
  }
  for (std::size_t c = 0; c < n_cells; ++c) cell_start_[c + 1] += cell_start_[c];
  std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
  xs_.resize(rewards_.size());
  ys_.resize(rewards_.size());
  zs_.resize(rewards_.size());
  ids_.resize(rewards_.size());
  slot_.resize(rewards_.size());
  alive_.assign(rewards_.size(), 1);
  for (std::size_t r = 0; r < rewards_.size(); ++r) {
    const std::uint32_t s = fill[cell_of[r]]++;
    xs_[s] = rewards_[r].position.x();
    ys_[s] = rewards_[r].position.y();
    zs_[s] = rewards_[r].position.z();
    ids_[s] = static_cast<RewardId>(r);
    slot_[r] = s;
  }
}

// Visits every cell that can hold a point within r of the segment a + t d, t in
// [0, length]: slabs of cells along the segment's major axis, and in each slab the cells
// the capsule's part in that slab can reach. `visit(cell, shift)` gets the wrapped cell
// and the periodic image shift to add to its rewards' positions.
template <class Visit>
void RewardField::for_cells_near_segment(const Vec3& a, const Vec3& d, double length, double r,
                                         Visit&& visit) const {
  int k = 0;
  for (int j = 1; j < dims_; ++j)
    if (std::abs(d[j]) > std::abs(d[k])) k = j;
  const double b_k = a[k] + length * d[k];
  // floor((x - min) / cell) without a libm call: every query radius is at most r_d <=
  // one cell, and legs stay inside the arena, so the argument is above -kBias.
  constexpr double kBias = 64.0;
  auto index = [&](double x, int axis) {
    return static_cast<long>((x - min_[axis]) * inv_cell_[axis] + kBias) - static_cast<long>(kBias);
  };
  auto clamp_range = [&](long& lo, long& hi, int axis) {
    if (periodic_) return lo <= hi;
    lo = std::max(lo, 0L);
    hi = std::min(hi, static_cast<long>(n_[axis] - 1));
    return lo <= hi;
  };
  long lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  auto visit_box = [&] {
    for (long iz = lo[2]; iz <= hi[2]; ++iz)
      for (long iy = lo[1]; iy <= hi[1]; ++iy)
        for (long ix = lo[0]; ix <= hi[0]; ++ix) {
          const long idx[3] = {ix, iy, iz};
          Vec3 shift = Vec3::Zero();
          std::size_t c = 0;
          for (int j = 2; j >= 0; --j) {
            long w = idx[j];
            if (periodic_ && j < dims_ && (w < 0 || w >= n_[j])) {
              const long q = floor_div(w, n_[j]);
              w -= q * n_[j];
              shift[j] = static_cast<double>(q) * size_[j];
            }
            c = c * static_cast<std::size_t>(n_[j]) + static_cast<std::size_t>(w);
          }
          visit(c, shift);
        }
  };
  // Short segments (the common case): the capsule's bounding box, when it spans at most
  // nine cells, is cheaper than walking slabs.
  {
    long cells = 1;
    bool empty = false;
    for (int j = 0; j < dims_; ++j) {
      const double e = a[j] + length * d[j];
      lo[j] = index(std::min(a[j], e) - r, j);
      hi[j] = index(std::max(a[j], e) + r, j);
      if (!clamp_range(lo[j], hi[j], j)) empty = true;
      cells *= hi[j] - lo[j] + 1;
    }
    if (empty) return;
    if (cells <= 9) {
      visit_box();
      return;
    }
  }
  long i0 = index(std::min(a[k], b_k) - r, k), i1 = index(std::max(a[k], b_k) + r, k);
  if (!clamp_range(i0, i1, k)) return;
  for (long i = i0; i <= i1; ++i) {
    double t0 = 0, t1 = length;
    if (d[k] != 0) {
      const double x0 = min_[k] + static_cast<double>(i) * cell_[k] - r;
      const double x1 = x0 + cell_[k] + 2 * r;
      double ta = (x0 - a[k]) / d[k], tb = (x1 - a[k]) / d[k];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
      if (t0 > t1) continue;
    }
    bool empty = false;
    for (int j = 0; j < dims_; ++j) {
      if (j == k) {
        lo[j] = hi[j] = i;
        continue;
      }
      const double c0 = a[j] + t0 * d[j], c1 = a[j] + t1 * d[j];
      lo[j] = index(std::min(c0, c1) - r, j);
      hi[j] = index(std::max(c0, c1) + r, j);
      if (!clamp_range(lo[j], hi[j], j)) empty = true;
    }
    if (empty) continue;
    visit_box();
  }
}

template <class Visit>
void RewardField::for_cells_near_point(const Vec3& p, double r, Visit&& visit) const {
  // A point is a zero-length segment along x.
  for_cells_near_segment(p, Vec3::UnitX(), 0.0, r, visit);
}

Hit RewardField::first_entry(const Vec3& a, const Vec3& d, double length, double r,
                             std::span<const Hidden> hidden) const {
  Hit best;
  best.t = length;  // only entries at or before the end count
  bool found = false;
  const double r2 = r * r;
  for_cells_near_segment(a, d, length, r, [&](std::size_t c, const Vec3& shift) {
    const double ax = a.x() - shift.x(), ay = a.y() - shift.y(), az = a.z() - shift.z();
    for (std::uint32_t s = cell_start_[c]; s < cell_start_[c + 1]; ++s) {
      if (!alive_[s]) continue;
      const double wx = xs_[s] - ax, wy = ys_[s] - ay, wz = zs_[s] - az;
      const double along = wx * d.x() + wy * d.y() + wz * d.z();
      const double perp2 = wx * wx + wy * wy + wz * wz - along * along;
      if (perp2 > r2) continue;
      const double hc = std::sqrt(r2 - perp2);
      if (along + hc < 0) continue;  // the ball lies behind: the segment only leaves it
      const double t = std::max(0.0, along - hc);
      if (t > best.t) continue;
      const RewardId id = ids_[s];
      bool skip = false;
      for (const auto& h : hidden) skip |= h.id == id && t < h.until;
      if (skip) continue;
      if (found && t == best.t && id > best.id) continue;
      best.id = id;
      best.t = t;
      best.image_shift = shift;
      found = true;
    }
  });
  if (!found) return Hit{};
  return best;
}

void RewardField::near_segment(const Vec3& a, const Vec3& d, double length, double r,
                               std::vector<RewardId>& out) const {
  out.clear();
  const double r2 = r * r;
  for_cells_near_segment(a, d, length, r, [&](std::size_t c, const Vec3& shift) {
    for (std::uint32_t s = cell_start_[c]; s < cell_start_[c + 1]; ++s) {
      if (!alive_[s]) continue;
      const Vec3 w(xs_[s] + shift.x() - a.x(), ys_[s] + shift.y() - a.y(),
                   zs_[s] + shift.z() - a.z());
      const double t = std::clamp(w.dot(d), 0.0, length);
      if ((w - t * d).squaredNorm() <= r2) out.push_back(ids_[s]);
    }
  });
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
}

void RewardField::entries_along(const Vec3& a, const Vec3& d, double length, double r,
                                std::vector<std::pair<double, RewardId>>& out,
                                RewardId except) const {
  out.clear();
  const double r2 = r * r;
  for_cells_near_segment(a, d, length, r, [&](std::size_t c, const Vec3& shift) {
    for (std::uint32_t s = cell_start_[c]; s < cell_start_[c + 1]; ++s) {
      if (!alive_[s] || ids_[s] == except) continue;
      const Vec3 w(xs_[s] + shift.x() - a.x(), ys_[s] + shift.y() - a.y(),
                   zs_[s] + shift.z() - a.z());
      const double along = w.dot(d), perp2 = w.squaredNorm() - along * along;
      if (perp2 > r2) continue;
      const double hc = std::sqrt(r2 - perp2);
      if (along + hc < 0 || along - hc > length) continue;  // behind the start, or beyond
      out.push_back({std::max(0.0, along - hc), ids_[s]});
    }
  });
  // Periodic images of one reward: keep its first entry only.
  std::sort(out.begin(), out.end(), [](const auto& x, const auto& y) {
    return x.second != y.second ? x.second < y.second : x.first < y.first;
  });
  out.erase(std::unique(out.begin(), out.end(),
                        [](const auto& x, const auto& y) { return x.second == y.second; }),
            out.end());
  std::sort(out.begin(), out.end());
}

Hit RewardField::first_entry_among(std::span<const RewardId> ids, const Vec3& a, const Vec3& d,
                                   double length, double r, std::span<const Hidden> hidden) const {
  Hit best;
  best.t = length;
  bool found = false;
  const double r2 = r * r;
  for (RewardId id : ids) {
    if (!alive(id)) continue;
    const Vec3 w = offset_to(a, id);
    const double along = w.dot(d);
    const double perp2 = w.squaredNorm() - along * along;
    if (perp2 > r2) continue;
    const double hc = std::sqrt(r2 - perp2);
    if (along + hc < 0) continue;
    const double t = std::max(0.0, along - hc);
    if (t > best.t) continue;
    bool skip = false;
    for (const auto& h : hidden) skip |= h.id == id && t < h.until;
    if (skip || (found && t == best.t && id > best.id)) continue;
    best.id = id;
    best.t = t;
    found = true;
  }
  if (!found) return Hit{};
  return best;
}

void RewardField::within(const Vec3& p, double r, std::vector<Sighting>& out) const {
  out.clear();
  const double r2 = r * r;
  for_cells_near_point(p, r, [&](std::size_t c, const Vec3& shift) {
    for (std::uint32_t s = cell_start_[c]; s < cell_start_[c + 1]; ++s) {
      if (!alive_[s]) continue;
      const Vec3 off(xs_[s] + shift.x() - p.x(), ys_[s] + shift.y() - p.y(),
                     zs_[s] + shift.z() - p.z());
      const double d2 = off.squaredNorm();
      if (d2 <= r2) out.push_back({ids_[s], off, d2});
    }
  });
  // Two images of one reward are a whole arena apart, so both can lie within r only when
  // 2r reaches across a periodic axis; only then is there anything to merge (keeping the
  // nearest image). Otherwise the list stays in grid order: sorting it cost a quarter of
  // a clustered run's time, and the callers need the order of only a few entries.
  bool duplicates = false;
  if (periodic_)
    for (int j = 0; j < dims_; ++j) duplicates = duplicates || 2 * r >= size_[j];
  if (!duplicates) return;
  std::sort(out.begin(), out.end(), [](const Sighting& x, const Sighting& y) {
    return x.id != y.id ? x.id < y.id : x.distance2 < y.distance2;
  });
  out.erase(std::unique(out.begin(), out.end(),
                        [](const Sighting& x, const Sighting& y) { return x.id == y.id; }),
            out.end());
}

Vec3 RewardField::offset_to(const Vec3& p, RewardId id) const {
  Vec3 off = reward(id).position - p;
  if (periodic_)
    for (int j = 0; j < dims_; ++j) off[j] -= size_[j] * std::round(off[j] / size_[j]);
  return off;
}

}  // namespace levysim
