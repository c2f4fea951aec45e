// KTX 2.0 files of 8-bit RGBA textures with every MIP level given, uncompressed: what
// `aplod export --ktx2` writes beside the GLB, so that an engine samples the MIP levels
// made from the moments instead of the 2x2 averages it would make itself.
//
// Based on: Khronos. KTX File Format Specification, version 2.0 (sections 3, 4: the
//           header, the level index, the data format descriptor). 2021.
//           Khronos. Data Format Specification 1.3, section 5 (the basic descriptor block).
#pragma once

#include <string>
#include <vector>

#include "gltf/gltf_textures.h"

namespace aplod {

// VK_FORMAT_R8G8B8A8_UNORM and VK_FORMAT_R8G8B8A8_SRGB.
inline constexpr unsigned kVkFormatR8G8B8A8Unorm = 37, kVkFormatR8G8B8A8Srgb = 43;

// `levels` from level 0 down, each max(1, w >> k) x max(1, h >> k) of the first, with 3
// or 4 channels (RGB gets alpha 255); `srgb` says the colour channels are sRGB-encoded.
// The file stores them smallest first, as the specification requires, with no
// supercompression and a KTXwriter key naming `writer`.
std::string encodeKtx2(const std::vector<GltfImage>& levels, bool srgb, const std::string& writer);

}  // namespace aplod
