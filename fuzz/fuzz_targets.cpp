// libFuzzer targets for every input aplod parses itself, one binary per target (the
// APLOD_FUZZ_TARGET definition picks it): mesh files per format through the reader and the
// cleaner (what loadMesh does after reading the bytes), the asset manifest, the material
// file. A target must never crash, hang or trip a sanitizer; errors are fine. See
// fuzz/README.md for the build and the runs.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "asset/manifest.h"
#include "mesh/io/readers.h"
#include "mesh/material_file.h"
#include "mesh/mesh_clean.h"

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
#endif
  return 0;
}
