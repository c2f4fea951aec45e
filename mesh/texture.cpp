#include "mesh/texture.h"

#include <cmath>

#include <OpenImageIO/imageio.h>
#include <glm/common.hpp>

#include "prefilter/color.h"
#include "util/file_io.h"

namespace aplod {

Result<Texture> loadTexture(const std::string& path) {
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
  std::vector<float> pixels(static_cast<size_t>(spec.width) * spec.height * channels);
  if (!input->read_image(0, 0, 0, channels, OIIO::TypeDesc::FLOAT, pixels.data())) {
    std::string why = input->geterror();
    return fileError(path, "cannot decode: " + (why.empty() ? std::string("read failed") : why));
  }
  input->close();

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
    texture.texels[i] = linear ? glm::clamp(c, 0.0f, 1.0f) : srgbToLinear(c);
  }
  return texture;
}

}  // namespace aplod
