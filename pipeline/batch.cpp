#include "pipeline/batch.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include <nlohmann/json.hpp>

#include "asset/asset_folder.h"
#include "asset/camera.h"
#include "bake/fine_surface.h"
#include "mesh/mesh_io.h"
#include "pipeline/batch_files.h"
#include "pipeline/memory_model.h"
#include "util/child_process.h"
#include "util/file_io.h"
#include "util/format.h"
#include "util/image_io.h"
#include "util/sha256.h"
#include "util/text_scan.h"
#include "verify/image_metrics.h"
#include "verify/reference_renderer.h"
#include "verify/report_strips.h"

namespace aplod {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

bool isMeshFile(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  for (const char* known : {".obj", ".ply", ".off", ".stl", ".gltf", ".glb"})
    if (ext == known) return true;
  return false;
}

// An option's JSON value as the command line would give it; none for a flag set to false.
Result<std::optional<std::string>> optionValue(const json& v) {
  if (v.is_boolean()) return v.get<bool>() ? std::optional<std::string>("") : std::nullopt;
  if (v.is_string()) return std::optional<std::string>(v.get<std::string>());
  if (v.is_number_integer()) return std::optional<std::string>(std::to_string(v.get<long long>()));
  if (v.is_number()) {
    char text[64];
    const auto [end, ec] = std::to_chars(text, text + sizeof text, v.get<double>());
    return std::optional<std::string>(std::string(text, end));
  }
  return Error{"a value must be a string, a number or true/false"};
}

using OptionMap = std::map<std::string, std::vector<std::string>>;

// "--name=value" / "--name" back into name -> values.
OptionMap optionMap(const std::vector<std::string>& canonical) {
  OptionMap m;
  for (const std::string& o : canonical) {
    const std::string body = o.substr(2);
    const size_t eq = body.find('=');
    if (eq == std::string::npos)
      m[body] = {""};
    else
      m[body.substr(0, eq)].push_back(body.substr(eq + 1));
  }
  return m;
}

Result<void> mergeJsonOptions(const json& options, const std::string& where, OptionMap& into) {
  if (!options.is_object()) return Error{where + ": \"options\" must be an object of option names and values"};
  for (const auto& [name, value] : options.items()) {
    const std::string key = name.rfind("--", 0) == 0 ? name.substr(2) : name;
    auto v = optionValue(value);
    if (!v) return Error{where + ": option '" + name + "': " + v.error().message};
    if (!v.value())
      into.erase(key);
    else
      into[key] = {*v.value()};
  }
  return {};
}

std::vector<std::string> canonical(const OptionMap& m) {
  std::vector<std::pair<std::string, std::vector<std::string>>> list(m.begin(), m.end());
  return canonicalBuildOptions(list);
}

double unixTime() { return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count(); }

std::string hostName() {
  char name[256] = {};
  if (::gethostname(name, sizeof name - 1) != 0) return "unknown";
  return name;
}

// The figures of a built asset, from its manifest.
void readAssetFigures(const std::string& folder, AssetStatus& s) {
  auto text = readFileBytes((fs::path(folder) / "manifest.json").string());
  if (!text) return;
  auto m = manifestFromJson(text.value(), folder);
  if (!m) return;
  s.triangles.clear();
  for (const AssetLod& l : m.value().lods) s.triangles.push_back(l.triangles);
  s.map_bytes = 0;
  for (const AssetLod& l : m.value().lods)
    for (const MapEntry& e : l.maps)
      if (const auto it = m.value().files.find(e.file); it != m.value().files.end()) s.map_bytes += it->second.bytes;
}

// The build's own last error line in its log ("aplod build: ..."), else `fallback`.
std::string buildError(const std::string& log, const std::string& fallback) {
  auto text = readFileBytes(log);
  if (!text) return fallback;
  std::string last;
  LineReader lines(text.value());
  for (std::string_view line; lines.next(line);)
    for (const std::string_view prefix : {"aplod build: ", "aplod sweep: "})
      if (line.substr(0, prefix.size()) == prefix && line.find(": warning: ") == std::string_view::npos)
        last = std::string(line.substr(prefix.size()));
  return last.empty() ? fallback : last;
}

// A 128 px picture of the full mesh (the asset's lod 0, as the sweep's reference renders it).
Result<void> writeThumbnail(const std::string& folder, const std::string& png, int threads) {
  auto asset = readAsset(folder);
  if (!asset) return asset.error();
  auto device = EmbreeDevice::create(threads);
  if (!device) return device.error();
  const Mesh& full = asset.value().meshes.front();
  auto fine = FineSurface::build(device.value(), full);
  if (!fine) return fine.error();
  const Camera camera = makeCamera(asset.value().manifest.sphere, full, 30, 25, 120, 128, 128);
  const ReferenceRender render =
      renderReference(fine.value(), asset.value().manifest.material, camera, directionFromAngles(60, 50), 4);
  Image image = render.image;
  // Uncovered pixels white, as the report's pages are.
  std::vector<float> rgb = toneMapped(image, referenceExposure(image));
  for (size_t i = 0; i < image.pixelCount(); ++i)
    for (int c = 0; c < 3; ++c) rgb[3 * i + c] = rgb[3 * i + c] + (1 - image.coverage[i]);
  return writePng(png, image.width, image.height, rgb);
}

}  // namespace

std::vector<std::string> canonicalBuildOptions(
    const std::vector<std::pair<std::string, std::vector<std::string>>>& options) {
  std::vector<std::pair<std::string, std::vector<std::string>>> sorted = options;
  std::stable_sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<std::string> out;
  for (const auto& [name, values] : sorted) {
    if (values.size() == 1 && values.front().empty()) {
      out.push_back("--" + name);
      continue;
    }
    for (const std::string& v : values) out.push_back("--" + name + "=" + v);
  }
  return out;
}

Result<std::vector<BatchAsset>> readBatchList(const std::string& list, const std::vector<std::string>& options,
                                              const BuildOptionCheck& check) {
  std::error_code ec;
  const fs::path path = fs::absolute(list, ec);
  if (ec || !fs::exists(path, ec)) return fileError(list, "no such file or folder");
  const OptionMap batch_options = optionMap(options);
  struct Entry {
    std::string mesh, name, where;
    OptionMap options;
  };
  std::vector<Entry> entries;
  const fs::path base = fs::is_directory(path) ? path : path.parent_path();
  auto resolve = [&](const std::string& p) {
    return (fs::path(p).is_absolute() ? fs::path(p) : base / p).lexically_normal().string();
  };
  if (fs::is_directory(path)) {
    std::vector<fs::path> files;
    for (const fs::directory_entry& e : fs::directory_iterator(path, ec))
      if (e.is_regular_file() && isMeshFile(e.path())) files.push_back(e.path());
    if (ec) return fileError(list, "cannot list the folder: " + ec.message());
    std::sort(files.begin(), files.end());
    for (const fs::path& f : files) entries.push_back({f.string(), "", f.filename().string(), batch_options});
    if (entries.empty()) return fileError(list, "the folder holds no mesh files (.obj .ply .off .stl .gltf .glb)");
  } else {
    auto text = readFileBytes(path.string());
    if (!text) return text.error();
    std::string ext = path.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    if (ext == ".json") {
      json j;
      try {
        j = json::parse(text.value());
      } catch (const json::exception& e) {
        return fileError(list, std::string("not valid JSON: ") + e.what());
      }
      OptionMap defaults = batch_options;
      json assets = j;
      if (j.is_object()) {
        for (const auto& [key, value] : j.items())
          if (key != "options" && key != "assets")
            return fileError(list, "unknown key \"" + key + "\" (options, assets)");
        if (j.contains("options"))
          if (auto ok = mergeJsonOptions(j["options"], "\"options\"", defaults); !ok)
            return fileError(list, ok.error().message);
        assets = j.contains("assets") ? j["assets"] : json::array();
      }
      if (!assets.is_array()) return fileError(list, "\"assets\" must be an array");
      for (size_t i = 0; i < assets.size(); ++i) {
        const json& a = assets[i];
        const std::string where = "assets[" + std::to_string(i) + "]";
        Entry e{"", "", where, defaults};
        if (a.is_string()) {
          e.mesh = a.get<std::string>();
        } else if (a.is_object()) {
          for (const auto& [key, value] : a.items())
            if (key != "mesh" && key != "name" && key != "options")
              return fileError(list, where + ": unknown key \"" + key + "\" (mesh, name, options)");
          if (!a.contains("mesh") || !a["mesh"].is_string()) return fileError(list, where + ": needs \"mesh\", a path");
          e.mesh = a["mesh"].get<std::string>();
          if (a.contains("name")) {
            if (!a["name"].is_string()) return fileError(list, where + ": \"name\" must be a string");
            e.name = a["name"].get<std::string>();
          }
          if (a.contains("options"))
            if (auto ok = mergeJsonOptions(a["options"], where, e.options); !ok)
              return fileError(list, ok.error().message);
        } else {
          return fileError(list, where + " must be a path or an object with \"mesh\"");
        }
        entries.push_back(std::move(e));
      }
    } else {
      LineReader lines(text.value());
      for (std::string_view line; lines.next(line);) {
        const std::string_view entry = trim(stripComment(line));
        if (entry.empty()) continue;
        entries.push_back({std::string(entry), "", "line " + std::to_string(lines.lineNumber()), batch_options});
      }
    }
    if (entries.empty()) return fileError(list, "names no meshes");
  }
  std::vector<BatchAsset> assets;
  std::map<std::string, std::string> names;  // name -> where
  for (Entry& e : entries) {
    const std::string mesh = resolve(e.mesh);
    if (!fs::is_regular_file(mesh, ec)) return fileError(list, e.where + ": no such mesh file: " + mesh);
    const std::string name = e.name.empty() ? fs::path(mesh).stem().string() : e.name;
    // Any file name (spaces and all: every path the batch writes is quoted where it goes),
    // but control characters, which a CSV row or a log line could not hold.
    if (!isPlainFileName(name) ||
        std::any_of(name.begin(), name.end(), [](unsigned char c) { return c < 0x20 || c == 0x7f; }))
      return fileError(
          list, e.where + ": '" + name + "' is not a usable asset name (a file name without control characters)");
    if (const auto [it, fresh] = names.emplace(name, e.where); !fresh)
      return fileError(list, e.where + ": a second asset named '" + name + "' (also " + it->second +
                                 "); give each a \"name\" in a JSON list");
    BatchAsset a{name, mesh, canonical(e.options)};
    if (check)
      if (const auto problem = check(a.options)) return fileError(list, e.where + " (" + name + "): " + *problem);
    assets.push_back(std::move(a));
  }
  return assets;
}

uint64_t estimateBuildMemory(const std::string& mesh, const std::vector<std::string>& options) {
  size_t samples = 100000;
  const OptionMap m = optionMap(options);
  if (const auto it = m.find("hausdorff-samples"); it != m.end())
    samples = std::strtoull(it->second.back().c_str(), nullptr, 10);
  auto loaded = loadMesh(mesh);
  if (!loaded) {
    std::error_code ec;
    const auto bytes = fs::file_size(mesh, ec);
    return estimateLoadMemory(ec ? 0 : bytes);
  }
  return estimateMeshMemory(loaded.value(), samples);
}

namespace batch_detail {

bool upToDate(const BatchSettings& s, const BatchAsset& a) {
  const BatchPaths paths(s.out_dir, a.name);
  // The last build in this folder finished: one killed after the asset's commit but before
  // its GLB would otherwise pass with the GLB of an earlier build beside it.
  auto status = readStatus(paths.status());
  if (!status || (status.value().state != "ok" && status.value().state != "skipped")) return false;
  auto text = readFileBytes(paths.manifest());
  if (!text) return false;
  auto m = manifestFromJson(text.value(), paths.asset());
  if (!m || m.value().generator != s.generator || m.value().build_options != a.options) return false;
  std::error_code ec;
  if (!fs::is_regular_file(paths.glb(), ec)) return false;
  auto sha = sha256File(a.mesh);
  return sha && sha.value() == m.value().source.sha256;
}

AssetStatus buildOne(const BatchSettings& s, const BatchAsset& a, const std::string& slurm_task, const BatchLog& log) {
  const BatchPaths paths(s.out_dir, a.name);
  AssetStatus st;
  st.asset = a.name;
  st.state = "running";
  st.host = hostName();
  st.pid = static_cast<long>(::getpid());
  st.slurm_task = slurm_task;
  st.started = unixTime();
  if (auto ok = writeStatus(paths.status(), st); !ok) {
    st.state = "failed", st.error = ok.error().message;
    return st;
  }
  std::error_code ec;
  fs::remove(paths.log(), ec);
  std::vector<std::string> args = {
      "build", a.mesh, "-o", paths.asset(), "--glb", paths.glb(), "--force", "--threads", std::to_string(s.threads)};
  if (s.max_memory > 0) args.insert(args.end(), {"--max-memory", std::to_string(s.max_memory)});
  args.insert(args.end(), a.options.begin(), a.options.end());
  const ChildRun run = runChild(s.program, args, paths.log());
  st.seconds = run.seconds;
  st.peak_bytes = run.peak_bytes;
  if (!run.ok) {
    st.state = "failed";
    // A killed build wrote no error of its own; one that exited did.
    st.error = run.signal != 0 ? "the build was " + describeChildEnd(run)
                               : buildError(paths.log(), "the build ended with " + describeChildEnd(run));
  } else {
    st.state = "ok";
    readAssetFigures(paths.asset(), st);
    if (auto ok = writeThumbnail(paths.asset(), paths.thumbnail(), s.threads); !ok && log)
      log(a.name + ": no thumbnail: " + ok.error().message);
    if (s.sweep) {
      const ChildRun sweep = runChild(s.program,
                                      {"sweep", paths.asset(), "--out", paths.sweep(), "--sizes", s.sweep_sizes,
                                       "--threads", std::to_string(s.threads)},
                                      paths.log());
      if (!sweep.ok)
        st.state = "failed", st.error = buildError(paths.log(), "the sweep ended with " + describeChildEnd(sweep));
    }
  }
  st.finished = unixTime();
  if (auto ok = writeStatus(paths.status(), st); !ok) st.state = "failed", st.error = ok.error().message;
  if (log) log(a.name + ": " + st.state + ", " + secondsText(st.seconds) + (st.error.empty() ? "" : ": " + st.error));
  return st;
}

}  // namespace batch_detail

using namespace batch_detail;

Result<BatchResult> runBatch(const std::vector<BatchAsset>& assets, const BatchSettings& settings,
                             const BatchLog& log) {
  BatchSettings s = settings;
  std::error_code ec;
  s.out_dir = fs::absolute(s.out_dir, ec).lexically_normal().string();
  const bool slurm = s.scheduler == BatchSettings::Scheduler::Slurm;
  for (const char* sub : {"", "status", "logs", "thumbs", slurm ? "slurm" : ""}) {
    fs::create_directories(fs::path(s.out_dir) / sub, ec);
    if (ec) return fileError(s.out_dir, "cannot create the folder: " + ec.message());
  }
  auto folder_lock = BatchLock::take(s.out_dir);
  if (!folder_lock) return folder_lock.error();
  if (auto busy = slurmJobsActive(s.out_dir); !busy.empty())
    return fileError(s.out_dir, "the batch's Slurm jobs are still queued or running (" + busy +
                                    "); wait for them to end, or cancel them with scancel");
  BatchPlan plan;
  plan.settings = s;
  plan.all = assets;
  BatchResult result;
  for (const BatchAsset& a : assets) {
    if (!s.rebuild && upToDate(s, a)) {
      auto previous = readStatus(BatchPaths(s.out_dir, a.name).status());
      AssetStatus st = previous ? previous.value() : AssetStatus{};
      st.asset = a.name;
      st.state = "skipped";
      st.error.clear();
      readAssetFigures(BatchPaths(s.out_dir, a.name).asset(), st);
      if (auto ok = writeStatus(BatchPaths(s.out_dir, a.name).status(), st); !ok) return ok.error();
      ++result.skipped;
      if (log) log(a.name + ": skipped (up to date)");
    } else {
      plan.assets.push_back(a);
    }
  }
  if (slurm) return submitSlurm(plan, result, log);
  if (auto ok = writePlan(plan); !ok) return ok.error();

  // The local pool: up to `jobs` builds at once, their estimates together within max_memory
  // (each estimated by the worker that takes it, so that a long list's meshes are not all
  // loaded before the first build starts).
  std::mutex mutex;
  std::condition_variable changed;
  size_t next = 0, running = 0;
  uint64_t held = 0;
  std::vector<std::thread> workers;
  const int jobs = std::max(1, std::min<int>(s.jobs, static_cast<int>(plan.assets.size())));
  for (int w = 0; w < jobs; ++w)
    workers.emplace_back([&] {
      while (true) {
        size_t i;
        {
          std::lock_guard lock(mutex);
          if (next >= plan.assets.size()) return;
          i = next++;
        }
        const BatchAsset& a = plan.assets[i];
        const uint64_t need = s.max_memory > 0 ? estimateBuildMemory(a.mesh, a.options) : 0;
        {
          std::unique_lock lock(mutex);
          changed.wait(lock, [&] { return running == 0 || held + need <= s.max_memory; });
          ++running, held += need;
        }
        const AssetStatus st = buildOne(s, a, "", [&](const std::string& line) {
          std::lock_guard lock(mutex);
          if (log) log(line);
        });
        std::lock_guard lock(mutex);
        --running, held -= need;
        (st.state == "ok" ? result.ok : result.failed) += 1;
        changed.notify_all();
      }
    });
  for (std::thread& t : workers) t.join();
  if (auto ok = writeReport(plan); !ok) return ok.error();
  return result;
}

Result<void> runBatchTask(const std::string& out_dir, int task, const BatchLog& log) {
  auto plan = readPlan(out_dir);
  if (!plan) return plan.error();
  const BatchPlan& p = plan.value();
  const size_t chunk = p.chunk();
  const size_t begin = static_cast<size_t>(task) * chunk;
  if (task < 0 || begin >= p.assets.size())
    return fileError(planPath(out_dir),
                     "has no task " + std::to_string(task) + " (" + std::to_string(p.tasks()) + " tasks)");
  const char* job = std::getenv("SLURM_ARRAY_JOB_ID");
  const std::string slurm_task = job ? std::string(job) + "_" + std::to_string(task) : "";
  for (size_t i = begin; i < std::min(p.assets.size(), begin + chunk); ++i)
    buildOne(p.settings, p.assets[i], slurm_task, log);
  return {};
}

}  // namespace aplod
