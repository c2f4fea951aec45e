#include "verify/reference_cache.h"

#include <filesystem>
#include <sstream>

#include "util/format.h"
#include "util/image_io.h"
#include "util/sha256.h"

namespace aplod {

namespace {

// Bumped whenever the reference renderer's output changes: older cache entries then miss.
constexpr int kReferenceVersion = 3;

}  // namespace

std::string ReferenceCache::key(const std::string& mesh_hash, const Material& m, const Camera& c, const Angles& view,
                                const Angles& light, double size_px, int spp_key) {
  std::ostringstream s;
  s << "aplod-reference-" << kReferenceVersion << "|" << mesh_hash << "|material " << floatText(m.base_color.r) << ' '
    << floatText(m.base_color.g) << ' ' << floatText(m.base_color.b) << ' ' << floatText(m.roughness) << ' '
    << floatText(m.metallic) << "|view " << floatText(view.azimuth) << ' ' << floatText(view.elevation) << "|size "
    << floatText(size_px) << "|frame " << c.frame << " window " << c.x0 << ' ' << c.y0 << ' ' << c.width << ' '
    << c.height << "|light " << floatText(light.azimuth) << ' ' << floatText(light.elevation) << "|spp " << spp_key;
  return sha256Hex(s.str()).substr(0, 32);
}

std::string ReferenceCache::path(const std::string& key) const {
  return (std::filesystem::path(folder_) / ("ref-" + key + ".exr")).string();
}

std::optional<ReferenceRender> ReferenceCache::find(const std::string& key, const Camera& camera) const {
  std::error_code ec;
  const std::string file_path = path(key);
  if (!std::filesystem::exists(file_path, ec)) return std::nullopt;
  auto file = readImageExr(file_path, {"noise_floor", "ms", "spp"});
  if (!file || file.value().image.width != camera.width || file.value().image.height != camera.height)
    return std::nullopt;
  ReferenceRender ref;
  ref.image = std::move(file.value().image);
  ref.noise_floor = file.value().attributes["noise_floor"];
  ref.ms = file.value().attributes["ms"];
  ref.spp = static_cast<int>(file.value().attributes["spp"]);
  return ref;
}

Result<void> ReferenceCache::store(const std::string& key, const ReferenceRender& ref) const {
  return writeImageExr(path(key), ref.image, {{"noise_floor", ref.noise_floor}, {"ms", ref.ms}, {"spp", ref.spp}});
}

}  // namespace aplod
