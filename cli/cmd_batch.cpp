#include <filesystem>
#include <iostream>
#include <thread>

#include "cli/cli.h"
#include "pipeline/batch.h"
#include "util/memory.h"

namespace aplod::cli {

namespace {

namespace fs = std::filesystem;

// The batch's own options and the global ones: what is not passed through to the builds.
const std::vector<std::string_view> kBatchOwn = {
    "output",    "scheduler", "jobs",    "max-memory", "rebuild", "sweep",  "sweep-sizes", "chunk", "task-memory",
    "partition", "time",      "dry-run", "status",     "task",    "gather", "threads",     "help"};

// Exit status: the number of failed assets, at most 125 (126 and up mean other things to a shell).
int failedStatus(size_t failed) { return static_cast<int>(std::min<size_t>(failed, 125)); }

void printLine(const std::string& line) { std::cout << "batch: " << line << "\n" << std::flush; }

}  // namespace

int runBatch(const ParsedArgs& args) {
  const CommandSpec* command = findCommand("batch");
  const int modes = args.given("status") + args.given("task") + args.given("gather");
  if (modes > 1) return usageError(command, "--status, --task and --gather exclude each other");
  if (modes == 1) {
    if (args.positional.size() != 1) return usageError(command, "give the batch's folder (OUTDIR) as the argument");
    const std::string dir = args.positional[0];
    if (args.given("status")) {
      auto text = batchStatus(dir);
      if (!text) {
        std::cerr << "aplod batch: " << text.error().message << "\n";
        return kExitFailure;
      }
      std::cout << text.value();
      return kExitOk;
    }
    if (args.given("task")) {
      auto ok = runBatchTask(dir, static_cast<int>(args.integer("task")), printLine);
      if (!ok) {
        std::cerr << "aplod batch: " << ok.error().message << "\n";
        return kExitFailure;
      }
      return kExitOk;
    }
    auto result = gatherBatch(dir, printLine);
    if (!result) {
      std::cerr << "aplod batch: " << result.error().message << "\n";
      return kExitFailure;
    }
    printLine(std::to_string(result.value().ok) + " built, " + std::to_string(result.value().skipped) + " skipped, " +
              std::to_string(result.value().failed) + " failed -> " + dir + "/index.html");
    return failedStatus(result.value().failed);
  }
  if (args.positional.size() != 1) return usageError(command, "give one LIST (a text file, a folder or a JSON file)");
  if (!args.given("output")) return usageError(command, "missing -o OUTDIR");

  BatchSettings s;
  s.out_dir = args.text("output");
  std::error_code ec;
  s.program = fs::read_symlink("/proc/self/exe", ec).string();
  if (ec) return usageError(command, "cannot find the aplod executable (/proc/self/exe): " + ec.message());
  s.generator = "aplod " + version();
  // Independent builds use cores better than threads within one build (two one-thread
  // builds at once beat one two-thread build by 1.30x: docs/figures/batch.csv), so by
  // default every build gets one thread and there are as many at once as cores (on Slurm,
  // one CPU a task and no throttle); given one of the two, the other fills the cores.
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const bool slurm_scheduler = args.text("scheduler") == "slurm";
  s.threads = args.given("threads")                    ? args.threads
              : args.given("jobs") && !slurm_scheduler ? std::max(1, cores / static_cast<int>(args.integer("jobs")))
                                                       : 1;
  s.jobs = args.given("jobs") ? static_cast<int>(args.integer("jobs"))
           : slurm_scheduler  ? 100000  // every task at once, as the cluster allows
                              : std::max(1, cores / s.threads);
  s.chunk = static_cast<int>(args.integer("chunk"));
  s.rebuild = args.given("rebuild");
  s.sweep = args.given("sweep");
  s.sweep_sizes = args.text("sweep-sizes");
  if (std::string bad; !parseNumberList(s.sweep_sizes, 1, 16384, bad))
    return usageError(command, "--sweep-sizes: '" + bad + "' is not a size in pixels");
  s.scheduler = args.text("scheduler") == "slurm" ? BatchSettings::Scheduler::Slurm : BatchSettings::Scheduler::Local;
  s.dry_run = args.given("dry-run");
  s.partition = args.text("partition");
  s.time_limit = args.text("time");
  if (s.scheduler == BatchSettings::Scheduler::Local)
    for (const char* option : {"chunk", "task-memory", "partition", "time", "dry-run"})
      if (args.given(option)) return usageError(command, std::string("--") + option + " goes with --scheduler slurm");
  auto max_memory = parseMemorySize(args.text("max-memory"));
  if (!max_memory) return usageError(command, "--max-memory: " + max_memory.error().message);
  s.max_memory = max_memory.value();
  if (args.text("task-memory") != "auto") {
    auto task_memory = parseMemorySize(args.text("task-memory"));
    if (!task_memory || task_memory.value() == 0)
      return usageError(command,
                        "--task-memory: " + (task_memory ? std::string("give a size") : task_memory.error().message));
    s.task_memory = task_memory.value();
  }
  // The build options, checked here as aplod build would parse them; the list's own are
  // checked the same way as it is read.
  const std::vector<std::string> options = args.canonicalOptions(kBatchOwn);
  const BuildOptionCheck check = [](const std::vector<std::string>& given) -> std::optional<std::string> {
    for (const std::string& o : given)
      if (auto problem = optionProblem(batchBuildOptions(), o)) return problem;
    return std::nullopt;
  };
  auto assets = readBatchList(args.positional[0], options, check);
  if (!assets) {
    std::cerr << "aplod batch: " << assets.error().message << "\n";
    return kExitFailure;
  }
  auto result = aplod::runBatch(assets.value(), s, printLine);
  if (!result) {
    std::cerr << "aplod batch: " << result.error().message << "\n";
    return kExitFailure;
  }
  const BatchResult& r = result.value();
  if (s.scheduler == BatchSettings::Scheduler::Slurm) {
    for (const std::string& script : r.scripts) printLine("wrote " + script);
    return kExitOk;
  }
  printLine(std::to_string(r.ok) + " built, " + std::to_string(r.skipped) + " skipped, " + std::to_string(r.failed) +
            " failed -> " + (fs::path(s.out_dir) / "index.html").string());
  return failedStatus(r.failed);
}

}  // namespace aplod::cli
