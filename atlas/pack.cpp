#include "atlas/pack.h"

#include <algorithm>
#include <cmath>

#include <stb_rect_pack.h>
#include <glm/geometric.hpp>

namespace aplod {

namespace {

// Andrew's monotone chain.
std::vector<glm::dvec2> convexHull(std::vector<glm::dvec2> p) {
  std::sort(p.begin(), p.end(), [](glm::dvec2 a, glm::dvec2 b) { return a.x != b.x ? a.x < b.x : a.y < b.y; });
  if (p.size() < 3) return p;
  std::vector<glm::dvec2> hull(2 * p.size());
  size_t k = 0;
  auto cross = [](glm::dvec2 o, glm::dvec2 a, glm::dvec2 b) {
    return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
  };
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  for (size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], p[i - 1]) <= 0) --k;
    hull[k++] = p[i - 1];
  }
  hull.resize(k - 1);
  return hull;
}

// Turns the chart so that its bounding box is smallest (one side along a hull edge) and
// moves its corner to the origin; returns the box size.
glm::dvec2 orient(Chart& c) {
  const std::vector<glm::dvec2> hull = convexHull(c.uv);
  double best_area = INFINITY, best_angle = 0;
  for (size_t i = 0; i < hull.size(); ++i) {
    const glm::dvec2 e = hull[(i + 1) % hull.size()] - hull[i];
    if (glm::length(e) == 0) continue;
    const double angle = -std::atan2(e.y, e.x), cs = std::cos(angle), sn = std::sin(angle);
    glm::dvec2 lo(INFINITY), hi(-INFINITY);
    for (glm::dvec2 p : hull) {
      const glm::dvec2 r(cs * p.x - sn * p.y, sn * p.x + cs * p.y);
      lo = glm::min(lo, r), hi = glm::max(hi, r);
    }
    const double area = (hi.x - lo.x) * (hi.y - lo.y);
    if (area < best_area) best_area = area, best_angle = angle;
  }
  const double cs = std::cos(best_angle), sn = std::sin(best_angle);
  glm::dvec2 lo(INFINITY), hi(-INFINITY);
  for (glm::dvec2& p : c.uv) {
    p = glm::dvec2(cs * p.x - sn * p.y, sn * p.x + cs * p.y);
    lo = glm::min(lo, p), hi = glm::max(hi, p);
  }
  // Taller than wide packs better in stb's skyline: make every chart so.
  const bool turn = hi.x - lo.x > hi.y - lo.y;
  for (glm::dvec2& p : c.uv) {
    p -= lo;
    if (turn) p = glm::dvec2(p.y, hi.x - lo.x - p.x);
  }
  return turn ? glm::dvec2(hi.y - lo.y, hi.x - lo.x) : hi - lo;
}

// Atlas sides are multiples of this: block-compressed formats (BC, ASTC 4x4) need it, and
// the first two MIP levels then reduce by exact 2 x 2 boxes.
constexpr int kSideMultiple = 4;

int roundUpSide(double x) { return kSideMultiple * static_cast<int>(std::ceil(x / kSideMultiple)); }

// The charts' boxes packed at a texel size into a rectangle.
class Packer {
 public:
  Packer(const std::vector<glm::dvec2>& sizes, int gutter) : sizes_(sizes), gutter_(gutter), rects_(sizes.size()) {}

  // Packs every chart at `t` world units per texel into w x h; true when all fit.
  bool pack(double t, int w, int h) {
    if (!setRects(t, w, h)) return false;
    std::vector<stbrp_node> nodes(static_cast<size_t>(w));
    stbrp_context context;
    stbrp_init_target(&context, w, h, nodes.data(), w);
    return stbrp_pack_rects(&context, rects_.data(), static_cast<int>(rects_.size())) == 1;
  }

  // The height (a multiple of kSideMultiple) that every chart at `t` needs in width w,
  // packed bottom-left by stb's skyline; 0 when more than max_h.
  int heightFor(double t, int w, int max_h) {
    if (!pack(t, w, max_h)) return 0;
    int top = 0;
    for (const stbrp_rect& r : rects_) top = std::max(top, r.y + r.h);
    const int h = roundUpSide(top);
    return h <= max_h ? h : 0;
  }

  // The texels of every box at `t`, gutters included.
  double rectArea(double t) const {
    double a = 0;
    for (const glm::dvec2& size : sizes_) a += boxWidth(size.x, t) * boxWidth(size.y, t);
    return a;
  }

  // The widest box at `t`, in texels.
  double widestBox(double t) const {
    double w = 0;
    for (const glm::dvec2& size : sizes_) w = std::max(w, boxWidth(size.x, t));
    return w;
  }

  // Where chart i went, in texels (its box's corner).
  const stbrp_rect& rect(size_t i) const { return rects_[i]; }

 private:
  double boxWidth(double extent, double t) const { return std::ceil(extent / t) + 1 + 2 * gutter_; }

  bool setRects(double t, int w, int h) {
    for (size_t i = 0; i < sizes_.size(); ++i) {
      const double rw = boxWidth(sizes_[i].x, t), rh = boxWidth(sizes_[i].y, t);
      if (!(rw <= w && rh <= h)) return false;  // also keeps stb from rects it cannot take
      rects_[i].id = static_cast<int>(i);
      rects_[i].w = static_cast<int>(rw);
      rects_[i].h = static_cast<int>(rh);
    }
    return true;
  }

  const std::vector<glm::dvec2>& sizes_;
  int gutter_;
  std::vector<stbrp_rect> rects_;
};

// The smallest rectangle (sides multiples of kSideMultiple, at most max_size) that holds
// every box at `texel`: widths from a third to three times the square side the boxes' area
// needs, each with the height the packer needs there. Zero sides where none fits.
void smallestRectangle(Packer& packer, double texel, int max_size, int& width, int& height) {
  width = height = 0;
  const double side = std::sqrt(packer.rectArea(texel));
  const int lo = roundUpSide(std::max(packer.widestBox(texel), side / 3));
  const int hi = std::min(max_size, roundUpSide(3 * side));
  double best = INFINITY;
  int last = 0;
  for (int step = 0; step <= 32; ++step) {
    const int w = std::min(hi, roundUpSide(lo * std::pow(double(hi) / lo, step / 32.0)));
    if (w == last || w < lo) continue;
    last = w;
    const int h = packer.heightFor(texel, w, max_size);
    if (h == 0 || !packer.pack(texel, w, h)) continue;
    const double area = double(w) * h;
    // The smaller area; of equal ones the squarer.
    if (area < best || (area == best && std::abs(w - h) < std::abs(width - height))) {
      best = area;
      width = w, height = h;
    }
  }
}

// The smallest rectangle that holds every box at `texel`, coarsening the texel by 10% at a
// time where even max_size x max_size does not; then the finest texel (up to 2x finer) that
// still fits that rectangle. Leaves the packing of the final texel in `packer`.
void choosePacking(Packer& packer, const AtlasOptions& o, double& texel, AtlasStats& stats) {
  int width = 0, height = 0;
  for (int attempt = 0; attempt < 200 && width == 0; ++attempt) {
    smallestRectangle(packer, texel, o.max_size, width, height);
    if (width == 0) {
      texel *= 1.1;
      stats.capped = true;
    }
  }
  // Rounding the sides up leaves room: use it for finer texels (the largest refinement, up
  // to 2x, that still fits), at no cost in memory.
  if (width > 0) {
    double lo = texel / 2, hi = texel;
    for (int i = 0; i < 10; ++i) {
      const double mid = 0.5 * (lo + hi);
      (packer.pack(mid, width, height) ? hi : lo) = mid;
    }
    texel = hi;
    packer.pack(texel, width, height);
  }
  stats.width = width;
  stats.height = height;
  stats.texel_size = texel;
}

}  // namespace

void packCharts(std::vector<Chart>& charts, const std::vector<double>& area, const AtlasOptions& o, Mesh& mesh,
                AtlasStats& stats, std::vector<uint32_t>* chart_of_face) {
  const size_t nf = mesh.triangles.size();
  // Pack at the asked texel size in the smallest rectangle; if even max_size is too small,
  // coarsen the texel until it fits.
  std::vector<glm::dvec2> sizes;
  double total_area = 0;
  for (Chart& c : charts) {
    sizes.push_back(orient(c));
    for (size_t i = 0; i < c.local.size(); ++i) total_area += area[c.faces[i]];
  }
  double texel = o.texel_size > 0 ? o.texel_size : std::sqrt(total_area) / 256;
  Packer packer(sizes, o.gutter);
  // Charts alone cannot be larger than the largest atlas: start no finer than that.
  const double finest = std::sqrt(total_area) / o.max_size;
  if (texel < finest) {
    texel = finest;
    stats.capped = true;
  }
  choosePacking(packer, o, texel, stats);
  const int width = stats.width, height = stats.height;
  double chart_texels = 0;
  for (size_t i = 0; i < charts.size(); ++i) {
    const Chart& c = charts[i];
    const stbrp_rect& r = packer.rect(i);
    const glm::dvec2 origin(r.x + o.gutter + 0.5, r.y + o.gutter + 0.5);
    for (size_t j = 0; j < c.local.size(); ++j) {
      const uint32_t f = c.faces[j];
      for (int k = 0; k < 3; ++k) {
        const glm::dvec2 texels = origin + c.uv[c.local[j][k]] / texel;
        mesh.corner_uvs[3 * f + k] = glm::vec2(texels / glm::dvec2(width, height));
      }
      chart_texels += area[f] / (texel * texel);
      if (chart_of_face) {
        chart_of_face->resize(nf);
        (*chart_of_face)[f] = static_cast<uint32_t>(i);
      }
    }
  }
  stats.packing_efficiency = width > 0 ? chart_texels / (double(width) * height) : 0;
}

}  // namespace aplod
