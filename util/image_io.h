// Image files: float OpenEXR for the sweep's cached references, 8-bit sRGB PNG for the
// report's strips and the viewer's screenshots. Written through a temporary file and a
// rename, like every output.
#pragma once

#include <map>
#include <string>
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

// Display encodings for the report: linear radiance times `exposure`, clamped, sRGB-
// encoded; and a heat map (black, red, yellow, white as value goes 0, 1/3, 2/3, 1).
float srgbEncode(float linear);
glm::vec3 heatColor(double value);

// OpenImageIO keeps its own thread pool; this caps it (pitfall: oversubscription with TBB).
void setImageThreads(int threads);

}  // namespace aplod
