#include "asset/map_file.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <OpenImageIO/imageio.h>

#include "util/check.h"
#include "util/file_io.h"

namespace aplod {

MapLevel reduceLevel(const MapLevel& in) {
  MapLevel out;
  out.width = std::max(1, in.width / 2);
  out.height = std::max(1, in.height / 2);
  out.channels = in.channels;
  out.texels.resize(static_cast<size_t>(out.width) * out.height * out.channels);
  const int fx = in.width > 1 ? 2 : 1, fy = in.height > 1 ? 2 : 1;
  const double scale = 1.0 / (fx * fy);
  std::vector<double> sum(static_cast<size_t>(in.channels));
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x) {
      std::fill(sum.begin(), sum.end(), 0.0);
      for (int dy = 0; dy < fy; ++dy)
        for (int dx = 0; dx < fx; ++dx) {
          const float* t = in.texel(fx * x + dx, fy * y + dy);
          for (int c = 0; c < in.channels; ++c) sum[c] += t[c];
        }
      float* o = out.texels.data() + (static_cast<size_t>(y) * out.width + x) * out.channels;
      for (int c = 0; c < in.channels; ++c) o[c] = static_cast<float>(sum[c] * scale);
    }
  return out;
}

std::vector<MapLevel> mipChain(MapLevel level0) {
  std::vector<MapLevel> levels;
  levels.push_back(std::move(level0));
  while (levels.back().width > 1 || levels.back().height > 1) levels.push_back(reduceLevel(levels.back()));
  return levels;
}

namespace {

OIIO::ImageSpec levelSpec(const MapLevel& level, const std::vector<std::string>& names, bool half) {
  OIIO::ImageSpec spec(level.width, level.height, level.channels, half ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::FLOAT);
  spec.channelnames = names;
  spec.alpha_channel = -1;                  // coverage is not an alpha to unpremultiply by
  spec.tile_width = spec.tile_height = 64;  // the same on every level, as OpenEXR requires
  spec.attribute("compression", "zip");
  spec.attribute("openexr:levelmode", 1);  // MIPMAP_LEVELS, rounded down
  spec.attribute("textureformat", "Plain Texture");
  spec.attribute("wrapmodes", "black,black");  // outside the atlas nothing is covered
  spec.attribute("DateTime", "");  // else the writer stamps the time: the same bake must give the same bytes
  spec.attribute("openexr:lineOrder", "increasingY");
  spec.attribute("Software", "aplod");
  return spec;
}

}  // namespace

Result<void> writeMapFile(const std::string& path, const std::vector<MapLevel>& levels,
                          const std::vector<std::string>& names, bool half) {
  CHECK(!levels.empty());
  CHECK_EQ(static_cast<int>(names.size()), levels.front().channels);
  // The bake's sums are finite (their inputs are: the readers refuse anything else), so a
  // non-finite texel here is a bug, never written into a file.
  for (const MapLevel& level : levels)
    for (float v : level.texels) CHECK(std::isfinite(v));
  return writeThroughTemporary(path, [&](const std::string& temp) -> Result<void> {
    auto out = OIIO::ImageOutput::create(temp);
    if (!out) return fileError(path, "cannot create an OpenEXR writer: " + OIIO::geterror());
    if (!out->supports("mipmap") || !out->supports("tiles"))
      return fileError(path, "the OpenEXR writer cannot write tiled MIP maps");
    auto fail = [&](const std::string& what) {
      out->close();
      return fileError(path, what);
    };
    for (size_t i = 0; i < levels.size(); ++i) {
      const OIIO::ImageSpec spec = levelSpec(levels[i], names, half);
      const bool opened = i == 0 ? out->open(temp, spec, OIIO::ImageOutput::Create)
                                 : out->open(temp, spec, OIIO::ImageOutput::AppendMIPLevel);
      if (!opened) return fail("cannot write MIP level " + std::to_string(i) + ": " + out->geterror());
      if (!out->write_image(OIIO::TypeDesc::FLOAT, levels[i].texels.data()))
        return fail("cannot write MIP level " + std::to_string(i) + ": " + out->geterror());
    }
    if (!out->close()) return fileError(path, "cannot finish the file: " + out->geterror());
    return {};
  });
}

Result<MapFile> readMapFile(const std::string& path, const std::vector<std::string>& channels) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) return fileError(path, "cannot read the map: " + OIIO::geterror());
  const std::vector<std::string> stored = in->spec().channelnames;
  // where[c]: the file's channel that holds channels[c].
  std::vector<int> where;
  for (const std::string& name : channels) {
    const auto it = std::find(stored.begin(), stored.end(), name);
    if (it == stored.end()) return fileError(path, "has no channel \"" + name + "\"");
    where.push_back(static_cast<int>(it - stored.begin()));
  }
  if (stored.size() != channels.size())
    return fileError(
        path, "has " + std::to_string(stored.size()) + " channels, " + std::to_string(channels.size()) + " expected");
  MapFile file;
  file.channels = channels;
  file.half = in->spec().format == OIIO::TypeDesc::HALF;
  std::vector<float> raw;
  for (int level = 0; in->seek_subimage(0, level); ++level) {
    const OIIO::ImageSpec& spec = in->spec();
    if (spec.nchannels != static_cast<int>(stored.size()))
      return fileError(path, "MIP levels with different channel counts");
    MapLevel m{spec.width, spec.height, spec.nchannels, {}};
    const size_t texels = static_cast<size_t>(m.width) * m.height;
    raw.resize(texels * m.channels);
    if (!in->read_image(0, level, 0, m.channels, OIIO::TypeDesc::FLOAT, raw.data()))
      return fileError(path, "cannot read MIP level " + std::to_string(level) + ": " + in->geterror());
    m.texels.resize(raw.size());
    for (size_t t = 0; t < texels; ++t)
      for (int c = 0; c < m.channels; ++c) {
        const float v = raw[t * m.channels + where[c]];
        if (!std::isfinite(v))
          return fileError(path, "MIP level " + std::to_string(level) + " holds a value that is not finite");
        m.texels[t * m.channels + c] = v;
      }
    file.levels.push_back(std::move(m));
  }
  if (file.levels.empty()) return fileError(path, "holds no image");
  return file;
}

}  // namespace aplod
