// Image files: float OpenEXR for the sweep's cached references, 8-bit sRGB PNG for the
// report's strips and the viewer's screenshots. Written through a temporary file and a
// rename, like every output.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "util/image.h"
#include "util/result.h"

namespace aplod {

// An Image as RGBA float OpenEXR (A = coverage), with `attributes` (name -> number) in
// the header under "aplod:NAME".
Result<void> writeImageExr(const std::string& path, const Image& image,
                           const std::map<std::string, double>& attributes);
struct ImageFile {
  Image image;
  std::map<std::string, double> attributes;
};
// Reads what writeImageExr wrote; `attributes` lists the names to fetch (an error if absent).
Result<ImageFile> readImageExr(const std::string& path, const std::vector<std::string>& attributes);

// 8-bit RGB PNG of `rgb` (width * height, already display-encoded values in [0, 1]).
Result<void> writePng(const std::string& path, int width, int height, const std::vector<float>& rgb);

// An 8-bit PNG of `channels` (1 to 4) interleaved bytes per pixel, row 0 at the top, as
// the file's bytes (for a glTF bufferView). Deterministic: no time stamp.
Result<std::string> encodePng(int width, int height, int channels, const std::vector<unsigned char>& pixels);
// Decodes a PNG from memory into 8-bit `channels` per pixel (what encodePng wrote).
struct DecodedPng {
  int width = 0, height = 0, channels = 0;
  std::vector<unsigned char> pixels;
};
Result<DecodedPng> decodePng(const std::string& bytes);
// An image file's bytes, PNG, JPEG or BMP (told by their first bytes), decoded by
// OpenImageIO (libpng, libjpeg) into its channels as stored, 8 or 16 bits each (native byte
// order); anything else is refused by name. For images inside other files (glTF's), in
// place of stb_image, whose PNG decoder a crafted file overflows (fuzz_gltf).
struct DecodedImage {
  int width = 0, height = 0, channels = 0, bits = 8;
  std::vector<unsigned char> bytes;
};
// `before`, where given, sees the header's size and channels before any texel is decoded,
// and its error stops the decode.
Result<DecodedImage> decodeImageBytes(
    std::string_view bytes, const std::function<Result<void>(int width, int height, int channels)>& before = {});

// Display encodings for the report: linear radiance times `exposure`, clamped, sRGB-
// encoded; and a heat map (black, red, yellow, white as value goes 0, 1/3, 2/3, 1).
float srgbEncode(float linear);
glm::vec3 heatColor(double value);

// OpenImageIO keeps its own thread pool; this caps it (pitfall: oversubscription with TBB).
void setImageThreads(int threads);

}  // namespace aplod
