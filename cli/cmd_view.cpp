// aplod view: the asset in an OpenGL window (GLFW, Dear ImGui overlay) or, with
// --screenshot, one frame rendered headless (EGL, surfaceless Mesa) into a PNG.
#include <cmath>
#include <cstdlib>
#include <iostream>

#include "asset/lod_selection.h"
#include "cli/cli.h"
#include "util/memory.h"
#include "viewer/screenshot.h"
#include "viewer/window.h"

namespace aplod::cli {

namespace {

// "LOD 3", "LOD 0 and 3".
std::string levelList(const std::vector<int>& lods) {
  std::string text = "LOD";
  for (size_t i = 0; i < lods.size(); ++i) text += (i == 0 ? " " : " and ") + std::to_string(lods[i]);
  return text;
}

}  // namespace

int runView(const ParsedArgs& args) {
  const CommandSpec* command = findCommand("view");
  ViewState s;
  const std::string variant = args.text("variant");
  const auto v = parseVariant(variant);
  if (!v)
    return usageError(command, "--variant: unknown variant '" + variant +
                                   "' (V0..V5 or coarse, normal-map, toksvig, moments, moments+horizon, full)");
  if (*v == Variant::Gltf)
    return usageError(command,
                      "--variant V6: the viewer shades the moments (V0..V5); V6 is the glTF export, which "
                      "any glTF viewer opens (aplod export)");
  s.variant = *v;
  for (const char* name : {"view", "light"}) {
    const auto a = parseAzimuthElevation(args.text(name));
    if (!a)
      return usageError(command,
                        flagName(name) + ": '" + args.text(name) + "' is not AZ:EL in degrees (elevation -90 to 90)");
    (std::string(name) == "view" ? s.azimuth : s.light_azimuth) = a->x;
    (std::string(name) == "view" ? s.elevation : s.light_elevation) = a->y;
  }
  s.roughness_scale = static_cast<float>(args.real("roughness-scale"));
  s.wireframe = args.given("wireframe");
  s.exposure = static_cast<float>(args.real("exposure"));  // 0: the screenshot picks one
  const int width = static_cast<int>(args.integer("width")), height = static_cast<int>(args.integer("height"));
  auto max_memory = parseMemorySize(args.text("max-memory"));
  if (!max_memory) return usageError(command, "--max-memory: " + max_memory.error().message);
  auto asset = readAsset(args.positional[0], max_memory.value());
  if (!asset) {
    std::cerr << "aplod view: " << asset.error().message << "\n";
    return kExitFailure;
  }
  if (args.real("size") > 0) {
    s.size = args.real("size");
  } else {
    fillFrame(asset.value(), s, width, height);
  }
  const int levels = static_cast<int>(asset.value().manifest.lods.size());
  if (const std::string lod = args.text("lod"); lod != "auto") {
    char* end = nullptr;
    const long n = std::strtol(lod.c_str(), &end, 10);
    if (lod.empty() || *end != '\0' || n < 0 || n >= levels)
      return usageError(command,
                        "--lod '" + lod + "': the asset has levels 0 to " + std::to_string(levels - 1) + " (or auto)");
    s.lod = static_cast<int>(n);
  }
  s.split = args.given("split");
  s.split_at = args.real("split-at");
  s.magnifier = args.given("magnifier");
  const long long frames = args.integer("frames");
  const std::string screenshot = args.text("screenshot");
  // A screenshot uploads the level its size selects; a window, every level it may show.
  const bool one_frame = args.given("screenshot") && frames == 0;
  std::vector<int> lods;
  for (int i = 0; i < levels; ++i)
    if (!one_frame || i == shownLod(asset.value().manifest, s, -1) || (s.split && i == 0)) lods.push_back(i);
  if (const uint64_t need = estimateViewMemory(asset.value(), lods, width, height);
      max_memory.value() > 0 && need > max_memory.value()) {
    std::cerr << "aplod view: " << asset.value().folder << ": " << (one_frame ? "the screenshot" : "the window")
              << " would need about " << memoryText(need) << " (" << width << " x " << height << " pixels, "
              << (one_frame ? levelList(lods) : std::string("every LOD")) << " uploaded), over "
              << memoryLimitText(max_memory.value()) << "; a smaller --width and --height need less\n";
    return kExitFailure;
  }
  if (args.given("screenshot") && frames == 0) {
    auto shot = renderScreenshot(asset.value(), s, width, height, screenshot);
    if (!shot) {
      std::cerr << "aplod view: " << shot.error().message << "\n";
      return kExitFailure;
    }
    std::cout << "view: " << asset.value().folder << ": LOD " << shot.value().lod << " ("
              << withCommas(shot.value().triangles) << " triangles), " << variantId(s.variant) << " "
              << variantName(s.variant) << ", " << numberText(std::round(s.size * 10) / 10) << " px, "
              << shot.value().renderer << " -> " << screenshot << "\n";
    // DESIGN 4.5: a clamp a user can hit warns once.
    if (shot.value().clamped_pixels > 0)
      std::cerr << "aplod view: warning: " << withCommas(shot.value().clamped_pixels)
                << " pixels had a slope covariance with a negative eigenvalue beyond rounding (the maps' stored "
                   "precision or their filtering), clamped to positive semi-definite\n";
    return kExitOk;
  }
  if (auto ok = runWindow(asset.value(), s, width, height, frames, screenshot); !ok) {
    std::cerr << "aplod view: " << ok.error().message << "\n";
    return kExitFailure;
  }
  return kExitOk;
}

}  // namespace aplod::cli
