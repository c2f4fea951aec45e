// Diffuse textures read with OpenImageIO (PNG, JPEG, EXR, TIFF, ...), decoded to linear RGB.
#pragma once

#include <string>
#include <vector>

#include "mesh/mesh.h"
#include "util/result.h"

namespace aplod {

// What a texture's texels are: a colour (integer-encoded images, 8/16-bit, are sRGB and
// decoded; float images are linear; grey is expanded to RGB; alpha is dropped), or the
// vectors of a tangent-space normal map (integer images decoded as 2 c - 1, float images
// taken as the vectors; a grey image, a height map, is refused, as is one whose mean z is
// not clearly positive: an object-space map).
// Or linear values (a roughness or metalness map): every channel as stored, in [0, 1].
enum class TextureData { Color, Normal, Linear };
Result<Texture> loadTexture(const std::string& path, TextureData data = TextureData::Color);

// A tangent-space normal map's texels from an image's, each channel in [0, 1] (integer
// encodings) or as stored (float), checked as loadTexture checks them; `what` names the
// image in errors.
Result<void> decodeNormalTexels(std::vector<glm::vec3>& texels, bool floating, const std::string& what);

inline constexpr int kMaxTextureSize = 16384;

}  // namespace aplod
