// The LOD renderer's map sampler: an LOD's maps in memory (every MIP level, as floats) and
// the filters that integrate them over a pixel's footprint in UV. Every channel is
// premultiplied by coverage (DESIGN 4.2), so each filter is a plain weighted sum of texels.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <glm/vec2.hpp>

#include "asset/asset_folder.h"
#include "asset/map_file.h"
#include "prefilter/texel_moments.h"
#include "util/result.h"

namespace aplod {

// How the maps are filtered over a pixel's footprint (an ellipse in UV with axes from the
// ray differentials): Trilinear, one probe at the MIP level of the longer axis (blurs along
// the shorter one); Anisotropic, up to kMaxAnisotropy trilinear probes spread along the
// longer axis at the level of the shorter (or longer / kMaxAnisotropy). Either backs off to
// a finer MIP level where the coarser one's bilinear taps would mix charts (texels that are
// neighbours in the atlas only, not on the surface): a footprint near a chart border is
// under-filtered rather than wrong.
// Box: a grid of trilinear probes over the pixel's parallelogram (2 across the shorter
// side, 2 per minor length along the longer), each at the level of its cell: the box
// filter of the reference, at 4 to 64 probes.
enum class MapFilter { Trilinear, Anisotropic, Box };
inline constexpr int kMaxAnisotropy = 16;

// Where `filter` probes a footprint (derivatives in UV per pixel) of a map of level-0
// `size` texels: each probe a trilinear lookup at uv, at MIP level `level` (fractional),
// times `weight` (the weights sum to 1).
struct FilterProbe {
  glm::dvec2 uv;
  double level = 0, weight = 1;
};
void footprintProbes(MapFilter filter, glm::dvec2 uv, glm::dvec2 duv_dx, glm::dvec2 duv_dy, glm::dvec2 size,
                     std::vector<FilterProbe>& probes);

class MapSampler {
 public:
  // The maps of asset lod `index`, read from the asset folder (errors name the file), over
  // its mesh's atlas. An LOD without maps gives a sampler of none.
  static Result<MapSampler> load(const Asset& asset, int index);

  const MapSet& maps() const { return maps_; }
  size_t mapBytes() const { return map_bytes_; }  // level-0 bytes of the maps, as stored
  int azimuths() const { return azimuths_; }

  // Every map filtered over the footprint at uv (derivatives in UV per pixel) into `out`,
  // which gets what the maps hold (zero coverage where none).
  void filter(MapFilter filter, glm::dvec2 uv, glm::dvec2 duv_dx, glm::dvec2 duv_dy, TexelMoments& out) const;

 private:
  // fn(level, x, y, weight) for each tap of one trilinear probe: at its level (fractional;
  // lowered to the finest level whose taps all lie in one chart), times its weight (a texel
  // may come twice).
  template <class Fn>
  void forEachTap(const FilterProbe& probe, Fn&& fn) const;
  // Whether the bilinear taps of level `level` at uv hold texels of one chart only.
  bool oneChart(int level, glm::dvec2 uv) const;
  struct ChartLevel;
  // The same for the 2 x 2 texels of `c` from (ix, iy), any of them outside it.
  static bool oneChartAt(const ChartLevel& c, int ix, int iy);
  // Labels every texel of every MIP level of the atlas with the chart whose triangles
  // cover it or whose gutter (`gutter` texels wide at level 0) it is in: -1 none, -2 more
  // than one.
  void labelCharts(const Mesh& mesh, int width, int height, int levels, int gutter);

  MapSet maps_ = MapSet::none();
  // Every map of a MIP level in one array, texel by texel: a texel's channels of every map
  // side by side (map k's at offset_[k]), `stride_` floats a texel with nothing between
  // texels, so that a tap reads one run of memory for all the maps, 4 lanes at a time
  // (lanes() of them: the last one's floats past the texel are the next texel's, summed
  // into lanes no map reads; 3 zero floats end the array).
  struct Level {
    int width = 0, height = 0;
    std::vector<float> texels;
  };
  std::vector<Level> levels_;               // level 0 first; empty without maps
  static constexpr size_t kMaxLevels = 32;  // 2^31 texels a side
  static constexpr int kMaxStride = 128;    // floats of a tap's lanes; 97 at most: every map with 32 horizon azimuths
  std::array<int, kMapKindCount> offset_{};
  int stride_ = 0;
  int lanes() const { return (stride_ + 3) / 4; }
  size_t map_bytes_ = 0;
  int azimuths_ = kDefaultHorizonAzimuths;
  struct ChartLevel {
    int width = 0, height = 0;
    std::vector<int32_t> id;
    // Whether the 2 x 2 texels from (x, y) to (x + 1, y + 1) (those inside the level) hold
    // one chart's texels at most: oneChart's answer at a glance, 1 or 0 per texel.
    std::vector<uint8_t> one;
  };
  std::vector<ChartLevel> charts_;  // per MIP level of the maps
};

}  // namespace aplod
