// Diffuse textures read with OpenImageIO (PNG, JPEG, EXR, TIFF, ...), decoded to linear RGB.
#pragma once

#include <string>

#include "mesh/mesh.h"
#include "util/result.h"

namespace aplod {

// Integer-encoded images (8/16-bit) are sRGB and decoded; float images are linear.
// Grey images are expanded to RGB; alpha is dropped.
Result<Texture> loadTexture(const std::string& path);

inline constexpr int kMaxTextureSize = 16384;

}  // namespace aplod
