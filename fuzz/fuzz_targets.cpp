// libFuzzer targets for every input aplod parses itself, one binary per target (the
// APLOD_FUZZ_TARGET definition picks it): mesh files per format through the reader and the
// cleaner (what loadMesh does after reading the bytes; glTF through TinyGLTF, its images
// through our guard and stb_image), the asset manifest, the material file, and a map file
// through OpenImageIO's OpenEXR reader as readLodMaps reads it (our use of OpenImageIO:
// the channel checks, the MIP levels, the normal moments' decoding). A target must never crash, hang or trip a
// sanitizer; errors are fine. See fuzz/README.md for the build and the runs.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "asset/manifest.h"
#include "asset/map_file.h"
#include "mesh/io/readers.h"
#include "mesh/material_file.h"
#include "mesh/mesh_clean.h"
#include "prefilter/storage.h"

namespace {

template <class Reader>
void meshTarget(Reader read, const char* path, const uint8_t* data, size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  auto raw = read(path, bytes, {});
  if (!raw) return;
  aplod::CleanStats stats;
  (void)aplod::cleanMesh(std::move(raw).value(), path, &stats);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
#if APLOD_FUZZ_TARGET == 1
  meshTarget(aplod::readObj, "fuzz.obj", data, size);
#elif APLOD_FUZZ_TARGET == 2
  meshTarget(aplod::readPly, "fuzz.ply", data, size);
#elif APLOD_FUZZ_TARGET == 3
  meshTarget(aplod::readOff, "fuzz.off", data, size);
#elif APLOD_FUZZ_TARGET == 4
  meshTarget(aplod::readStl, "fuzz.stl", data, size);
#elif APLOD_FUZZ_TARGET == 5
  (void)aplod::manifestFromJson(text, "fuzz.aplod/manifest.json");
#elif APLOD_FUZZ_TARGET == 6
  (void)aplod::parseMaterialJson(text, "fuzz-material.json");
#elif APLOD_FUZZ_TARGET == 7
  meshTarget(
      [](const std::string& p, std::string_view b, const aplod::ProgressFn& f) { return aplod::readGltf(p, b, f); },
      "fuzz.glb", data, size);
#elif APLOD_FUZZ_TARGET == 8
  // OpenImageIO reads files: the input goes to one in this process's temporary folder.
  static const std::string path =
      (std::filesystem::temp_directory_path() / ("aplod-fuzz-map-" + std::to_string(::getpid()) + ".exr")).string();
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(text.data(), static_cast<std::streamsize>(text.size()));
  auto map = aplod::readMapFile(path, aplod::storedChannelNames(aplod::MapKind::NormalMoments));
  if (map)
    for (aplod::MapLevel& level : map.value().levels)
      for (size_t i = 0; i + 10 <= level.texels.size(); i += 10) {
        float linear[10];
        aplod::decodeNormalMoments(&level.texels[i], linear);
      }
#endif
  return 0;
}
