#include "pipeline/batch_files.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "util/file_io.h"
#include "util/format.h"
#include "util/memory.h"
#include "verify/report_html.h"

namespace aplod {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

const char* schedulerName(BatchSettings::Scheduler s) {
  return s == BatchSettings::Scheduler::Slurm ? "slurm" : "local";
}

json assetsJson(const std::vector<BatchAsset>& assets) {
  json out = json::array();
  for (const BatchAsset& a : assets) out.push_back({{"name", a.name}, {"mesh", a.mesh}, {"options", a.options}});
  return out;
}

std::vector<BatchAsset> assetsFrom(const json& j) {
  std::vector<BatchAsset> out;
  for (const json& a : j)
    out.push_back({a.at("name").get<std::string>(), a.at("mesh").get<std::string>(),
                   a.at("options").get<std::vector<std::string>>()});
  return out;
}

// A file name as one segment of a relative URL: every byte but the unreserved ones
// percent-encoded (a '#' or '?' in a name would otherwise end the path).
std::string urlSegment(const std::string& name) {
  static const char* kHex = "0123456789ABCDEF";
  std::string out;
  for (unsigned char c : name) {
    if (std::isalnum(c) || c == '-' || c == '.' || c == '_' || c == '~')
      out += static_cast<char>(c);
    else
      out += {'%', kHex[c >> 4], kHex[c & 15]};
  }
  return out;
}

// A CSV field, quoted where it must be.
std::string csvField(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c == '\n' ? ' ' : c);
  return out + "\"";
}

}  // namespace

Result<BatchLock> BatchLock::take(const std::string& out_dir) {
  const std::string path = (fs::path(out_dir) / ".batch.lock").string();
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) return fileError(path, std::string("cannot open the batch's lock: ") + std::strerror(errno));
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    char pid[32] = {};
    const ssize_t n = ::pread(fd, pid, sizeof pid - 1, 0);
    ::close(fd);
    return fileError(out_dir,
                     "another aplod batch is working on this folder" +
                         (n > 0 ? " (process " + std::string(pid, static_cast<size_t>(n)) + ")" : std::string()) +
                         "; wait for it to end");
  }
  // The pid is for a second batch's message alone: a failure to record it is no error.
  const std::string self = std::to_string(::getpid());
  const bool recorded = ::ftruncate(fd, 0) == 0 && ::pwrite(fd, self.data(), self.size(), 0) >= 0;
  (void)recorded;
  return BatchLock(fd);
}

BatchLock::~BatchLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the lock
}

std::string planPath(const std::string& out_dir) { return (fs::path(out_dir) / "batch.json").string(); }

Result<void> writePlan(const BatchPlan& p) {
  const BatchSettings& s = p.settings;
  json j = {{"format", "aplod-batch"},
            {"generator", s.generator},
            {"program", s.program},
            {"out_dir", s.out_dir},
            {"scheduler", schedulerName(s.scheduler)},
            {"threads", s.threads},
            {"jobs", s.jobs},
            {"chunk", s.chunk},
            {"max_memory", s.max_memory},
            {"task_memory", s.task_memory},
            {"sweep", s.sweep},
            {"sweep_sizes", s.sweep_sizes},
            {"all", assetsJson(p.all)},
            {"build", assetsJson(p.assets)},
            {"array_job", p.array_job},
            {"gather_job", p.gather_job}};
  return writeFileAtomic(planPath(s.out_dir), j.dump(1) + "\n");
}

Result<BatchPlan> readPlan(const std::string& out_dir) {
  const std::string path = planPath(out_dir);
  auto text = readFileBytes(path);
  if (!text) return text.error();
  try {
    const json j = json::parse(text.value());
    if (j.value("format", "") != "aplod-batch") return fileError(path, "not an aplod batch plan");
    BatchPlan p;
    BatchSettings& s = p.settings;
    s.generator = j.at("generator").get<std::string>();
    s.program = j.at("program").get<std::string>();
    s.out_dir = j.at("out_dir").get<std::string>();
    s.scheduler = j.at("scheduler").get<std::string>() == "slurm" ? BatchSettings::Scheduler::Slurm
                                                                  : BatchSettings::Scheduler::Local;
    s.threads = j.at("threads").get<int>();
    s.jobs = j.at("jobs").get<int>();
    s.chunk = j.at("chunk").get<int>();
    s.max_memory = j.at("max_memory").get<uint64_t>();
    s.task_memory = j.at("task_memory").get<uint64_t>();
    s.sweep = j.at("sweep").get<bool>();
    s.sweep_sizes = j.at("sweep_sizes").get<std::string>();
    p.all = assetsFrom(j.at("all"));
    p.assets = assetsFrom(j.at("build"));
    p.array_job = j.at("array_job").get<std::string>();
    p.gather_job = j.at("gather_job").get<std::string>();
    return p;
  } catch (const json::exception& e) {
    return fileError(path, std::string("not a readable batch plan: ") + e.what());
  }
}

Result<void> writeStatus(const std::string& path, const AssetStatus& st) {
  const json j = {{"asset", st.asset},
                  {"state", st.state},
                  {"seconds", st.seconds},
                  {"started", st.started},
                  {"finished", st.finished},
                  {"peak_bytes", st.peak_bytes},
                  {"triangles", st.triangles},
                  {"map_bytes", st.map_bytes},
                  {"error", st.error},
                  {"host", st.host},
                  {"pid", st.pid},
                  {"slurm_task", st.slurm_task}};
  return writeFileAtomic(path, j.dump(1) + "\n");
}

Result<AssetStatus> readStatus(const std::string& path) {
  auto text = readFileBytes(path);
  if (!text) return text.error();
  try {
    const json j = json::parse(text.value());
    AssetStatus st;
    st.asset = j.at("asset").get<std::string>();
    st.state = j.at("state").get<std::string>();
    st.seconds = j.at("seconds").get<double>();
    st.started = j.at("started").get<double>();
    st.finished = j.at("finished").get<double>();
    st.peak_bytes = j.at("peak_bytes").get<uint64_t>();
    st.triangles = j.at("triangles").get<std::vector<size_t>>();
    st.map_bytes = j.at("map_bytes").get<uint64_t>();
    st.error = j.at("error").get<std::string>();
    st.host = j.at("host").get<std::string>();
    st.pid = j.at("pid").get<long>();
    st.slurm_task = j.at("slurm_task").get<std::string>();
    return st;
  } catch (const json::exception& e) {
    return fileError(path, std::string("not a readable status file: ") + e.what());
  }
}

BatchResult countStates(const BatchPlan& plan) {
  BatchResult r;
  r.array_job = plan.array_job, r.gather_job = plan.gather_job;
  for (const BatchAsset& a : plan.all) {
    auto st = readStatus(BatchPaths(plan.settings.out_dir, a.name).status());
    const std::string state = st ? st.value().state : "failed";
    r.ok += state == "ok", r.skipped += state == "skipped", r.failed += state != "ok" && state != "skipped";
  }
  return r;
}

Result<void> writeReport(const BatchPlan& plan) {
  const std::string& out = plan.settings.out_dir;
  std::string csv = "asset,status,seconds,peak_mib,levels,triangles,map_bytes,error\n";
  std::string rows;
  size_t ok = 0, failed = 0, skipped = 0;
  double seconds = 0;
  for (const BatchAsset& a : plan.all) {
    const BatchPaths paths(out, a.name);
    AssetStatus st;
    if (auto read = readStatus(paths.status()))
      st = read.value();
    else
      st.asset = a.name, st.state = "failed", st.error = "no status: the asset's build never started";
    if (st.state == "running") st.state = "failed", st.error = "its build did not finish (the process was lost)";
    ok += st.state == "ok", skipped += st.state == "skipped", failed += st.state == "failed";
    if (st.state == "ok") seconds += st.seconds;
    std::string triangles;
    for (size_t t : st.triangles) triangles += (triangles.empty() ? "" : " ") + std::to_string(t);
    const double peak_mib = double(st.peak_bytes) / double(1 << 20);
    csv += csvField(a.name) + "," + st.state + "," + fixed(st.seconds, 2) + "," + fixed(peak_mib, 1) + "," +
           std::to_string(st.triangles.size()) + "," + triangles + "," + std::to_string(st.map_bytes) + "," +
           csvField(st.error) + "\n";
    std::error_code ec;
    const bool thumb = fs::is_regular_file(paths.thumbnail(), ec),
               sweep = fs::is_regular_file(paths.sweep() + "/index.html", ec),
               glb = fs::is_regular_file(paths.glb(), ec);
    std::string levels;
    for (size_t t : st.triangles) levels += (levels.empty() ? "" : " / ") + withCommas(t);
    rows += "<tr class=\"" + st.state + "\"><td>" +
            (thumb ? "<img src=\"thumbs/" + urlSegment(a.name) + ".png\" width=128 height=128 alt=\"\">" : "") +
            "</td><td><b>" + htmlEscape(a.name) + "</b><br><small>" + htmlEscape(a.mesh) + "</small></td><td>" +
            st.state + "</td><td>" + (st.state == "skipped" && st.seconds == 0 ? "" : fixed(st.seconds, 1) + " s") +
            "</td><td>" + (st.peak_bytes ? fixed(peak_mib, 0) + " MiB" : "") + "</td><td>" + levels + "</td><td>" +
            (st.map_bytes ? memoryText(st.map_bytes) : "") + "</td><td>" +
            (glb ? "<a href=\"" + urlSegment(a.name) + ".glb\">glb</a> " : "") +
            (sweep ? "<a href=\"" + urlSegment(a.name) + ".sweep/index.html\">sweep</a> " : "") + "<a href=\"logs/" +
            urlSegment(a.name) + ".log\">log</a></td><td>" + htmlEscape(st.error) + "</td></tr>\n";
  }
  if (auto written = writeFileAtomic((fs::path(out) / "batch.csv").string(), csv); !written) return written.error();
  const std::string html =
      "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>aplod batch</title>\n<style>\n"
      "body{font-family:system-ui,sans-serif;margin:1.5em}table{border-collapse:collapse}"
      "td,th{border-bottom:1px solid #ddd;padding:4px 8px;text-align:left;vertical-align:middle}"
      "tr.failed td{background:#fde8e8}tr.skipped td{color:#555}small{color:#777}\n</style></head><body>\n"
      "<h1>aplod batch</h1>\n<p>" +
      std::to_string(plan.all.size()) + " assets: " + std::to_string(ok) + " built, " + std::to_string(skipped) +
      " up to date (skipped), " + std::to_string(failed) + " failed; " + secondsText(seconds) +
      " of builds. Scheduler: " + schedulerName(plan.settings.scheduler) + ", " +
      std::to_string(plan.settings.threads) + (plan.settings.threads == 1 ? " thread" : " threads") +
      " per build. <a href=\"batch.csv\">batch.csv</a></p>\n"
      "<table><tr><th></th><th>asset</th><th>status</th><th>time</th><th>peak memory</th><th>triangles per "
      "level</th><th>maps</th><th>files</th><th>error</th></tr>\n" +
      rows + "</table>\n</body></html>\n";
  return writeFileAtomic((fs::path(out) / "index.html").string(), html);
}

}  // namespace aplod
