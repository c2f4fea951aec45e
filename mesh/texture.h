// Diffuse textures read with OpenImageIO (PNG, JPEG, EXR, TIFF, ...), decoded to linear RGB.
#pragma once

#include <cstdint>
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

// The memory a mesh's textures may take as it loads (--max-memory): each texture is checked
// from its header, before it is decoded, against what the ones before it left. Decoding
// takes its channels as floats and then the RGB texels it keeps (12 bytes a texel).
struct TextureBudget {
  uint64_t limit = 0;  // bytes; 0: no limit
  uint64_t held = 0;   // the texels of the textures loaded so far
  // Counts a width x height texture of `channels`, or says why it does not fit.
  Result<void> reserve(const std::string& path, int width, int height, int channels);
};
inline constexpr uint64_t kTexelBytes = 12;
// The bytes the textures of `mesh` hold (kTexelBytes a texel), each texture once however
// many materials share it: its base colour, normal, roughness and metalness textures.
uint64_t textureBytes(const Mesh& mesh);

Result<Texture> loadTexture(const std::string& path, TextureData data = TextureData::Color,
                            TextureBudget* budget = nullptr);

// A tangent-space normal map's texels from an image's, each channel in [0, 1] (integer
// encodings) or as stored (float), checked as loadTexture checks them; `what` names the
// image in errors.
Result<void> decodeNormalTexels(std::vector<glm::vec3>& texels, bool floating, const std::string& what);

inline constexpr int kMaxTextureSize = 16384;

}  // namespace aplod
