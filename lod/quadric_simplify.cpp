// aplod's own simplifier: Garland-Heckbert quadric edge collapse with optimal placement,
// boundary constraint quadrics, the link condition and a fold-over guard, run in passes
// over flat arrays instead of a half-edge structure and a global heap.
//
// Based on: Garland, Heckbert. Surface simplification using quadric error metrics. 1997.
//           Kapoulkine. meshoptimizer (the pass structure: sort the candidates, collapse
//           the cheapest, lock what a collapse touched until the next pass).
//
// A pass: build vertex -> triangle adjacency; evaluate one candidate per edge (its cost is
// the summed quadric at the best placement); take the cheapest share of them, in cost
// order, collapsing each whose two ends no earlier collapse of the pass has used, up to
// the triangles still to remove. The adjacency of an untouched vertex stays exact within
// the pass (a collapse rewrites triangles in place; removed ones are skipped), so every
// collapse is checked against the mesh as it is.
#include <algorithm>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <glm/geometric.hpp>

#include "lod/quadric_simplify.h"
#include "util/check.h"

namespace aplod {

// The share of a pass's candidates, cheapest first, that it may collapse.
double kOpenShare = 0.3;  // NOLINT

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

class QuadricCollapse {
 public:
  QuadricCollapse(const Mesh& mesh, bool lock_border)
      : p_(mesh.positions.begin(), mesh.positions.end()), t_(mesh.triangles), q_(p_.size()), lock_border_(lock_border) {
    live_ = t_.size();
    touched_.assign(p_.size(), false);
    survivor_.assign(p_.size(), false);
    mark_.assign(p_.size(), 0);
    buildAdjacency();
    for (const glm::uvec3& t : t_) {
      const glm::dvec3 n = glm::cross(p_[t.y] - p_[t.x], p_[t.z] - p_[t.x]);
      const double twice_area = glm::length(n);
      if (!(twice_area > 0)) continue;
      const Quadric q = Quadric::plane(n / twice_area, -glm::dot(n / twice_area, p_[t.x]), 0.5 * twice_area);
      for (int k = 0; k < 3; ++k) q_[t[k]] += q;
    }
    // Boundary constraints: the plane through each boundary edge perpendicular to its face,
    // weighted by 100 times its squared length (as the OpenMesh module and CGAL do).
    // Boundary vertices stay boundary vertices (an interior one only ever collapses onto
    // one), so they are found once.
    boundary_.assign(p_.size(), false);
    for (size_t f = 0; f < t_.size(); ++f)
      for (int k = 0; k < 3; ++k) {
        const uint32_t a = t_[f][k], b = t_[f][(k + 1) % 3];
        if (sharedTriangles(a, b) != 1) continue;
        boundary_[a] = boundary_[b] = true;
        const glm::dvec3 fn = glm::cross(p_[t_[f].y] - p_[t_[f].x], p_[t_[f].z] - p_[t_[f].x]);
        glm::dvec3 n = glm::cross(p_[b] - p_[a], fn);
        const double len = glm::length(n);
        if (!(len > 0)) continue;
        n /= len;
        const Quadric q = Quadric::plane(n, -glm::dot(n, p_[a]), 100.0 * glm::dot(p_[b] - p_[a], p_[b] - p_[a]));
        q_[a] += q;
        q_[b] += q;
      }
  }

  size_t live() const { return live_; }

  // Collapses down to at most `target` live triangles; false when it stalls first.
  bool simplifyTo(size_t target) {
    while (live_ > target) {
      buildAdjacency();
      // Candidates whose ends no collapse touched keep their cost and placement; those of
      // the edges around the previous pass's survivors are evaluated afresh.
      if (first_pass_) {
        candidates_ = evaluate(nullptr);
        first_pass_ = false;
      } else {
        std::erase_if(candidates_, [&](const Candidate& c) { return touched_[c.keep] || touched_[c.remove]; });
        for (uint32_t v : survivors_) survivor_[v] = true;
        std::vector<Candidate> fresh = evaluate(&survivors_);
        for (uint32_t v : survivors_) survivor_[v] = false;
        candidates_.insert(candidates_.end(), fresh.begin(), fresh.end());
      }
      survivors_.clear();
      std::vector<Candidate>& candidates = candidates_;
      // Only the cheapest share of the candidates is open to this pass, so that a collapse
      // never waits behind a costlier one for long (a global heap would order them all).
      const size_t open =
          std::min(candidates.size(), std::max<size_t>(1, static_cast<size_t>(candidates.size() * kOpenShare)));
      auto cheaper = [](const Candidate& x, const Candidate& y) {
        return x.cost != y.cost ? x.cost < y.cost : x.keep != y.keep ? x.keep < y.keep : x.remove < y.remove;
      };
      std::nth_element(candidates.begin(), candidates.begin() + static_cast<std::ptrdiff_t>(open - 1), candidates.end(),
                       cheaper);
      std::sort(candidates.begin(), candidates.begin() + static_cast<std::ptrdiff_t>(open), cheaper);
      std::fill(touched_.begin(), touched_.end(), false);
      const size_t budget = std::max<size_t>(1, (live_ - target + 1) / 2);
      size_t done = 0;
      for (size_t i = 0; i < open; ++i) {
        const Candidate& c = candidates[i];
        if (done >= budget || live_ <= target) break;
        if (touched_[c.keep] || touched_[c.remove] || !legal(c)) continue;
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
    std::vector<uint32_t> fill(start_.begin(), start_.end() - 1);
    for (uint32_t f = 0; f < t_.size(); ++f)
      if (!removed(f))
        for (int k = 0; k < 3; ++k) around_[fill[t_[f][k]]++] = f;
    for (size_t v = 0; v < p_.size(); ++v) DCHECK_EQ(fill[v], start_[v + 1]);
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

  // One candidate per edge (from its smaller end, or both ends for a boundary edge, which
  // the twin triangle does not list), in parallel over vertices.
  // Candidates of every edge, or (with `around`) of the edges at those vertices, each edge
  // once: from its smaller end, unless only the larger one is in `around`.
  std::vector<Candidate> evaluate(const std::vector<uint32_t>* around) const {
    const size_t n = around ? around->size() : p_.size();
    tbb::enumerable_thread_specific<std::vector<Candidate>> found;
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 2048), [&](const tbb::blocked_range<size_t>& r) {
      std::vector<Candidate>& out = found.local();
      std::vector<uint32_t> seen;
      for (size_t j = r.begin(); j < r.end(); ++j) {
        const uint32_t a = around ? (*around)[j] : static_cast<uint32_t>(j);
        seen.clear();
        for (uint32_t i = start_[a]; i < start_[a + 1]; ++i)
          for (int k = 0; k < 3; ++k) {
            const uint32_t b = t_[around_[i]][k];  // the adjacency is fresh: no removed triangles
            if (b == a || (b < a && (!around || survivor_[b])) || std::find(seen.begin(), seen.end(), b) != seen.end())
              continue;
            seen.push_back(b);
            Candidate c;
            if (best(a, b, c)) out.push_back(c);
          }
      }
    });
    // Thread order varies; the candidates' total order (cost, then ends) makes the result
    // independent of it.
    std::vector<Candidate> all;
    for (auto& v : found) all.insert(all.end(), v.begin(), v.end());
    return all;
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

  // Whether the two triangles of edge (a, b) have opposite corners c, d such that triangles
  // (a, c, d) and (b, c, d) exist too.
  bool closesTetrahedron(uint32_t a, uint32_t b) const {
    uint32_t opposite[2] = {UINT32_MAX, UINT32_MAX};
    int found = 0;
    for (uint32_t i = start_[a]; i < start_[a + 1] && found < 2; ++i) {
      const glm::uvec3 t = t_[around_[i]];
      if (t.x == t.y || !(t.x == b || t.y == b || t.z == b)) continue;
      for (int k = 0; k < 3; ++k)
        if (t[k] != a && t[k] != b) opposite[found++] = t[k];
    }
    if (found != 2) return false;
    auto hasTriangle = [&](uint32_t v) {  // a live triangle of v, c and d
      for (uint32_t i = start_[v]; i < start_[v + 1]; ++i) {
        const glm::uvec3 t = t_[around_[i]];
        int hits = 0;
        for (int k = 0; k < 3; ++k) hits += t[k] == opposite[0] || t[k] == opposite[1];
        if (t.x != t.y && hits == 2) return true;
      }
      return false;
    };
    return hasTriangle(a) && hasTriangle(b);
  }

  // The link condition (the vertices next to both ends are exactly the edge's opposite
  // corners, and no edge joins those corners in both ends' links) and no triangle around the
  // edge turned over or flattened.
  bool legal(const Candidate& c) const {
    const uint32_t a = c.keep, b = c.remove;
    // Stamp the vertices next to a, then count b's neighbours that carry the stamp.
    if (++stamp_ == UINT32_MAX) std::fill(mark_.begin(), mark_.end(), 0), stamp_ = 1;
    for (uint32_t i = start_[a]; i < start_[a + 1]; ++i) {
      const glm::uvec3 t = t_[around_[i]];
      if (t.x == t.y) continue;
      for (int k = 0; k < 3; ++k)
        if (t[k] != a) mark_[t[k]] = stamp_;
    }
    int shared = 0;
    size_t both = 0;
    for (uint32_t i = start_[b]; i < start_[b + 1]; ++i) {
      const glm::uvec3 t = t_[around_[i]];
      if (t.x == t.y) continue;
      shared += t.x == a || t.y == a || t.z == a;
      for (int k = 0; k < 3; ++k) {
        const uint32_t v = t[k];
        if (v == a || v == b || mark_[v] != stamp_) continue;
        mark_[v] = stamp_ - 1;  // count each common neighbour once (stamps only grow)
        ++both;
      }
    }
    if (shared == 0 || both != static_cast<size_t>(shared)) return false;
    // The link condition's edge part: an edge between the two opposite corners c, d in both
    // ends' links (triangles acd and bcd) means the four vertices close a tetrahedron, which
    // the collapse would flatten into two copies of one triangle.
    if (shared == 2 && closesTetrahedron(a, b)) return false;
    // Triangles that stay: their normal may not turn by 90 degrees or more.
    for (uint32_t end : {a, b})
      for (uint32_t i = start_[end]; i < start_[end + 1]; ++i) {
        const glm::uvec3 t = t_[around_[i]];
        if (t.x == t.y || ((t.x == a || t.y == a || t.z == a) && (t.x == b || t.y == b || t.z == b))) continue;
        glm::dvec3 q[3];
        for (int k = 0; k < 3; ++k) q[k] = (t[k] == a || t[k] == b) ? c.position : p_[t[k]];
        const glm::dvec3 before = glm::cross(p_[t.y] - p_[t.x], p_[t.z] - p_[t.x]),
                         after = glm::cross(q[1] - q[0], q[2] - q[0]);
        if (!(glm::dot(before, after) > 1e-6 * glm::length(before) * glm::length(after))) return false;
      }
    return true;
  }

  void collapse(const Candidate& c) {
    const uint32_t a = c.keep, b = c.remove;
    DCHECK_NE(a, b);
    DCHECK(!touched_[a] && !touched_[b]);  // legal() ran on the adjacency as it is
    // a's adjacency list now misses b's triangles: a sits out the rest of the pass.
    touched_[a] = touched_[b] = true;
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
    survivors_.push_back(a);
  }

  std::vector<glm::dvec3> p_;
  std::vector<glm::uvec3> t_;
  std::vector<Quadric> q_;
  size_t live_ = 0;
  std::vector<uint32_t> start_, around_;
  bool lock_border_ = false;
  std::vector<bool> boundary_, touched_, survivor_;
  std::vector<Candidate> candidates_;
  std::vector<uint32_t> survivors_;
  bool first_pass_ = true;
  mutable std::vector<uint32_t> mark_;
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
