#include "mesh/texture.h"

#include <algorithm>
#include <cmath>

#include <OpenImageIO/imageio.h>
#include <glm/common.hpp>

#include "prefilter/color.h"
#include "util/file_io.h"
#include "util/memory.h"

namespace aplod {

Result<void> decodeNormalTexels(std::vector<glm::vec3>& texels, bool floating, const std::string& what) {
  double mean_z = 0;
  for (glm::vec3& t : texels) {
    if (!floating) t = 2.0f * t - 1.0f;
    mean_z += t.z;
  }
  if (!texels.empty()) mean_z /= double(texels.size());
  // A tangent-space map's vectors point out of the surface: z near 1 on flat parts.
  if (!(mean_z > 0.25))
    return fileError(what, "not a tangent-space normal map (the mean of its z is " + std::to_string(mean_z) +
                               "; an object-space map or a height map?)");
  return {};
}

uint64_t textureBytes(const Mesh& mesh) {
  std::vector<const Texture*> seen;
  uint64_t bytes = 0;
  auto add = [&](const std::shared_ptr<const Texture>& t) {
    if (!t || std::find(seen.begin(), seen.end(), t.get()) != seen.end()) return;
    seen.push_back(t.get());
    bytes += t->texels.size() * kTexelBytes;
  };
  auto addAll = [&](const std::shared_ptr<const Texture>& base, const NormalMap& normal, const MaterialMaps& maps) {
    add(base), add(normal.texture), add(maps.roughness), add(maps.metallic);
  };
  addAll(mesh.texture, mesh.normal_map, mesh.material_maps);
  for (const SurfaceMaterial& m : mesh.materials) addAll(m.texture, m.normal_map, m.maps);
  return bytes;
}

Result<void> TextureBudget::reserve(const std::string& path, int width, int height, int channels) {
  const uint64_t texels = uint64_t(std::max(0, width)) * uint64_t(std::max(0, height));
  const uint64_t decode = texels * (4 * uint64_t(std::max(1, channels)) + kTexelBytes);
  if (limit > 0 && held + decode > limit)
    return fileError(path, "decoding this " + std::to_string(width) + "x" + std::to_string(height) +
                               " texture needs about " + memoryText(decode) +
                               (held > 0 ? " beside the " + memoryText(held) + " of the textures before it" : "") +
                               ", over " + memoryLimitText(limit));
  held += texels * kTexelBytes;
  return {};
}

Result<Texture> loadTexture(const std::string& path, TextureData data, TextureBudget* budget) {
  auto size = regularFileSize(path);
  if (!size) return size.error();
  if (size.value() == 0) return fileError(path, "empty file (0 bytes)");
  auto input = OIIO::ImageInput::open(path);
  if (!input) {
    std::string why = OIIO::geterror();
    if (why.empty()) why = "not an image OpenImageIO can read";
    return fileError(path, why);
  }
  const OIIO::ImageSpec spec = input->spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0 || spec.depth > 1)
    return fileError(path, "not a 2D image");
  if (spec.width > kMaxTextureSize || spec.height > kMaxTextureSize)
    return fileError(path, "texture is " + std::to_string(spec.width) + "x" + std::to_string(spec.height) +
                               ", larger than the supported " + std::to_string(kMaxTextureSize) + " on a side");
  const int channels = spec.nchannels;
  if (budget)
    if (auto ok = budget->reserve(path, spec.width, spec.height, channels); !ok) return ok.error();
  std::vector<float> pixels(static_cast<size_t>(spec.width) * spec.height * channels);
  if (!input->read_image(0, 0, 0, channels, OIIO::TypeDesc::FLOAT, pixels.data())) {
    std::string why = input->geterror();
    return fileError(path, "cannot decode: " + (why.empty() ? std::string("read failed") : why));
  }
  input->close();

  if (data == TextureData::Normal && channels < 3)
    return fileError(path,
                     "a grey image: a height (bump) map, not a normal map; aplod reads tangent-space normal maps");
  const std::string space = spec.get_string_attribute("oiio:ColorSpace");
  const bool linear = spec.format.is_floating_point() || space == "Linear" || space == "linear";
  Texture texture;
  texture.path = path;
  texture.width = spec.width;
  texture.height = spec.height;
  texture.texels.resize(static_cast<size_t>(spec.width) * spec.height);
  for (size_t i = 0; i < texture.texels.size(); ++i) {
    const float* p = &pixels[i * channels];
    glm::vec3 c = channels >= 3 ? glm::vec3(p[0], p[1], p[2]) : glm::vec3(p[0]);
    if (!std::isfinite(c.x) || !std::isfinite(c.y) || !std::isfinite(c.z))
      return fileError(path, "texel " + std::to_string(i) + " is not finite");
    if (data == TextureData::Normal)
      texture.texels[i] = c;
    else if (data == TextureData::Linear)
      texture.texels[i] = glm::clamp(c, 0.0f, 1.0f);
    else
      texture.texels[i] = linear ? glm::clamp(c, 0.0f, 1.0f) : srgbToLinear(c);
  }
  if (data == TextureData::Normal)
    if (auto ok = decodeNormalTexels(texture.texels, spec.format.is_floating_point(), path); !ok) return ok.error();
  return texture;
}

}  // namespace aplod
