#include "asset/map_file.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include "util/check.h"
#include "util/file_io.h"

namespace aplod {

namespace {

// The weights of the texels of a side n in each texel of the side m = max(1, n / 2):
// (first texel, its weights), the overlaps of [x n / m, (x + 1) n / m] with each texel.
struct BoxTaps {
  int first = 0;
  std::vector<double> weights;
};

std::vector<BoxTaps> boxTaps(int n, int m) {
  std::vector<BoxTaps> taps(static_cast<size_t>(m));
  const double span = double(n) / m;
  for (int x = 0; x < m; ++x) {
    const double lo = x * span, hi = (x + 1) * span;
    BoxTaps& t = taps[static_cast<size_t>(x)];
    t.first = static_cast<int>(std::floor(lo));
    for (int i = t.first; i < n && i < hi; ++i) {
      const double overlap = std::min(hi, i + 1.0) - std::max(lo, double(i));
      if (overlap > 0) t.weights.push_back(overlap / span);
    }
  }
  return taps;
}

}  // namespace

MapLevel reduceLevel(const MapLevel& in) {
  MapLevel out;
  out.width = std::max(1, in.width / 2);
  out.height = std::max(1, in.height / 2);
  out.channels = in.channels;
  out.texels.resize(static_cast<size_t>(out.width) * out.height * out.channels);
  const std::vector<BoxTaps> tx = boxTaps(in.width, out.width), ty = boxTaps(in.height, out.height);
  std::vector<double> sum(static_cast<size_t>(in.channels));
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x) {
      std::fill(sum.begin(), sum.end(), 0.0);
      const BoxTaps &bx = tx[static_cast<size_t>(x)], &by = ty[static_cast<size_t>(y)];
      for (size_t j = 0; j < by.weights.size(); ++j)
        for (size_t i = 0; i < bx.weights.size(); ++i) {
          const float* t = in.texel(bx.first + static_cast<int>(i), by.first + static_cast<int>(j));
          const double w = bx.weights[i] * by.weights[j];
          for (int c = 0; c < in.channels; ++c) sum[c] += w * t[c];
        }
      float* o = out.texels.data() + (static_cast<size_t>(y) * out.width + x) * out.channels;
      for (int c = 0; c < in.channels; ++c) o[c] = static_cast<float>(sum[c]);
    }
  return out;
}

uint64_t mipChainTexels(int width, int height) {
  uint64_t texels = 0;
  for (int w = std::max(1, width), h = std::max(1, height);; w = std::max(1, w / 2), h = std::max(1, h / 2)) {
    texels += uint64_t(w) * uint64_t(h);
    if (w == 1 && h == 1) break;
  }
  return texels;
}

int mipLevelCount(int width, int height) {
  int levels = 1;
  for (int w = std::max(1, width), h = std::max(1, height); w > 1 || h > 1;
       w = std::max(1, w / 2), h = std::max(1, h / 2))
    ++levels;
  return levels;
}

std::vector<MapLevel> mipChain(MapLevel level0) {
  std::vector<MapLevel> levels;
  levels.push_back(std::move(level0));
  while (levels.back().width > 1 || levels.back().height > 1) levels.push_back(reduceLevel(levels.back()));
  return levels;
}

void convertTexels(std::vector<MapLevel>& levels, int channels, TexelConversion convert) {
  std::vector<float> out(static_cast<size_t>(channels));
  for (MapLevel& level : levels) {
    CHECK_EQ(level.channels, channels);
    for (size_t t = 0; t < level.texels.size(); t += static_cast<size_t>(channels)) {
      convert(&level.texels[t], out.data());
      std::copy(out.begin(), out.end(), level.texels.begin() + static_cast<std::ptrdiff_t>(t));
    }
  }
}

namespace {

OIIO::ImageSpec levelSpec(const MapLevel& level, const std::vector<std::string>& names, const std::vector<bool>& half) {
  const bool all_half = std::all_of(half.begin(), half.end(), [](bool h) { return h; });
  const bool any_half = std::any_of(half.begin(), half.end(), [](bool h) { return h; });
  OIIO::ImageSpec spec(level.width, level.height, level.channels,
                       all_half ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::FLOAT);
  if (any_half && !all_half)
    for (bool h : half) spec.channelformats.push_back(h ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::FLOAT);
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
                          const std::vector<std::string>& names, const std::vector<bool>& half) {
  CHECK(!levels.empty());
  CHECK_EQ(static_cast<int>(names.size()), levels.front().channels);
  CHECK_EQ(half.size(), names.size());
  // The bake's sums are finite (their inputs are: the readers refuse anything else), so a
  // non-finite texel here is a bug, never written into a file.
  for (const MapLevel& level : levels)
    for (float v : level.texels) CHECK(std::isfinite(v));
  // Encoded in memory, then written as one file: OpenEXR 3.1 waits forever in
  // TiledOutputFile::writeTiles when a write of its own fails (a full disk), so it never
  // writes to the disk itself; our write of its bytes fails like any other.
  std::vector<unsigned char> bytes;
  {
    OIIO::Filesystem::IOVecOutput memory(bytes);
    auto out = OIIO::ImageOutput::create("map.exr");
    if (!out) return fileError(path, "cannot create an OpenEXR writer: " + OIIO::geterror());
    if (!out->supports("mipmap") || !out->supports("tiles") || !out->supports("ioproxy"))
      return fileError(path, "the OpenEXR writer cannot write tiled MIP maps into memory");
    auto fail = [&](const std::string& what) {
      out->close();
      return fileError(path, what);
    };
    for (size_t i = 0; i < levels.size(); ++i) {
      const OIIO::ImageSpec spec = levelSpec(levels[i], names, half);
      if (i == 0 && !out->set_ioproxy(&memory)) return fail("the OpenEXR writer takes no memory output");
      const bool opened = i == 0 ? out->open("map.exr", spec, OIIO::ImageOutput::Create)
                                 : out->open("map.exr", spec, OIIO::ImageOutput::AppendMIPLevel);
      if (!opened) return fail("cannot write MIP level " + std::to_string(i) + ": " + out->geterror());
      if (!out->write_image(OIIO::TypeDesc::FLOAT, levels[i].texels.data()))
        return fail("cannot write MIP level " + std::to_string(i) + ": " + out->geterror());
    }
    if (!out->close()) return fileError(path, "cannot finish the file: " + out->geterror());
  }
  return writeFileAtomic(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

Result<MapFile> readMapFile(const std::string& path, const std::vector<std::string>& channels) {
  // OpenImageIO would read a FIFO or a device (/dev/urandom) forever.
  if (auto size = regularFileSize(path); !size) return size.error();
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
  for (size_t c = 0; c < channels.size(); ++c) {
    const OIIO::ImageSpec& spec = in->spec();
    const OIIO::TypeDesc type =
        spec.channelformats.empty() ? spec.format : spec.channelformats[static_cast<size_t>(where[c])];
    file.half.push_back(type == OIIO::TypeDesc::HALF);
  }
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
