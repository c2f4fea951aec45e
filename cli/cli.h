// The aplod command line: one table of commands (cli_table.cpp) drives parsing, `aplod
// help` and `aplod help CMD`; each command is a function over the libraries.
#pragma once

#include <chrono>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "gltf/gltf_export.h"
#include "util/format.h"
#include "util/progress.h"

namespace aplod::cli {

// Exit codes: 0 success, 1 bad input or failed work (a message names the file), 2 usage.
inline constexpr int kExitOk = 0, kExitFailure = 1, kExitUsage = 2;

enum class OptionKind { Flag, Int, Real, Text, Choice, Vec3 };

struct OptionSpec {
  std::string_view name;  // long name without the dashes
  char short_name = 0;    // e.g. 'o' for -o, or 0
  OptionKind kind = OptionKind::Text;
  std::string_view value_name;     // "N", "FILE"
  std::string_view default_value;  // shown in help and used when absent; empty: none
  double min = 0, max = 0;         // inclusive range of Int, Real and each Vec3 component
  std::string_view help;
  std::vector<std::string_view> choices;  // for Choice
  bool required = false;
};

// Table entries: an option with a value, and a flag.
OptionSpec option(std::string_view name, OptionKind kind, std::string_view value_name, std::string_view default_value,
                  std::string_view help, double min = 0, double max = 0);
OptionSpec requiredOption(char short_name, std::string_view name, std::string_view value_name, std::string_view help);
OptionSpec flagOption(char short_name, std::string_view name, std::string_view help);
OptionSpec choiceOption(std::string_view name, std::string_view default_value, std::vector<std::string_view> choices,
                        std::string_view help);

class ParsedArgs;
using RunFn = int (*)(const ParsedArgs&);

struct CommandSpec {
  std::string_view name;
  std::string_view synopsis;                 // "KIND -o FILE.ply"
  std::string_view summary;                  // one line for `aplod help`
  std::string_view description;              // paragraphs for `aplod help CMD`
  std::vector<std::string_view> positional;  // names of the positional arguments; "[NAME]" is optional
  std::vector<OptionSpec> options;
  RunFn run = nullptr;       // null: not available yet
  std::string_view arrives;  // what a not-yet-available command will bring
};

const std::vector<CommandSpec>& commands();
const CommandSpec* findCommand(std::string_view name);
// Options every command takes (--threads, --help).
const std::vector<OptionSpec>& globalOptions();

std::string version();
void printOverview(std::ostream& out);
void printCommandHelp(const CommandSpec& command, std::ostream& out);
// "aplod CMD: message" + the usage line, on stderr; returns kExitUsage.
int usageError(const CommandSpec* command, const std::string& message);

class ParsedArgs {
 public:
  std::vector<std::string> positional;
  int threads = 1;

  bool given(std::string_view name) const { return values_.count(name) > 0; }
  // The value given, else the option's default ("" if it has none).
  std::string text(std::string_view name) const;
  long long integer(std::string_view name) const;
  double real(std::string_view name) const;
  glm::vec3 vec3(std::string_view name) const;
  // Every value given for an option that may be repeated (--view A --view B), in order.
  std::vector<std::string> all(std::string_view name) const;
  // The options given, canonical: "--name" for a flag, "--name=value" for each value, by
  // name (a repeated option's values in their order); those in `leave_out` are left out.
  std::vector<std::string> canonicalOptions(const std::vector<std::string_view>& leave_out) const;

 private:
  friend int parseArgs(const CommandSpec&, const std::vector<std::string>&, ParsedArgs&);
  const CommandSpec* command_ = nullptr;
  std::map<std::string, std::string, std::less<>> values_;
  std::map<std::string, std::vector<std::string>, std::less<>> all_;
};

// What is wrong with one option given as "--name" or "--name=value" among `options`: not
// one of them, a flag with a value, a value out of its kind or range; none if nothing.
std::optional<std::string> optionProblem(const std::vector<OptionSpec>& options, const std::string& canonical);

// Fills `out` from the arguments after the command name; on a usage error prints it and
// returns kExitUsage, else kExitOk. "--flag value" and "--flag=value" are both accepted.
int parseArgs(const CommandSpec& command, const std::vector<std::string>& args, ParsedArgs& out);

// A progress line on stderr, drawn only on a terminal and only once the work has taken
// more than a second; cleared when done.
class ProgressLine {
 public:
  explicit ProgressLine(std::string label);
  ~ProgressLine();
  void update(double fraction);
  ProgressFn callback() {
    return [this](double f) { update(f); };
  }
  void done();

 private:
  std::string label_;
  std::chrono::steady_clock::time_point start_, last_draw_;
  bool terminal_ = false, drawn_ = false;
};

// "--name".
std::string flagName(std::string_view name);
// "AZ:EL" in degrees (finite; elevation in [-90, 90]) as (azimuth, elevation).
std::optional<glm::dvec2> parseAzimuthElevation(const std::string& text);
// "a,b,c" -> {"a", "b", "c"} (an empty text is one empty item).
std::vector<std::string> splitCommas(const std::string& text);
// A comma-separated list of numbers, each in [min, max]; none (with the first bad item in
// `bad`) where one is not.
std::optional<std::vector<double>> parseNumberList(const std::string& text, double min, double max, std::string& bad);

std::string vec3Text(glm::vec3 v, int digits = 3);

int runGen(const ParsedArgs& args);
int runInfo(const ParsedArgs& args);
int runDemo(const ParsedArgs& args);
int runBuild(const ParsedArgs& args);
int runBench(const ParsedArgs& args);
int runSweep(const ParsedArgs& args);
int runView(const ParsedArgs& args);
int runExport(const ParsedArgs& args);
int runBatch(const ParsedArgs& args);
// The canonical options of `aplod build` that shape the asset (AssetManifest::build_options).
std::vector<std::string> buildOptionsRecord(const ParsedArgs& args);
// The options of aplod build that aplod batch passes through to each build (all but where
// the output goes and how it is written).
const std::vector<OptionSpec>& batchBuildOptions();

// The glTF export behind `aplod export` and `aplod build --glb` (cli/cmd_export.cpp).
// Whether `path` reads as glTF (.glb or .gltf).
bool namesGltf(const std::string& path);
// The glTF options of `aplod export` and `aplod build --glb` (gltfExportOptions() in
// cli_table.cpp) into `options`, whose output is already set; the message where the output
// is no .glb (.gltf is refused) or --screen is malformed.
std::optional<std::string> gltfOptionsFrom(const ParsedArgs& args, GltfExportOptions& options);
// --texture-level auto|0|1|2 and --anisotropy auto|on|off.
GltfTextureChoice gltfTextureChoiceFrom(const ParsedArgs& args);
// Reads the asset folder and exports it; prints the summary or the error ("aplod COMMAND: ...").
int exportAssetToGlb(const std::string& command, const std::string& folder, const GltfExportOptions& options);

}  // namespace aplod::cli
