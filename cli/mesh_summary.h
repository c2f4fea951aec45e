// What `aplod info` (and the demo) say about a loaded mesh, as text and as JSON.
#pragma once

#include <ostream>
#include <string>

#include <nlohmann/json.hpp>

#include "asset/asset_folder.h"
#include "cli/cli.h"
#include "mesh/mesh_io.h"
#include "mesh/topology.h"

namespace aplod::cli {

// The mesh options of a command (--texture, --material, --base-color, --roughness,
// --metallic) as LoadOptions; a bad material file gives an error.
Result<LoadOptions> meshLoadOptions(const ParsedArgs& args);

std::string genusText(const Topology& topology);
std::string cleaningText(const CleanStats& clean);
void printMeshReport(const std::string& path, const Mesh& mesh, const LoadReport& report, const Topology& topology,
                     std::ostream& out);
// What an asset's manifest says: source, material, and per LOD the triangles, errors,
// switch sizes, atlas and maps.
void printAssetReport(const std::string& folder, const AssetManifest& manifest, std::ostream& out);

nlohmann::json meshReportJson(const std::string& path, const Mesh& mesh, const LoadReport& report,
                              const Topology& topology);

}  // namespace aplod::cli
