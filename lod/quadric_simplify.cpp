// aplod's own simplifier: Garland-Heckbert quadric edge collapse with optimal placement,
// boundary constraint quadrics, the link condition and a fold-over guard, run in passes
// over flat arrays instead of a half-edge structure and a global heap.
//
// Based on: Garland, Heckbert. Surface simplification using quadric error metrics. 1997.
//           Kapoulkine. meshoptimizer (the pass structure: rank every edge, sort the ranks,
//           collapse the cheapest, lock what a collapse touched until the next pass).
//
// A pass: drop the removed triangles and build vertex -> triangle adjacency; rank every
// edge, in parallel over the triangles' half-edges (an edge's rank is the summed quadric at
// its best placement, a 32-bit float key beside the half-edge's index); radix-sort the
// cheapest share of the ranks; walk them in cost order, collapsing each edge whose two ends
// no earlier collapse of the pass has used, up to the triangles still to remove. The
// adjacency of an untouched vertex stays exact within the pass (a collapse rewrites
// triangles in place; removed ones are skipped), so every collapse is checked against the
// mesh as it is, and an untouched edge's placement, found again when its turn comes, is the
// one it was ranked by. Every buffer lives across passes: a pass allocates nothing.
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <utility>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <glm/geometric.hpp>

#include "lod/quadric_simplify.h"
#include "util/check.h"

namespace aplod {

// The share of a pass's candidates, cheapest first, that it may collapse. Larger shares
// make fewer passes (each ranks every edge again): 0.5 took 10% less time at the same 0.70x
// meshoptimizer's Hausdorff error in `aplod bench simplify` (geometric means; the meshes'
// own errors moved either way), but it raised the errors of a 256-cell bumpy sphere's chain
// at 1/16, 1/64 and 1/256 by 8%, 29% and 16% (0.4 to 0.6 by 10% to 35%), where 0.3 was the
// best of all at every level.
constexpr double kOpenShare = 0.3;

namespace {

// Q(p) = p^T A p + 2 b^T p + c, a symmetric 4x4 quadric.
struct Quadric {
  double a00 = 0, a01 = 0, a02 = 0, a11 = 0, a12 = 0, a22 = 0, b0 = 0, b1 = 0, b2 = 0, c = 0;

  static Quadric plane(glm::dvec3 n, double d, double w) {  // w (n.p + d)^2
    Quadric q;
    q.a00 = w * n.x * n.x, q.a01 = w * n.x * n.y, q.a02 = w * n.x * n.z;
    q.a11 = w * n.y * n.y, q.a12 = w * n.y * n.z, q.a22 = w * n.z * n.z;
    q.b0 = w * n.x * d, q.b1 = w * n.y * d, q.b2 = w * n.z * d, q.c = w * d * d;
    return q;
  }
  Quadric& operator+=(const Quadric& o) {
    a00 += o.a00, a01 += o.a01, a02 += o.a02, a11 += o.a11, a12 += o.a12, a22 += o.a22;
    b0 += o.b0, b1 += o.b1, b2 += o.b2, c += o.c;
    return *this;
  }
  double operator()(glm::dvec3 p) const {
    return p.x * (a00 * p.x + a01 * p.y + a02 * p.z) + p.y * (a01 * p.x + a11 * p.y + a12 * p.z) +
           p.z * (a02 * p.x + a12 * p.y + a22 * p.z) + 2 * (b0 * p.x + b1 * p.y + b2 * p.z) + c;
  }
  // The minimizer x = -A^-1 b when A is well conditioned (a scale-free test on its
  // determinant), by the adjugate; there Q(x) = b.x + c.
  bool minimizer(glm::dvec3& x, double& value) const {
    const double c00 = a11 * a22 - a12 * a12, c01 = a02 * a12 - a01 * a22, c02 = a01 * a12 - a02 * a11;
    const double det = a00 * c00 + a01 * c01 + a02 * c02, trace = a00 + a11 + a22;
    if (!(trace > 0) || !(std::abs(det) > 1e-9 * trace * trace * trace)) return false;
    const double c11 = a00 * a22 - a02 * a02, c12 = a01 * a02 - a00 * a12, c22 = a00 * a11 - a01 * a01;
    const double inv = -1.0 / det;
    x = glm::dvec3(c00 * b0 + c01 * b1 + c02 * b2, c01 * b0 + c11 * b1 + c12 * b2, c02 * b0 + c12 * b1 + c22 * b2) *
        inv;
    value = b0 * x.x + b1 * x.y + b2 * x.z + c;
    return std::isfinite(value);
  }
};

struct Candidate {
  double cost;
  uint32_t keep, remove;  // remove collapses into keep, which moves to `position`
  glm::dvec3 position;
};

// A ranked edge: the float bits of its cost (non-negative, so they order as the costs do)
// and its ends, carried through the sort so that a rank whose ends a collapse has touched
// is passed over without looking at the mesh.
struct Rank {
  uint32_t cost, a, b;
};
constexpr uint32_t kUnranked = ~uint32_t{0};  // a NaN's bits: no cost has them

// Stable LSD radix sort of ranks by cost, in passes of 11, 10 and 11 bits; `scratch` as large.
// (Sorting by the top 21 bits alone, costs within 2.5e-4 of each other tied, changed which of
// near-equal collapses went first enough to raise the armadillo's error by 17%.)
void sortRanks(std::vector<Rank>& ranks, std::vector<Rank>& scratch) {
  scratch.resize(ranks.size());
  for (const auto& [shift, bits] : {std::pair{0, 11}, std::pair{11, 10}, std::pair{21, 11}}) {
    size_t count[1 << 11] = {};
    const uint32_t mask = (1u << bits) - 1;
    for (const Rank& r : ranks) ++count[(r.cost >> shift) & mask];
    size_t sum = 0;
    for (uint32_t i = 0; i <= mask; ++i) sum += std::exchange(count[i], sum);
    for (const Rank& r : ranks) scratch[count[(r.cost >> shift) & mask]++] = r;
    ranks.swap(scratch);
  }
}

class QuadricCollapse {
 public:
  QuadricCollapse(const Mesh& mesh, bool lock_border)
      : p_(mesh.positions.begin(), mesh.positions.end()), t_(mesh.triangles), q_(p_.size()), lock_border_(lock_border) {
    live_ = t_.size();
    // Costs grow as the fourth power of the mesh's size (an area times a squared distance):
    // ranked in float, a mesh at 1e-20 would rank every edge zero. Scaled by a power of two
    // near 1 / size^4, exactly, they rank the same at any scale.
    const Bounds bounds = computeBounds(mesh.positions);  // its float diagonal would overflow at 1e20
    const double size = glm::length(glm::dvec3(bounds.max) - glm::dvec3(bounds.min));
    if (size > 0 && std::isfinite(size)) rank_scale_ = std::ldexp(1.0, -4 * std::ilogb(size));
    CHECK_LT(3 * t_.size(), size_t{UINT32_MAX});  // a half-edge's index fits a rank's 32 bits
    touched_.assign(p_.size(), 0);
    boundary_.assign(p_.size(), 0);
    mark_.assign(p_.size(), 0);
    buildAdjacency();
    // The area-weighted plane of each triangle, into its three corners.
    for (const glm::uvec3& t : t_) {
      const glm::dvec3 fn = glm::cross(p_[t.y] - p_[t.x], p_[t.z] - p_[t.x]);
      const double twice_area = glm::length(fn);
      if (!(twice_area > 0)) continue;
      const glm::dvec3 n = fn * (1 / twice_area);
      const Quadric q = Quadric::plane(n, -glm::dot(n, p_[t.x]), 0.5 * twice_area);
      for (int k = 0; k < 3; ++k) q_[t[k]] += q;
    }
    // Boundary vertices stay boundary vertices (an interior one only ever collapses onto
    // one), so they are found once, in parallel over the vertices.
    tbb::parallel_for(tbb::blocked_range<uint32_t>(0, static_cast<uint32_t>(p_.size()), 4096),
                      [&](const tbb::blocked_range<uint32_t>& r) {
                        for (uint32_t v = r.begin(); v != r.end(); ++v) addBoundaryPlanes(v);
                      });
  }

  size_t live() const { return live_; }

  // Collapses down to at most `target` live triangles; false when it stalls first.
  bool simplifyTo(size_t target) {
    while (live_ > target) {
      std::erase_if(t_, [](const glm::uvec3& t) { return t.x == t.y; });
      buildAdjacency();
      rankEdges();
      const size_t open = openRanks();
      std::fill(touched_.begin(), touched_.end(), 0);
      const size_t budget = std::max<size_t>(1, (live_ - target + 1) / 2);
      size_t done = 0;
      const bool prefetch = p_.size() > kPrefetchAbove;
      for (size_t i = 0; i < open && done < budget && live_ > target; ++i) {
        if (prefetch) prefetchAhead(i, open);
        const uint32_t a = ranks_[i].a, b = ranks_[i].b;
        Candidate c;
        // An end moved or went: the edge is another now. Untouched ends still share the
        // edge and have the quadrics and positions it was ranked by, so `best` finds the
        // same collapse again.
        if (touched_[a] || touched_[b] || !best(a, b, c) || !legal(c)) continue;
        collapse(c);
        ++done;
      }
      if (done == 0) return false;
    }
    return true;
  }

  Mesh mesh() const {
    Mesh m;
    std::vector<uint32_t> remap(p_.size(), UINT32_MAX);
    for (const glm::uvec3& t : t_) {
      if (t.x == t.y) continue;  // removed
      glm::uvec3 out;
      for (int k = 0; k < 3; ++k) {
        uint32_t& r = remap[t[k]];
        if (r == UINT32_MAX) r = static_cast<uint32_t>(m.positions.size()), m.positions.emplace_back(p_[t[k]]);
        out[k] = r;
      }
      m.triangles.push_back(out);
    }
    return m;
  }

 private:
  bool removed(uint32_t f) const { return t_[f].x == t_[f].y; }

  void buildAdjacency() {
    start_.assign(p_.size() + 1, 0);
    for (size_t f = 0; f < t_.size(); ++f)
      if (!removed(f))
        for (int k = 0; k < 3; ++k) ++start_[t_[f][k] + 1];
    for (size_t v = 0; v < p_.size(); ++v) start_[v + 1] += start_[v];
    around_.resize(start_.back());
    fill_.assign(start_.begin(), start_.end() - 1);
    for (uint32_t f = 0; f < t_.size(); ++f)
      if (!removed(f))
        for (int k = 0; k < 3; ++k) around_[fill_[t_[f][k]]++] = f;
    for (size_t v = 0; v < p_.size(); ++v) DCHECK_EQ(fill_[v], start_[v + 1]);
  }

  // The edges walked in cost order lie anywhere in the mesh, so in a mesh larger than the
  // caches each one's data would be a chain of misses (its ends, their fans, the fans'
  // triangles and corners). Prefetches run that chain a stage ahead per few ranks. (Always
  // inlined: GCC drops a call to a function that only prefetches.)
  static constexpr size_t kPrefetchAbove = 1 << 16;  // vertices (about 13 MB of the arrays)
  [[gnu::always_inline]] void prefetchAhead(size_t i, size_t open) const {
    constexpr size_t kStage = 6;
    // The ranks at stage s ahead, unless a collapse has already touched them.
    auto untouched = [&](size_t s, uint32_t& a, uint32_t& b) {
      if (i + s * kStage >= open) return false;
      a = ranks_[i + s * kStage].a, b = ranks_[i + s * kStage].b;
      return !touched_[a] && !touched_[b];
    };
    uint32_t a, b;
    if (untouched(3, a, b))
      for (uint32_t v : {a, b}) {
        __builtin_prefetch(&start_[v]);
        __builtin_prefetch(&p_[v]);
        __builtin_prefetch(&q_[v]);
        __builtin_prefetch(reinterpret_cast<const char*>(&q_[v]) + 64);
      }
    if (untouched(2, a, b))
      for (uint32_t v : {a, b}) __builtin_prefetch(&around_[start_[v]]);
    if (untouched(1, a, b))
      for (uint32_t v : {a, b})
        for (uint32_t k = start_[v]; k < start_[v + 1]; ++k) __builtin_prefetch(&t_[around_[k]]);
    if (i + kStage / 2 < open && !touched_[ranks_[i + kStage / 2].a] && !touched_[ranks_[i + kStage / 2].b])
      for (uint32_t v : {ranks_[i + kStage / 2].a, ranks_[i + kStage / 2].b})
        for (uint32_t k = start_[v]; k < start_[v + 1]; ++k)
          for (uint32_t u : {t_[around_[k]].x, t_[around_[k]].y, t_[around_[k]].z}) {
            __builtin_prefetch(&p_[u]);
            __builtin_prefetch(&mark_[u]);
          }
  }

  // Vertex v's boundary flag and, for each boundary edge at it (one with no twin triangle),
  // the plane through the edge perpendicular to its face, weighted by 100 times its squared
  // length (as the OpenMesh module and CGAL do). The adjacency is fresh.
  void addBoundaryPlanes(uint32_t v) {
    // The fan's link: each triangle's corner after v and the one before. Where every
    // corner after is some triangle's corner before and the other way round, each edge at
    // v has two triangles at least (the common case, checked first).
    constexpr uint32_t kSmallFan = 32;
    uint32_t after[kSmallFan], before[kSmallFan];
    const uint32_t begin = start_[v], fan = start_[v + 1] - begin;
    if (fan <= 8) {
      // Most fans: both directions' membership tests at once, 4 corners a compare, without
      // the unpredictable exits of a search (the lanes past the fan hold two indices no
      // vertex has, one per side, so that they match nothing but each other's kind).
      typedef uint32_t Lanes __attribute__((vector_size(16)));
      Lanes after_lanes[2] = {Lanes{} - 2u, Lanes{} - 2u}, before_lanes[2] = {Lanes{} - 1u, Lanes{} - 1u};
      for (uint32_t i = 0; i < fan; ++i) {
        const glm::uvec3 t = t_[around_[begin + i]];
        const int k = t.x == v ? 0 : t.y == v ? 1 : 2;
        after_lanes[i / 4][i % 4] = t[(k + 1) % 3], before_lanes[i / 4][i % 4] = t[(k + 2) % 3];
      }
      uint32_t missing = 0;  // nonzero where some corner has no partner
      for (uint32_t i = 0; i < fan; ++i) {
        const uint32_t a = after_lanes[i / 4][i % 4], b = before_lanes[i / 4][i % 4];
        const Lanes in_before = (before_lanes[0] == a) | (before_lanes[1] == a),
                    in_after = (after_lanes[0] == b) | (after_lanes[1] == b);
        const uint32_t has_a = in_before[0] | in_before[1] | in_before[2] | in_before[3];
        const uint32_t has_b = in_after[0] | in_after[1] | in_after[2] | in_after[3];
        missing |= ~has_a | ~has_b;
      }
      if (missing == 0) return;
    } else if (fan <= kSmallFan) {
      for (uint32_t i = 0; i < fan; ++i) {
        const glm::uvec3 t = t_[around_[begin + i]];
        const int k = t.x == v ? 0 : t.y == v ? 1 : 2;
        after[i] = t[(k + 1) % 3], before[i] = t[(k + 2) % 3];
      }
      bool twinned = true;
      for (uint32_t i = 0; i < fan && twinned; ++i)
        twinned = std::find(before, before + fan, after[i]) != before + fan &&
                  std::find(after, after + fan, before[i]) != after + fan;
      if (twinned) return;
    }
    Quadric q;
    for (uint32_t i = begin; i < begin + fan; ++i) {
      const glm::uvec3 t = t_[around_[i]];
      const int k = t.x == v ? 0 : t.y == v ? 1 : 2;
      for (const auto& [from, to] : {std::pair{v, t[(k + 1) % 3]}, std::pair{t[(k + 2) % 3], v}}) {
        if (sharedTriangles(v, from == v ? to : from) != 1) continue;
        boundary_[v] = 1;
        const glm::dvec3 fn = glm::cross(p_[t.y] - p_[t.x], p_[t.z] - p_[t.x]);
        glm::dvec3 n = glm::cross(p_[to] - p_[from], fn);
        const double len = glm::length(n);
        if (!(len > 0)) continue;
        n /= len;
        q += Quadric::plane(n, -glm::dot(n, p_[from]), 100.0 * glm::dot(p_[to] - p_[from], p_[to] - p_[from]));
      }
    }
    q_[v] += q;
  }

  // Live triangles around vertex a that also contain b.
  int sharedTriangles(uint32_t a, uint32_t b) const {
    DCHECK_LT(a, p_.size());
    DCHECK_LT(b, p_.size());
    int n = 0;
    for (uint32_t i = start_[a]; i < start_[a + 1]; ++i) {
      const glm::uvec3 t = t_[around_[i]];
      n += t.x != t.y && (t.x == b || t.y == b || t.z == b);
    }
    return n;
  }

  // Whether half-edge (a, b) ranks its edge: the one that runs up from the smaller end, or a
  // boundary edge's only one.
  bool ranksItsEdge(uint32_t a, uint32_t b) const {
    return a < b || (boundary_[a] && boundary_[b] && sharedTriangles(a, b) == 1);
  }

  // Ranks every edge once into ranked_, in parallel over fixed chunks of triangles (the
  // triangles are live: removed ones were dropped before the adjacency): each chunk writes
  // its edges from its first half-edge's place, then the chunks' runs move down into one, so
  // the order is the half-edges' own whatever the threads. Also counts the ranks by their
  // costs' top 11 bits into top_.
  void rankEdges() {
    constexpr size_t kChunk = 2048;
    const size_t chunks = (t_.size() + kChunk - 1) / kChunk;
    chunk_ranks_.assign(chunks, 0);
    ranked_.resize(3 * t_.size());
    tbb::enumerable_thread_specific<std::array<uint32_t, 1 << 11>> tops{std::array<uint32_t, 1 << 11>{}};
    tbb::parallel_for(size_t{0}, chunks, [&](size_t chunk) {
      std::array<uint32_t, 1 << 11>& top = tops.local();
      Rank* const first = ranked_.data() + 3 * chunk * kChunk;
      Rank* out = first;
      const size_t end = std::min(t_.size(), (chunk + 1) * kChunk);
      for (size_t f = chunk * kChunk; f < end; ++f) {
        if (f + 8 < end)  // the quadrics a few triangles on: vertices' order is not the triangles'
          for (uint32_t v : {t_[f + 8].x, t_[f + 8].y, t_[f + 8].z}) {
            __builtin_prefetch(&q_[v]);
            __builtin_prefetch(reinterpret_cast<const char*>(&q_[v]) + 64);
          }
        for (uint32_t k = 0; k < 3; ++k) {
          const uint32_t a = t_[f][k], b = t_[f][(k + 1) % 3];
          if (!ranksItsEdge(a, b)) continue;
          Candidate c;
          // A cost rounded below zero ranks as zero (the float's sign bit would rank it
          // last); an edge the boundary forbids ranks after every other.
          const uint32_t cost = best(a, b, c)
                                    ? std::bit_cast<uint32_t>(static_cast<float>(std::max(c.cost, 0.0) * rank_scale_))
                                    : kUnranked;
          *out++ = {cost, a, b};
          ++top[cost >> 21];
        }
      }
      chunk_ranks_[chunk] = static_cast<uint32_t>(out - first);
    });
    // Each run moves down (its place is at or before its start), in order.
    size_t at = 0;
    for (size_t c = 0; c < chunks; ++c) {
      const size_t n = chunk_ranks_[c];
      std::copy_n(ranked_.begin() + static_cast<std::ptrdiff_t>(3 * c * kChunk), n,
                  ranked_.begin() + static_cast<std::ptrdiff_t>(at));
      at += n;
    }
    ranked_.resize(at);
    top_.fill(0);
    for (const auto& top : tops)
      for (size_t i = 0; i < top.size(); ++i) top_[i] += top[i];
  }

  // Only the cheapest share of the edges is open to a pass, so that a collapse never waits
  // behind a costlier one for long (a global heap would order them all). Puts at least
  // that share, cheapest first, at the front of ranks_: the ranks whose top 11 bits reach
  // the share's are gathered and only they are sorted. Returns the share's size.
  size_t openRanks() {
    const size_t ranked = ranked_.size() - top_[kUnranked >> 21];
    const size_t open = std::min(ranked, std::max<size_t>(1, static_cast<size_t>(ranked * kOpenShare)));
    uint32_t last = 0;
    for (size_t sum = 0; last < top_.size() && (sum += top_[last]) < open;) ++last;
    ranks_.clear();
    for (const Rank& r : ranked_)
      if ((r.cost >> 21) <= last && r.cost != kUnranked) ranks_.push_back(r);
    sortRanks(ranks_, scratch_);
    DCHECK_GE(ranks_.size(), open);
    return open;
  }

  // The placement and cost of collapsing edge (a, b); false if the boundary forbids it.
  bool best(uint32_t a, uint32_t b, Candidate& c) const {
    const bool ba = boundary_[a], bb = boundary_[b];
    if (ba && bb && sharedTriangles(a, b) != 1) return false;  // would pinch the surface between two boundaries
    if (ba && bb && lock_border_) return false;                // would move or remove a border vertex
    Quadric q = q_[a];
    q += q_[b];
    if (ba != bb) {  // an interior vertex may only slide onto a boundary one
      c = ba ? Candidate{q(p_[a]), a, b, p_[a]} : Candidate{q(p_[b]), b, a, p_[b]};
      return true;
    }
    glm::dvec3 x;
    double qx;
    const glm::dvec3 mid = 0.5 * (p_[a] + p_[b]);
    // The minimizer, unless the quadric is flat or it lands far from the edge.
    if (q.minimizer(x, qx) && glm::dot(x - mid, x - mid) <= glm::dot(p_[a] - p_[b], p_[a] - p_[b])) {
      c = {qx, b, a, x};
    } else {
      const double qa = q(p_[a]), qb = q(p_[b]), qm = q(mid);
      if (qm <= qa && qm <= qb)
        c = {qm, b, a, mid};
      else if (qa <= qb)
        c = {qa, a, b, p_[a]};
      else
        c = {qb, b, a, p_[b]};
    }
    c.cost = std::max(c.cost, 0.0);
    return true;
  }

  // The link condition (the vertices next to both ends are exactly the edge's opposite
  // corners, and no edge joins those corners in both ends' links) and no triangle around the
  // edge turned over or flattened. One pass over each end's fan (the fans' triangles are
  // the misses): a's stamps its neighbours and tests its staying triangles, b's counts the
  // common neighbours and tests its own; each staying triangle's two far corners are kept
  // for the edge part, decided once the opposite corners are known.
  bool legal(const Candidate& c) const {
    const uint32_t a = c.keep, b = c.remove;
    if (++stamp_ == UINT32_MAX) std::fill(mark_.begin(), mark_.end(), 0), stamp_ = 1;
    // The far corners of each end's staying triangles, (smaller << 32 | larger): on the
    // stack for fans of up to 32 (a vector's checks cost 2.5% of the simplifier's time),
    // the rest in far_.
    constexpr uint32_t kFan = 32;
    uint64_t far[2][kFan];
    uint32_t far_count[2] = {0, 0};
    far_[0].clear(), far_[1].clear();
    auto keepFar = [&](int side, const glm::uvec3& t, uint32_t end) {
      const uint32_t x = t.x == end ? t.y : t.x, y = t.z == end ? t.y : t.z;
      const uint64_t key = uint64_t(std::min(x, y)) << 32 | std::max(x, y);
      if (far_count[side] < kFan)
        far[side][far_count[side]++] = key;
      else
        far_[side].push_back(key);
    };
    auto hasFar = [&](int side, uint64_t key) {
      return std::find(far[side], far[side] + far_count[side], key) != far[side] + far_count[side] ||
             std::find(far_[side].begin(), far_[side].end(), key) != far_[side].end();
    };
    for (uint32_t i = start_[a]; i < start_[a + 1]; ++i) {
      const glm::uvec3 t = t_[around_[i]];
      if (t.x == t.y) continue;
      for (int k = 0; k < 3; ++k)
        if (t[k] != a) mark_[t[k]] = stamp_;
      if (t.x == b || t.y == b || t.z == b) continue;  // goes with the edge
      if (turnsOver(t, a, b, c.position)) return false;
      keepFar(0, t, a);
    }
    int shared = 0;
    size_t both = 0;
    uint32_t opposite[2] = {UINT32_MAX, UINT32_MAX};  // the corners across the edge
    for (uint32_t i = start_[b]; i < start_[b + 1]; ++i) {
      const glm::uvec3 t = t_[around_[i]];
      if (t.x == t.y) continue;
      const bool has_a = t.x == a || t.y == a || t.z == a;
      if (has_a) {
        if (shared < 2) opposite[shared] = t.x != a && t.x != b ? t.x : t.y != a && t.y != b ? t.y : t.z;
        ++shared;
      }
      for (int k = 0; k < 3; ++k) {
        const uint32_t v = t[k];
        if (v == a || v == b || mark_[v] != stamp_) continue;
        mark_[v] = stamp_ - 1;  // count each common neighbour once (stamps only grow)
        ++both;
      }
      if (has_a) continue;
      if (turnsOver(t, a, b, c.position)) return false;
      keepFar(1, t, b);
    }
    if (shared == 0 || both != static_cast<size_t>(shared)) return false;
    if (shared != 2) return true;
    // Triangles acd and bcd, an edge between the two opposite corners c, d in both ends'
    // links, mean the four vertices close a tetrahedron, which the collapse would flatten
    // into two copies of one triangle.
    const uint64_t cd = uint64_t(std::min(opposite[0], opposite[1])) << 32 | std::max(opposite[0], opposite[1]);
    return !(hasFar(0, cd) && hasFar(1, cd));
  }

  // Whether triangle t, which stays, turns by 90 degrees or more (cos > 1e-6, squared) or
  // flattens when a and b move to `to`.
  bool turnsOver(const glm::uvec3& t, uint32_t a, uint32_t b, glm::dvec3 to) const {
    glm::dvec3 q[3];
    for (int k = 0; k < 3; ++k) q[k] = (t[k] == a || t[k] == b) ? to : p_[t[k]];
    const glm::dvec3 before = glm::cross(p_[t.y] - p_[t.x], p_[t.z] - p_[t.x]),
                     after = glm::cross(q[1] - q[0], q[2] - q[0]);
    const double turn = glm::dot(before, after);
    return !(turn > 0 && turn * turn > 1e-12 * glm::dot(before, before) * glm::dot(after, after));
  }

  void collapse(const Candidate& c) {
    const uint32_t a = c.keep, b = c.remove;
    DCHECK_NE(a, b);
    DCHECK(!touched_[a] && !touched_[b]);  // legal() ran on the adjacency as it is
    // a's adjacency list now misses b's triangles: a sits out the rest of the pass.
    touched_[a] = touched_[b] = 1;
    for (uint32_t i = start_[b]; i < start_[b + 1]; ++i) {
      glm::uvec3& t = t_[around_[i]];
      if (t.x == t.y) continue;
      if (t.x == a || t.y == a || t.z == a) {
        t = glm::uvec3(0, 0, 0);  // removed
        DCHECK_GT(live_, 0u);
        --live_;
      } else {
        for (int k = 0; k < 3; ++k)
          if (t[k] == b) t[k] = a;
      }
    }
    p_[a] = c.position;
    q_[a] += q_[b];
  }

  std::vector<glm::dvec3> p_;
  std::vector<glm::uvec3> t_;
  std::vector<Quadric> q_;
  size_t live_ = 0;
  double rank_scale_ = 1;  // costs times this rank in float without underflow or overflow
  std::vector<uint32_t> start_, around_, fill_;
  bool lock_border_ = false;
  std::vector<uint8_t> boundary_, touched_;
  std::vector<Rank> ranked_, ranks_, scratch_;  // every edge's, the open share's, the sort's
  std::vector<uint32_t> chunk_ranks_;           // rankEdges(): each chunk's ranks
  std::array<uint32_t, 1 << 11> top_{};
  mutable std::vector<uint32_t> mark_;
  mutable std::vector<uint64_t> far_[2];  // legal()'s far corners past a fan's 32nd triangle
  mutable uint32_t stamp_ = 1;
};

}  // namespace

std::vector<Mesh> simplifyQuadricChain(const Mesh& welded, const std::vector<size_t>& targets,
                                       const ProgressFn& progress, bool lock_border) {
  checkMesh(welded);
  std::vector<Mesh> levels;
  QuadricCollapse s(welded, lock_border);
  size_t before = s.live();
  for (size_t i = 0; i < targets.size(); ++i) {
    const bool reached = s.simplifyTo(targets[i]);
    if (s.live() < before) levels.push_back(s.mesh());
    reportProgress(progress, double(i + 1) / targets.size());
    if (!reached || s.live() == before) break;
    before = s.live();
  }
  return levels;
}

}  // namespace aplod
