#include <algorithm>
#include <iostream>
#include <thread>

#include "asset/manifest.h"
#include "cli/cli.h"
#include "gen/surfaces.h"
#include "pipeline/memory_model.h"

namespace aplod::cli {

OptionSpec option(std::string_view name, OptionKind kind, std::string_view value_name, std::string_view default_value,
                  std::string_view help, double min, double max) {
  OptionSpec o;
  o.name = name;
  o.kind = kind;
  o.value_name = value_name;
  o.default_value = default_value;
  o.help = help;
  o.min = min;
  o.max = max;
  return o;
}

OptionSpec requiredOption(char short_name, std::string_view name, std::string_view value_name, std::string_view help) {
  OptionSpec o = option(name, OptionKind::Text, value_name, "", help);
  o.short_name = short_name;
  o.required = true;
  return o;
}

OptionSpec choiceOption(std::string_view name, std::string_view default_value, std::vector<std::string_view> choices,
                        std::string_view help) {
  OptionSpec o = option(name, OptionKind::Choice, "NAME", default_value, help);
  o.choices = std::move(choices);
  return o;
}

OptionSpec flagOption(char short_name, std::string_view name, std::string_view help) {
  OptionSpec o = option(name, OptionKind::Flag, "", "", help);
  o.short_name = short_name;
  return o;
}

namespace {

using K = OptionKind;

// Options of every command that reads a mesh.
std::vector<OptionSpec> meshInputOptions() {
  return {
      option("texture", K::Text, "FILE", "",
             "diffuse texture to use instead of the one the mesh names (e.g. an OBJ without MTL)"),
      option("material", K::Text, "FILE.json", "",
             "material file: {\"base_color\": [r, g, b], \"roughness\": r, \"metallic\": m}; flags override it"),
      option("base-color", K::Vec3, "R,G,B", "0.8,0.8,0.8", "linear albedo where the mesh has no colours or texture", 0,
             1),
      option("roughness", K::Real, "R", "0.3", "GGX perceptual roughness (alpha = R^2)", 0.01, 1),
      option("metallic", K::Real, "M", "0", "metalness: 0 dielectric (F0 0.04), 1 metal (F0 = base colour)", 0, 1),
      choiceOption("up", "", {"y", "z"},
                   "the file's up axis, turned to aplod's +Z up (default: y for glTF and OBJ, z for PLY, OFF and STL)"),
      option("scale", K::Real, "S", "1", "multiplies the file's positions (0.01: centimetres to metres)", 1e-12, 1e12),
  };
}

std::vector<OptionSpec> concat(std::vector<OptionSpec> a, const std::vector<OptionSpec>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// How the export makes its textures; `aplod sweep` takes them too, for V6.
std::vector<OptionSpec> gltfTextureOptions() {
  // An option's help is a view: the text it views lives as long as the table.
  static const std::string anisotropy_help =
      "KHR_materials_anisotropy (the lobe's widest axis and strength) on coarse LODs: auto (where the lobe an engine "
      "builds from it is at least " +
      numberText(100 * (1 - kAutoAnisotropyRatio)) +
      "% nearer the moments' lobe than the isotropic roughness), on, or off";
  return {choiceOption("texture-level", "auto", {"auto", "0", "1", "2"},
                       "the maps' MIP level the glTF textures are made from: auto (the middle of each LOD's use "
                       "range, at most 1), or 0 (the atlas's size), 1, 2"),
          choiceOption("anisotropy", "auto", {"auto", "on", "off"}, anisotropy_help),
          flagOption(0, "ktx2",
                     "also uncompressed KTX2 textures beside the GLB whose MIP levels are made from the moments "
                     "(the sweep's V6 then samples those levels)")};
}

// The options of the glTF export, shared by `aplod export` and `aplod build --glb`
// (cli/cmd_export.cpp, gltfOptionsFrom, reads them).
std::vector<OptionSpec> gltfExportOptions() {
  return concat({flagOption(0, "split", "also one GLB per LOD, NAME_LOD0.glb, NAME_LOD1.glb, ..."),
                 option("screen", K::Text, "WxH", "1920x1080", "the frame MSFT_screencoverage is a share of")},
                gltfTextureOptions());
}

std::string optionLeft(const OptionSpec& o) {
  std::string left = "    ";
  if (o.short_name) left = {'-', o.short_name, ',', ' '};
  left += flagName(o.name);
  if (o.kind != K::Flag) left += " " + std::string(o.value_name);
  return left;
}

std::string rangeText(const OptionSpec& o) {
  switch (o.kind) {
    case K::Int:
    case K::Real:
      return numberText(o.min) + "-" + numberText(o.max);
    case K::Vec3:
      return "each " + numberText(o.min) + "-" + numberText(o.max);
    case K::Choice: {
      std::string s;
      for (std::string_view c : o.choices) s.append(s.empty() ? "" : "|").append(c);
      return s;
    }
    default:
      return "";
  }
}

void printOptions(const std::vector<OptionSpec>& options, std::ostream& out) {
  size_t width = 0;
  for (const OptionSpec& o : options) width = std::max(width, optionLeft(o).size());
  for (const OptionSpec& o : options) {
    std::string left = optionLeft(o);
    out << "  " << left << std::string(width + 2 - left.size(), ' ') << o.help;
    std::string extra;
    if (o.required)
      extra = "required";
    else if (!o.default_value.empty())
      extra = "default " + std::string(o.default_value);
    const std::string range = rangeText(o);
    if (!range.empty()) extra += (extra.empty() ? "" : "; ") + range;
    if (!extra.empty()) out << " (" << extra << ")";
    out << "\n";
  }
}

}  // namespace

std::string version() { return APLOD_VERSION; }

const std::vector<OptionSpec>& globalOptions() {
  static const std::string cores = std::to_string(std::max(1u, std::thread::hardware_concurrency()));
  static const std::string threads_default = "all cores, " + cores + " here";
  static const std::vector<OptionSpec> options = {
      option("threads", K::Int, "N", threads_default, "worker threads", 1, 4096),
      flagOption('h', "help", "show this command's help"),
  };
  return options;
}

namespace {

// --max-memory with its default (kDefaultMemoryPercent) and `help`, which must live as long
// as the table (a static string): what a command that reads meshes and textures (info, sweep,
// view) refuses before decoding, or what the bake benchmark's record may take.
OptionSpec readMemoryOption(const std::string& help) {
  static const std::string memory_default = std::to_string(kDefaultMemoryPercent) + "%";
  return option("max-memory", K::Text, "SIZE", memory_default, help);
}

const std::string& readMemoryHelp() {
  static const std::string help =
      "the most memory the read may take: a size (8G, 512M), a percentage of the machine's memory (" +
      memoryText(availableMemory()) +
      " here) or none; a texture that would need more is refused from its header, "
      "before it is decoded";
  return help;
}

// One function per command: its synopsis, description and options.
CommandSpec buildCommand() {
  // Static: the table's options keep string_views of these.
  static const std::string memory_default = std::to_string(kDefaultMemoryPercent) + "%";
  static const std::string memory_help =
      "the most memory the build may use: a size (8G, 512M), a percentage of the machine's memory (" +
      memoryText(availableMemory()) +
      " here) or none; a mesh estimated to need more is refused before the stage that would need it";
  return {
      "build",
      "MESH -o ASSET.aplod",
      "simplify a mesh into an LOD chain, bake its pre-filtered maps, write the asset",
      "Loads and cleans MESH, simplifies it into a chain of coarser LODs (each keeping --ratio of the triangles "
      "of the one before), measures each LOD's symmetric Hausdorff distance to the full mesh and the projected "
      "size below which it may be used (its error then projects to at most --pixel-error pixels), gives every "
      "coarse LOD a UV atlas whose texels are as fine as its nearest use needs, bakes what each LOD lost into "
      "MIP-mapped maps of linear moments (normal moments, colour, colour x normal, horizon angles: Embree rays "
      "from --samples^2 points per texel to the full mesh), and writes the asset folder (manifest.json, lod_I.ply, "
      "lod_I_MAP.exr; docs/asset-format.md). --maps auto measures on one texel in 16 what each map would change "
      "and skips those below 2% (the decisions are printed and kept in the manifest). --stage atlas redoes the "
      "atlases and the bake of an existing asset, --stage bake the bake alone (MESH is not needed for either).",
      {"[MESH]"},
      concat(
          concat(
              {requiredOption('o', "output", "ASSET.aplod", "the asset folder to write"),
               choiceOption(
                   "simplifier", "aplod", {"aplod", "cgal", "openmesh", "openmesh-mc"},
                   "engine: aplod's quadric collapse, CGAL edge collapse (Garland-Heckbert), OpenMesh Decimater, "
                   "OpenMesh multiple choice"),
               option("ratio", K::Real, "R", "0.25", "triangles kept per level", 0.05, 0.95),
               option("min-triangles", K::Int, "N", "500", "no level below this many triangles", 4, 1e9),
               option("levels", K::Int, "N", "0", "make exactly N coarse levels (0: down to --min-triangles)", 0, 32),
               option("keep-creases", K::Real, "DEG", "0",
                      "coarse levels keep hard edges: normals split where faces meet at more than DEG degrees (0: "
                      "smooth; Simplygon's hard edge angle)",
                      0, 180),
               flagOption(0, "lock-border",
                          "border vertices (of edges with one face) neither move nor go; interior ones may collapse "
                          "onto them (meshoptimizer's LockBorder; --simplifier aplod)"),
               option("ratios", K::Text, "R,...", "",
                      "each coarse level's share of the full mesh's triangles, decreasing (gltfpack -si, Simplygon's "
                      "reduction ratio; instead of --ratio, --levels and --min-triangles)"),
               option("triangles", K::Text, "N,...", "",
                      "each coarse level's triangle count, decreasing (meshoptimizer's target index count / 3, "
                      "Simplygon's triangle count)"),
               option("target-error", K::Text, "E,...", "",
                      "each coarse level's largest error, increasing: the fewest triangles whose measured Hausdorff "
                      "distance to the full mesh is at most E (world units) or E% of the bounding sphere's diameter "
                      "(meshoptimizer's target_error, Simplygon's max deviation)"),
               option("switch-sizes", K::Text, "PX,...", "",
                      "each coarse level's switch size in pixels, decreasing, instead of the one its error gives (the "
                      "chain makes that many levels; Simplygon's screen size)"),
               option("pixel-error", K::Real, "T", "0.25",
                      "projected geometric error (pixels) at which a level may be used", 0.01, 100),
               option("max-atlas", K::Int, "N", "4096", "largest atlas side, a power of two", 64, kMaxAtlasSide),
               option("texel-density", K::Text, "T,...", "",
                      "each coarse level's texels per world unit (after --scale), instead of a pixel at its switch "
                      "size: one for every level, or one per level (the last for those after it); Simplygon's and "
                      "InstaLOD's texel density"),
               option("max-map-bytes", K::Text, "SIZE,...", "none",
                      "each coarse level's maps on a GPU (every MIP level, at the stored precision) at most SIZE "
                      "(512K, 4M), P% of the full mesh's vertex and index buffers, or none; one for every level, or "
                      "one per level (the last for those after it). Over it the atlas gets coarser texels (Simplygon's "
                      "texture size per LOD, gltfpack -ts)"),
               option("no-maps-below", K::Real, "PX", "0",
                      "a level used only below PX pixels gets no maps (0: every level gets them; the sweep measures "
                      "them worth it down to 8 px)",
                      0, 1e8),
               option("max-asset-bytes", K::Text, "SIZE", "none",
                      "every level's mesh and maps together at most SIZE on a GPU: the coarsest level is baked first "
                      "and what it leaves goes to the finer ones"),
               option("gutter", K::Int, "N", "4",
                      "texels around each chart, baked from the surface continued across the chart's border", 1, 64),
               flagOption(0, "empty-gutters", "leave the gutters empty (the maps of aplod 0.1, for comparison)"),
               option("hausdorff-samples", K::Int, "N", "100000", "surface samples per mesh for the Hausdorff distance",
                      1000, 1e7),
               choiceOption("stage", "simplify", {"simplify", "atlas", "bake"},
                            "where to start: simplify (everything), atlas, bake"),
               option("maps", K::Text, "auto|all|LIST", "auto",
                      "which maps: measured (auto), all, or a comma-separated list of normal_moments, color, "
                      "color_normal, horizon, material"),
               option(
                   "cage", K::Real, "D", "2",
                   "how far from the coarse surface the bake looks for the full mesh, in multiples of each LOD's error "
                   "(the cage distance)",
                   0.1, 100),
               option("samples", K::Int, "S", "4", "S x S stratified samples per texel", 1, 16),
               option("horizon-azimuths", K::Int, "N", "8", "horizon directions per sample", 1, 32),
               option("horizon-samples", K::Int, "N", "1", "samples per texel whose horizons are traced", 1, 256),
               option("max-memory", K::Text, "SIZE", memory_default, memory_help),
               flagOption(0, "force",
                          "replace an existing asset (a folder whose manifest passes the asset check, holding nothing "
                          "but the asset)"),
               flagOption(0, "force-delete-extra",
                          "--force, and also delete what the old asset's folder holds besides the asset (a sweep "
                          "written into it); --stage atlas and bake keep such files"),
               option("glb", K::Text, "FILE.glb", "",
                      "also export the asset as glTF 2.0 binary, as aplod export does with the options below"),
               option("timings", K::Text, "FILE.csv", "",
                      "write each stage's wall time and peak memory (load, simplify, atlas, bake, write) as CSV")},
              gltfExportOptions()),
          meshInputOptions()),
      runBuild,
      ""};
}

}  // namespace

const std::vector<OptionSpec>& batchBuildOptions() {
  static const std::vector<OptionSpec> options = [] {
    std::vector<OptionSpec> out;
    for (const OptionSpec& o : buildCommand().options)
      if (o.name != "output" && o.name != "stage" && o.name != "force" && o.name != "force-delete-extra" &&
          o.name != "glb" && o.name != "timings" && o.name != "max-memory")
        out.push_back(o);
    return out;
  }();
  return options;
}

namespace {

CommandSpec sweepCommand() {
  return {
      "sweep",
      "ASSET.aplod",
      "render the full mesh and each LOD over distances and report the error",
      "Distance-sweep validation (DESIGN 7). For each size (the bounding sphere's projected diameter in pixels, "
      "30 degree vertical field of view, a 1080-line frame), view and light: an Embree reference of the full mesh "
      "(stratified supersampling, shadow rays against it, its noise floor from two independent halves) and, for "
      "each variant, the LOD the manifest selects for that size at 1 ray per pixel (maps filtered over the pixel's "
      "footprint, shadow rays against the LOD). Writes DIR/sweep.csv (one row per size, view, light and variant), "
      "DIR/index.html and its "
      "images. References are cached in DIR/reference-cache (or --cache) by what they depend on; a second sweep "
      "of a rebuilt asset reuses them. Angles are AZ:EL in degrees (azimuth 0 along +x, 90 along +y; elevation 90 "
      "from above).",
      {"ASSET.aplod"},
      concat(
          {option("source", K::Text, "MESH", "", "full mesh to compare against (default: the asset's own lods[0])"),
           option("texture", K::Text, "FILE", "", "with --source: a texture instead of the one it names"),
           option("sizes", K::Text, "N,...", "1024,512,256,128,64,32,16,8", "projected diameters in pixels"),
           option("view", K::Text, "AZ:EL", "30:60, 150:35, 270:12", "a view direction (repeat for more)"),
           option("light", K::Text, "AZ:EL", "60:50, 0:12", "a light direction (repeat for more)"),
           option("variants", K::Text, "V0,...", "all", "variants to render: ids (V0..V6) or names"),
           option("spp", K::Int, "N", "0",
                  "reference samples per pixel (0: adaptive, 64 to 4096 by triangles per pixel and noise)", 0, 65536),
           option("max-res", K::Int, "N", "512", "largest rendered window side in pixels", 8, 8192),
           option("out", K::Text, "DIR", "aplod-sweep", "output folder"),
           option("cache", K::Text, "DIR", "", "reference cache folder (default DIR/reference-cache)"),
           choiceOption("filter", "box", {"box", "anisotropic", "trilinear"},
                        "how the LOD renderer filters the maps over a pixel"),
           option("floor-samples", K::Int, "N", "16",
                  "the floor's N x N footprint samples per pixel projected onto the full mesh (fewer where a window "
                  "would take more than 16M)",
                  1, 64),
           option("converged", K::Int, "N", "8",
                  "N x N rays per pixel for the converged columns (each filtering over its own sub-footprint); 0: "
                  "none",
                  0, 16),
           option("shadow-samples", K::Int, "N", "4",
                  "the LOD's cast shadow over a pixel: N x N sub-pixel shadow rays where a first 2 x 2 disagree; 1: "
                  "one binary shadow ray",
                  1, 16),
           flagOption(0, "no-images", "write sweep.csv only"), readMemoryOption(readMemoryHelp())},
          gltfTextureOptions()),
      runSweep,
      ""};
}

CommandSpec viewCommand() {
  return {
      "view",
      "ASSET.aplod",
      "interactive preview with LOD switching and variant toggles",
      "An OpenGL 3.3 window (GLFW) showing the asset with the LOD its manifest selects for the projected size "
      "(with 10% hysteresis), shaded by the GLSL port of the variants with the maps as trilinear, anisotropic "
      "float textures, cast shadows from a shadow map. Drag to orbit, wheel to zoom, F1-F4 for 1024/256/64/16 px, "
      "0-5 for the variant, W for wireframe, L to force each level in turn, S for the split view (the full mesh "
      "left of a divider a drag moves, the level right of it), M for a magnifier (the pixels under the cursor "
      "enlarged 8 times, nearest-neighbour); an overlay shows the LOD, its triangles, the size and the frame time, "
      "with controls for the variant, level, light, roughness scale and exposure, an axis gizmo shows the source "
      "file's axes and a grid the ground under the object. With --screenshot it renders one frame headless (EGL, "
      "no display needed) into a PNG and exits.",
      {"ASSET.aplod"},
      {option("variant", K::Text, "V", "V5", "shading variant: V0..V5 or its name"),
       option("size", K::Real, "D", "0",
              "projected diameter of the bounding sphere in pixels (0: the object fills the frame, its projected "
              "bounds 90% of the width or height)",
              0, 1e6),
       option("lod", K::Text, "N", "auto", "the level to show: N, or auto (the one the manifest selects for the size)"),
       flagOption(0, "split", "split view: the full mesh left of a divider, the level right of it"),
       option("split-at", K::Real, "F", "0.5", "where the split view's divider is, as a share of the width", 0, 1),
       flagOption(0, "magnifier", "the window starts with the magnifier on (M toggles it)"),
       option("view", K::Text, "AZ:EL", "30:30", "view direction in degrees"),
       option("light", K::Text, "AZ:EL", "60:45", "light direction in degrees"),
       option("screenshot", K::Text, "FILE.png", "",
              "render one frame headless into FILE.png and exit (with --frames: the window's last frame, overlay "
              "included)"),
       option("width", K::Int, "W", "1024", "window or screenshot width", 16, 8192),
       option("height", K::Int, "H", "768", "window or screenshot height", 16, 8192),
       option("roughness-scale", K::Real, "S", "1", "multiplies the material's roughness", 0.01, 100),
       option("exposure", K::Real, "E", "0",
              "display exposure (0: the screenshot maps its 99th percentile to 0.85; the window starts at 3)", 0, 1e6),
       flagOption(0, "wireframe", "draw the triangles' edges"),
       option("frames", K::Int, "N", "0", "close the window after N frames (0: when closed)", 0, 1e9),
       readMemoryOption(readMemoryHelp())},
      runView,
      ""};
}

CommandSpec benchCommand() {
  // Static: the table's options keep string_views of it.
  static const std::string memory_help =
      "bake: the most memory its record of the bake's rays may take with the process (a size, 8G or 512M, a "
      "percentage of the machine's memory (" +
      memoryText(availableMemory()) + " here) or none); a bake whose rays need more is refused once they are counted";
  return {
      "bench",
      "[NAME]",
      "run time against error, as ratios against peers measured in the same run",
      "Runs the benchmarks (NAME: simplify, bake, render or scale; none: all four), prints their "
      "figures and writes DIR/bench.csv (benchmark, metric, value, unit, peer, peer_value, ratio) and, with render "
      "or scale, DIR/bench.html (log-log plots). simplify: every "
      "engine (--engines) and meshoptimizer simplify the same meshes to the same triangle count, taking turns run by "
      "run, timed on one thread (aplod also on --threads threads), with the symmetric Hausdorff distance of each "
      "result. The meshes are the shared scans where the checkout has them "
      "(APLOD_SHARED_DATA or ../shared/data) and two procedural surfaces of 512 cells. bake: the bake of one LOD "
      "(igea where present, else a 256-cell bumpy sphere) with every map, its rays per second against Embree's "
      "raw throughput on --threads threads on exactly the bake's rays: recorded in a first bake (origins, "
      "directions, ranges, kinds) and replayed through Embree alone, in the bake's order and Morton sorted, the "
      "faster order counting; the bake and the two replays take turns, each the fastest of 3 runs; then the wall "
      "time and peak memory "
      "of whole default builds of igea and of a 1M-triangle bumpy sphere, each in a process of its own. render: "
      "igea at 64 and 256 px (where present) and a glossy 256-cell bumpy sphere at 64 px, the reference at 1, 4, 16, "
      "64 and 256 spp and the LOD at 1 ray and 1 binary shadow ray per pixel, timed (the best of --runs, and of more "
      "runs where those took under a quarter of a second) and compared with "
      "a 4096-spp reference "
      "over the interior pixels (both images cover them fully), the silhouette's error beside it; the equal-error "
      "speedup is the reference's time at the samples it needs for the LOD's interior error over the LOD's time; "
      "the LOD's frame also without shadow rays (set against the reference's 1-spp frame), the same as the "
      "coarse variant V0 (its primary rays and hits: the frame's cost beyond it is its footprints, map lookups "
      "and shading, set against the reference's 1-spp frame too) and with filtered shadows. scale: default builds of "
      "the bumpy sphere at 50k, 200k, 800k and 3.2M triangles, each stage's "
      "wall time and peak memory (build --timings) and its growth exponent.",
      {"[NAME]"},
      {option("out", K::Text, "DIR", "aplod-bench", "folder for bench.csv"),
       option("meshes", K::Text, "FILE,...", "",
              "meshes to use instead of the default set (bake: the first, and no build of igea)"),
       option("engines", K::Text, "NAME,...", "aplod,cgal,openmesh,openmesh-mc",
              "simplify: the engines to compare with meshoptimizer"),
       flagOption(0, "no-builds", "bake: the bake against Embree alone, without the whole builds"),
       option("fraction", K::Real, "F", "0.0625", "fraction of the triangles to keep", 0.001, 0.9),
       option("runs", K::Int, "N", "3", "runs per engine and mesh (the fastest counts)", 1, 20),
       option("hausdorff-samples", K::Int, "N", "100000", "surface samples per mesh for the Hausdorff distance", 1000,
              1e7),
       readMemoryOption(memory_help)},
      runBench,
      ""};
}

CommandSpec exportCommand() {
  return {"export",
          "ASSET.aplod -o OUT.glb",
          "export an asset as glTF 2.0 binary: every LOD, with textures a stock engine reads",
          "Writes OUT.glb with every LOD of the asset: the full mesh's node carries MSFT_lod (the coarser nodes' ids; "
          "those nodes stay out of the scene) and extras.MSFT_screencoverage, the share of a --screen frame covered by "
          "the projected bounding sphere at each level's switch size (docs/gltf-export.md). Coarse LODs get 8-bit PNG "
          "textures from their maps: base colour (sRGB), a tangent-space normal map in the exported tangent frame, "
          "and roughness (G) with occlusion (R, where the horizon map was kept) standing in for the pre-filtered "
          "normal distribution. Meshes are split at UV seams, +Y up (aplod's +Z turned), one unit a metre. Nodes' "
          "extras hold each level's triangles, Hausdorff distance and switch size. --split also writes NAME_LOD0.glb, "
          "NAME_LOD1.glb, ... beside OUT.glb.",
          {"ASSET.aplod"},
          concat({requiredOption('o', "output", "OUT.glb", "the GLB to write (its folder must exist)")},
                 gltfExportOptions()),
          runExport,
          ""};
}

CommandSpec batchCommand() {
  static const std::string memory_default = std::to_string(kDefaultMemoryPercent) + "%";
  static const std::string memory_help =
      "the memory the running builds may use together (local) and each build its own: a size (8G, 512M), a "
      "percentage of the machine's memory (" +
      memoryText(availableMemory()) +
      " here) or none; a build waits while the estimates of those running and its own "
      "would exceed it";
  OptionSpec output = requiredOption('o', "output", "OUTDIR", "the batch's folder: NAME.aplod, NAME.glb, the report");
  output.required = false;  // --status, --task and --gather name it as their argument
  return {
      "batch",
      "LIST -o OUTDIR",
      "build many meshes as one batch, here or as a Slurm array job, resumable, with one report",
      "Builds every mesh LIST names (a text file of paths, one per line, '#' comments; a folder: its mesh files; or a "
      "JSON file of assets with per-asset options, docs/batch.md) into OUTDIR/NAME.aplod and OUTDIR/NAME.glb, each "
      "with aplod build in a process of its own and the build options given here (the asset's own over them). An "
      "asset whose manifest records its source's SHA-256, the same options and this aplod's version is skipped "
      "(--rebuild builds it anyway), so a rerun after a crash or a change redoes only what changed. Writes "
      "OUTDIR/batch.csv (asset, status, seconds, peak MiB, levels, triangles per level, map bytes, error) and "
      "OUTDIR/index.html (a thumbnail and the figures per asset); a mesh that fails is a failed row with its "
      "error, never the batch's end, and the exit status is the number that failed (at most 125). --scheduler "
      "local runs --jobs builds at once; --scheduler slurm writes an sbatch array (one task per --chunk assets, "
      "--jobs at once, --threads CPUs and the builds' estimated memory each) and a gather job after it (afterany) "
      "that writes the report, and submits both (--dry-run: only writes them, in OUTDIR/slurm). aplod batch "
      "--status OUTDIR prints the jobs' and the assets' states.",
      {"[LIST]"},
      concat(
          {output,
           choiceOption("scheduler", "local", {"local", "slurm"},
                        "where the builds run: a pool on this machine, or a Slurm array job"),
           option("jobs", K::Int, "N", "",
                  "builds at once (local), or array tasks at once (slurm: %N); default: as many as the cores hold "
                  "builds of --threads threads (local), every task (slurm). Without --threads and --jobs each "
                  "build gets one thread",
                  1, 100000),
           option("max-memory", K::Text, "SIZE", memory_default, memory_help),
           flagOption(0, "rebuild", "build every asset, up to date or not"),
           flagOption(0, "sweep",
                      "also sweep each built asset (aplod sweep) into OUTDIR/NAME.sweep, linked from the report"),
           option("sweep-sizes", K::Text, "N,...", "256,64,16", "with --sweep: the sweep's projected sizes"),
           option("chunk", K::Int, "N", "1", "slurm: assets per array task", 1, 100000),
           option("task-memory", K::Text, "SIZE", "auto",
                  "slurm: each task's --mem (auto: the largest build's estimate, with half again for room)"),
           option("partition", K::Text, "NAME", "", "slurm: the partition (default: the cluster's)"),
           option("time", K::Text, "LIMIT", "",
                  "slurm: each task's time limit (sbatch --time; default: the partition's)"),
           flagOption(0, "dry-run", "slurm: write the sbatch scripts and the plan, do not submit them"),
           flagOption(0, "status", "print the state of the batch in the folder given as the argument, and its jobs'"),
           option("task", K::Int, "I", "",
                  "run array task I of the batch in the folder given (what the sbatch script "
                  "runs)",
                  0, 1e9),
           flagOption(0, "gather",
                      "write the report of the batch in the folder given, failing what its tasks left "
                      "unfinished (what the gather job runs)")},
          batchBuildOptions()),
      runBatch,
      ""};
}

CommandSpec infoCommand() {
  return {"info",
          "FILE",
          "print a mesh's or an asset's figures",
          "For a mesh (OBJ with MTL and texture, PLY, OFF, STL, or glTF 2.0 .gltf or .glb): loads it the way every "
          "aplod command does, "
          "validates and cleans it, and prints what it found: counts in the file and after cleaning, bounds, "
          "attributes, boundary edges and loops, components, manifoldness, orientation, genus where defined, every "
          "repair, the material. For an asset folder: its source, material and LODs with their errors, switch "
          "sizes, atlases and maps.",
          {"FILE"},
          concat({option("json", K::Text, "FILE", "", "also write the figures as JSON to FILE"),
                  readMemoryOption(readMemoryHelp())},
                 meshInputOptions()),
          runInfo,
          ""};
}

CommandSpec genCommand() {
  return {
      "gen",
      "KIND -o FILE.ply",
      "write a procedural test surface as binary PLY",
      "Writes one of the procedural test surfaces (binary PLY with vertex normals and colours). Planar kinds lie "
      "in the xy-plane, +z up, centred at the origin, 1 unit across; the sphere has mean radius 1 at the origin. "
      "The same kind, resolution and seed always give the same file.",
      {"KIND"},
      {requiredOption('o', "output", "FILE.ply", "output file"),
       option("resolution", K::Int, "N", "256",
              "cells across the object: 2 N^2 triangles for a plane, 3 N^2 for the sphere; v-grooves: at least 1,024 "
              "across (2 per groove)",
              kMinResolution, kMaxResolution),
       option("seed", K::Int, "S", "1", "random seed (bumpy-sphere, two-tone-bumps, terrain)", 0, 4294967295.0)},
      runGen,
      ""};
}

CommandSpec demoCommand() {
  return {
      "demo",
      "",
      "run what aplod can do on bundled and generated meshes",
      "Generates every test surface, loads each back and checks it, loads the bundled meshes in data/, builds "
      "assets (LOD chain, atlases, baked maps) from the bundled Spot and Armadillo scan, and runs a short distance "
      "sweep of the Armadillo (3 sizes, 2 views, 1 light, every variant). The last line is the sweep report's path.",
      {},
      {option("out", K::Text, "DIR", "aplod-demo", "folder for the demo's files"),
       option("resolution", K::Int, "N", "128", "resolution of the generated surfaces", kMinResolution,
              kMaxResolution)},
      runDemo,
      ""};
}

}  // namespace

const std::vector<CommandSpec>& commands() {
  static const std::vector<CommandSpec> table = {buildCommand(), batchCommand(), exportCommand(),
                                                 sweepCommand(), viewCommand(),  benchCommand(),
                                                 infoCommand(),  genCommand(),   demoCommand()};
  return table;
}

const CommandSpec* findCommand(std::string_view name) {
  for (const CommandSpec& c : commands())
    if (c.name == name) return &c;
  return nullptr;
}

void printOverview(std::ostream& out) {
  out << "aplod " << version() << ": appearance-preserving LOD\n\n"
      << "usage: aplod <command> [options] [inputs]\n\ncommands:\n";
  size_t width = 4;
  for (const CommandSpec& c : commands()) width = std::max(width, c.name.size() + 1 + c.synopsis.size());
  for (const CommandSpec& c : commands()) {
    const std::string left = std::string(c.name) + " " + std::string(c.synopsis);
    out << "  " << left << std::string(width + 2 - left.size(), ' ') << c.summary;
    if (!c.run) out << " (not available yet)";
    out << "\n";
  }
  out << "  help [COMMAND]" << std::string(width + 2 > 14 ? width + 2 - 14 : 1, ' ')
      << "this overview, or a command's options\n";
  out << "\noptions of every command:\n";
  printOptions(concat(globalOptions(), {flagOption(0, "version", "print the version and exit")}), out);
  out << "\nrun 'aplod help COMMAND' for a command's options.\n";
}

void printCommandHelp(const CommandSpec& c, std::ostream& out) {
  out << "usage: aplod " << c.name << (c.synopsis.empty() ? "" : " ") << c.synopsis << " [options]\n\n"
      << c.summary << ".\n";
  if (!c.run) {
    out << "\nNot available yet in aplod " << version() << ": it arrives with " << c.arrives << ".\n";
    return;
  }
  out << "\n" << c.description << "\n";
  if (c.name == "gen") {
    out << "\nkinds:\n";
    for (const SurfaceInfo& info : surfaceKinds())
      out << "  " << info.name << std::string(16 - info.name.size(), ' ') << info.purpose << "\n";
  }
  out << "\noptions:\n";
  printOptions(concat(c.options, globalOptions()), out);
}

int usageError(const CommandSpec* command, const std::string& message) {
  if (command) {
    std::cerr << "aplod " << command->name << ": " << message << "\n"
              << "usage: aplod " << command->name << (command->synopsis.empty() ? "" : " ") << command->synopsis
              << " [options]\nrun 'aplod help " << command->name << "' for the options.\n";
  } else {
    std::cerr << "aplod: " << message << "\n\n";
    printOverview(std::cerr);
  }
  return kExitUsage;
}

}  // namespace aplod::cli
