#include <algorithm>
#include <iostream>

#include "cli/cli.h"
#include "gltf/gltf_export.h"
#include "util/file_io.h"

namespace aplod::cli {

namespace {

bool endsWith(const std::string& s, std::string_view tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

}  // namespace

bool namesGltf(const std::string& path) { return endsWith(path, ".glb") || endsWith(path, ".gltf"); }

std::optional<std::string> gltfOptionsFrom(const ParsedArgs& args, GltfExportOptions& options) {
  const std::string& path = options.output;
  if (endsWith(path, ".gltf"))
    return path + ": aplod writes binary glTF only (the textures inside one file): name it .glb";
  if (!endsWith(path, ".glb")) return path + ": a glTF export is a .glb file";
  const std::string screen = args.text("screen");
  int w = 0, h = 0;
  char x = 0, rest = 0;
  if (std::sscanf(screen.c_str(), "%d%c%d%c", &w, &x, &h, &rest) != 3 || x != 'x' || w < 1 || h < 1 || w > 65536 ||
      h > 65536)
    return "--screen: expected WIDTHxHEIGHT in pixels, got '" + screen + "'";
  options.screen_width = w, options.screen_height = h;
  options.split = args.given("split");
  options.textures = gltfTextureChoiceFrom(args);
  return std::nullopt;
}

GltfTextureChoice gltfTextureChoiceFrom(const ParsedArgs& args) {
  GltfTextureChoice c;
  const std::string level = args.text("texture-level"), anisotropy = args.text("anisotropy");
  c.level = level == "auto" ? kAutoTextureLevel : std::stoi(level);
  c.anisotropy = anisotropy == "on"    ? AnisotropyChoice::On
                 : anisotropy == "off" ? AnisotropyChoice::Off
                                       : AnisotropyChoice::Auto;
  c.ktx2 = args.given("ktx2");
  return c;
}

int exportAssetToGlb(const std::string& command, const std::string& folder, const GltfExportOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  auto asset = readAsset(folder);
  if (!asset) {
    std::cerr << "aplod " << command << ": " << asset.error().message << "\n";
    return kExitFailure;
  }
  GltfExportOptions o = options;
  if (o.generator.empty()) o.generator = "aplod " + version();
  auto summary = exportGltf(asset.value(), o);
  if (!summary) {
    std::cerr << "aplod " << command << ": " << summary.error().message << "\n";
    return kExitFailure;
  }
  const GltfExportSummary& s = summary.value();
  std::string textures;
  for (const GltfExportLevel& l : s.levels)
    if (l.texture_width > 0)
      textures += (textures.empty() ? "" : ", ") + std::to_string(l.texture_width) + "x" +
                  std::to_string(l.texture_height) + (l.anisotropy ? " anisotropic" : "");
  std::cout << "export: " << folder << ": " << s.levels.size() << " LODs, textures "
            << (textures.empty() ? "none" : textures) << ", " << bytesText(s.bytes) << ", "
            << secondsText(secondsSince(start)) << " -> " << s.files[0];
  const auto ktx2 =
      std::count_if(s.files.begin(), s.files.end(), [](const std::string& f) { return endsWith(f, ".ktx2"); });
  const auto glbs = static_cast<long>(s.files.size()) - 1 - ktx2;
  if (glbs > 0 || ktx2 > 0) {
    std::cout << " (and ";
    if (glbs > 0) std::cout << glbs << " per-LOD files" << (ktx2 > 0 ? ", " : "");
    if (ktx2 > 0) std::cout << ktx2 << " KTX2 textures";
    std::cout << ")";
  }
  std::cout << "\n";
  return kExitOk;
}

int runExport(const ParsedArgs& args) {
  const CommandSpec* command = findCommand("export");
  GltfExportOptions o;
  o.output = args.text("output");
  if (const auto problem = gltfOptionsFrom(args, o)) return usageError(command, *problem);
  return exportAssetToGlb("export", args.positional[0], o);
}

}  // namespace aplod::cli
