// Mesh input speed, ours against OpenMesh 9.0's readers on the same files in the same run
// (the machines are shared: compare the ratio, not the absolute rate).
//   build/bench/mesh_io_bench --benchmark_counters_tabular=true
#include <filesystem>
#include <fstream>

#include <benchmark/benchmark.h>
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include "gen/surfaces.h"
#include "mesh/mesh_io.h"
#include "mesh/topology.h"

namespace {

namespace fs = std::filesystem;

struct Files {
  std::string ply, off;
  size_t triangles = 0;
  aplod::Mesh mesh;
};

// A bumpy sphere of 786k triangles, written once as binary PLY and as OFF.
const Files& files() {
  static Files f = [] {
    Files files;
    aplod::GenOptions options;
    options.resolution = 512;
    files.mesh = aplod::generateSurface(aplod::SurfaceKind::BumpySphere, options);
    files.triangles = files.mesh.triangleCount();
    const fs::path dir = fs::temp_directory_path() / "aplod-bench";
    fs::create_directories(dir);
    files.ply = (dir / "sphere.ply").string();
    files.off = (dir / "sphere.off").string();
    if (!aplod::writePly(files.mesh, files.ply)) std::abort();
    std::ofstream off(files.off);
    off << "OFF\n" << files.mesh.vertexCount() << " " << files.triangles << " 0\n";
    for (const glm::vec3& p : files.mesh.positions) off << p.x << " " << p.y << " " << p.z << "\n";
    for (const glm::uvec3& t : files.mesh.triangles) off << "3 " << t.x << " " << t.y << " " << t.z << "\n";
    return files;
  }();
  return f;
}

void loadOurs(benchmark::State& state, const std::string& path) {
  for (auto _ : state) {
    auto mesh = aplod::loadMesh(path);
    if (!mesh) state.SkipWithError(mesh.error().message.c_str());
    benchmark::DoNotOptimize(mesh);
  }
  state.counters["tris/s"] =
      benchmark::Counter(double(files().triangles), benchmark::Counter::kIsIterationInvariantRate);
}

void loadOpenMesh(benchmark::State& state, const std::string& path, bool attributes) {
  for (auto _ : state) {
    OpenMesh::TriMesh_ArrayKernelT<> mesh;
    OpenMesh::IO::Options options;
    if (attributes) {
      mesh.request_vertex_normals();
      mesh.request_vertex_colors();
      options += OpenMesh::IO::Options::VertexNormal;
      options += OpenMesh::IO::Options::VertexColor;
      options += OpenMesh::IO::Options::ColorFloat;
    }
    if (!OpenMesh::IO::read_mesh(mesh, path, options)) state.SkipWithError("OpenMesh failed");
    benchmark::DoNotOptimize(mesh);
  }
  state.counters["tris/s"] =
      benchmark::Counter(double(files().triangles), benchmark::Counter::kIsIterationInvariantRate);
}

// Ours validates, welds, checks manifoldness and orientation on top of parsing.
void BM_LoadPly_Ours(benchmark::State& state) { loadOurs(state, files().ply); }
void BM_LoadPly_OpenMesh(benchmark::State& state) { loadOpenMesh(state, files().ply, true); }
void BM_LoadOff_Ours(benchmark::State& state) { loadOurs(state, files().off); }
void BM_LoadOff_OpenMesh(benchmark::State& state) { loadOpenMesh(state, files().off, false); }

void BM_Topology(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(aplod::analyzeTopology(files().mesh));
  state.counters["tris/s"] =
      benchmark::Counter(double(files().triangles), benchmark::Counter::kIsIterationInvariantRate);
}

void BM_Gen(benchmark::State& state) {
  aplod::GenOptions options;
  options.resolution = 512;
  for (auto _ : state)
    benchmark::DoNotOptimize(aplod::generateSurface(static_cast<aplod::SurfaceKind>(state.range(0)), options));
}

BENCHMARK(BM_LoadPly_Ours)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LoadPly_OpenMesh)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LoadOff_Ours)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LoadOff_OpenMesh)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Topology)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Gen)->DenseRange(0, 5)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
