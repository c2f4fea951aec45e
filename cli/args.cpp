#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <thread>

#include "cli/cli.h"
#include "pipeline/batch.h"
#include "util/text_scan.h"

namespace aplod::cli {

namespace {

const OptionSpec* findOption(const std::vector<OptionSpec>& options, std::string_view name, char short_name) {
  for (const OptionSpec& o : options)
    if ((!name.empty() && o.name == name) || (short_name && o.short_name == short_name)) return &o;
  return nullptr;
}

std::string rangeMessage(const OptionSpec& o) { return numberText(o.min) + " to " + numberText(o.max); }

bool parseVec3(std::string_view text, glm::vec3& v) {
  for (int i = 0; i < 3; ++i) {
    const size_t comma = text.find(',');
    if ((i < 2) != (comma != std::string_view::npos)) return false;
    if (!parseNumber(trim(text.substr(0, comma)), v[i])) return false;
    text = i < 2 ? text.substr(comma + 1) : std::string_view{};
  }
  return true;
}

// Checks a value against its option's kind and range; returns an error message or "".
std::string checkValue(const OptionSpec& o, const std::string& value) {
  const std::string flag = flagName(o.name);
  switch (o.kind) {
    case OptionKind::Int: {
      long long v;
      if (!parseInteger(value, v)) return flag + " expects an integer, not '" + value + "'";
      if (v < o.min || v > o.max) return flag + " " + value + " is outside " + rangeMessage(o);
      return "";
    }
    case OptionKind::Real: {
      double v;
      if (!parseNumber(value, v) || !std::isfinite(v)) return flag + " expects a number, not '" + value + "'";
      if (v < o.min || v > o.max) return flag + " " + value + " is outside " + rangeMessage(o);
      return "";
    }
    case OptionKind::Vec3: {
      glm::vec3 v;
      if (!parseVec3(value, v)) return flag + " expects three comma-separated numbers, not '" + value + "'";
      for (int i = 0; i < 3; ++i)
        if (!(v[i] >= o.min && v[i] <= o.max))
          return flag + " " + value + ": each component must be " + rangeMessage(o);
      return "";
    }
    case OptionKind::Choice:
      if (std::find(o.choices.begin(), o.choices.end(), value) == o.choices.end())
        return flag + ": unknown value '" + value + "'";
      return "";
    case OptionKind::Text:
      if (value.empty()) return flag + " needs a value";
      return "";
    case OptionKind::Flag:
      return "";
  }
  return "";
}

}  // namespace

std::optional<std::string> optionProblem(const std::vector<OptionSpec>& options, const std::string& canonical) {
  if (canonical.rfind("--", 0) != 0) return "'" + canonical + "' is not an option";
  const size_t eq = canonical.find('=');
  const std::string name = canonical.substr(2, eq == std::string::npos ? std::string::npos : eq - 2);
  const OptionSpec* spec = findOption(options, name, 0);
  if (!spec || name.empty()) return "unknown option '--" + name + "'";
  if (spec->kind == OptionKind::Flag) {
    if (eq != std::string::npos) return flagName(name) + " takes no value (give it as true)";
    return std::nullopt;
  }
  if (eq == std::string::npos) return flagName(name) + " needs a value (" + std::string(spec->value_name) + ")";
  if (std::string problem = checkValue(*spec, canonical.substr(eq + 1)); !problem.empty()) return problem;
  return std::nullopt;
}

std::string ParsedArgs::text(std::string_view name) const {
  const auto it = values_.find(name);
  if (it != values_.end()) return it->second;
  for (const OptionSpec& o : command_->options)
    if (o.name == name) return std::string(o.default_value);
  return "";
}

long long ParsedArgs::integer(std::string_view name) const {
  long long v = 0;
  parseInteger(text(name), v);
  return v;
}

double ParsedArgs::real(std::string_view name) const {
  double v = 0;
  parseNumber(text(name), v);
  return v;
}

glm::vec3 ParsedArgs::vec3(std::string_view name) const {
  glm::vec3 v(0.0f);
  parseVec3(text(name), v);
  return v;
}

std::vector<std::string> splitCommas(const std::string& text) {
  std::vector<std::string> out;
  for (size_t begin = 0; begin <= text.size();) {
    const size_t end = std::min(text.find(',', begin), text.size());
    out.push_back(text.substr(begin, end - begin));
    begin = end + 1;
  }
  return out;
}

std::optional<std::vector<double>> parseNumberList(const std::string& text, double min, double max, std::string& bad) {
  std::vector<double> values;
  for (const std::string& item : splitCommas(text)) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !(v >= min && v <= max)) {
      bad = item;
      return std::nullopt;
    }
    values.push_back(v);
  }
  return values;
}

std::optional<glm::dvec2> parseAzimuthElevation(const std::string& text) {
  const size_t colon = text.find(':');
  if (colon == std::string::npos) return std::nullopt;
  const std::string az = text.substr(0, colon), el = text.substr(colon + 1);
  char* end = nullptr;
  const double a = std::strtod(az.c_str(), &end);
  if (az.empty() || *end != '\0' || !std::isfinite(a)) return std::nullopt;
  const double e = std::strtod(el.c_str(), &end);
  if (el.empty() || *end != '\0' || !std::isfinite(e) || e < -90 || e > 90) return std::nullopt;
  return glm::dvec2(a, e);
}

std::vector<std::string> ParsedArgs::all(std::string_view name) const {
  const auto it = all_.find(name);
  return it == all_.end() ? std::vector<std::string>{} : it->second;
}

std::vector<std::string> ParsedArgs::canonicalOptions(const std::vector<std::string_view>& leave_out) const {
  std::vector<std::pair<std::string, std::vector<std::string>>> given;
  for (const auto& [name, value] : values_) {
    if (std::find(leave_out.begin(), leave_out.end(), name) != leave_out.end()) continue;
    const auto values = all_.find(name);
    given.emplace_back(name, values == all_.end() ? std::vector<std::string>{""} : values->second);  // a flag: ""
  }
  // The form aplod batch compares the manifest's record with.
  return canonicalBuildOptions(given);
}

int parseArgs(const CommandSpec& command, const std::vector<std::string>& args, ParsedArgs& out) {
  out = ParsedArgs{};
  out.command_ = &command;
  out.threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  bool only_positional = false;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    if (only_positional || arg.size() < 2 || arg[0] != '-') {
      out.positional.push_back(arg);
      continue;
    }
    if (arg == "--") {
      only_positional = true;
      continue;
    }
    std::string name, value;
    bool has_value = false;
    const OptionSpec* spec = nullptr;
    if (arg[1] == '-') {
      const size_t eq = arg.find('=');
      name = arg.substr(2, eq == std::string::npos ? std::string::npos : eq - 2);
      if (eq != std::string::npos) value = arg.substr(eq + 1), has_value = true;
      spec = findOption(command.options, name, 0);
      if (!spec) spec = findOption(globalOptions(), name, 0);
    } else if (arg.size() == 2) {
      spec = findOption(command.options, "", arg[1]);
      if (!spec) spec = findOption(globalOptions(), "", arg[1]);
      if (spec) name = std::string(spec->name);
    }
    if (!spec) return usageError(&command, "unknown option '" + arg + "'");
    if (spec->kind == OptionKind::Flag) {
      if (has_value) return usageError(&command, flagName(name) + " takes no value");
      out.values_[name] = "1";
      continue;
    }
    if (!has_value) {
      if (i + 1 >= args.size())
        return usageError(&command, flagName(name) + " needs a value (" + std::string(spec->value_name) + ")");
      value = args[++i];
    }
    if (const std::string problem = checkValue(*spec, value); !problem.empty()) return usageError(&command, problem);
    out.values_[name] = value;
    out.all_[name].push_back(value);
  }
  if (out.given("help")) return kExitOk;
  if (out.given("threads")) out.threads = static_cast<int>(out.integer("threads"));
  for (const OptionSpec& o : command.options)
    if (o.required && !out.given(o.name)) return usageError(&command, flagName(o.name) + " is required");
  const size_t required = static_cast<size_t>(std::count_if(command.positional.begin(), command.positional.end(),
                                                            [](std::string_view p) { return p.front() != '['; }));
  if (out.positional.size() < required || out.positional.size() > command.positional.size()) {
    std::string names;
    for (std::string_view p : command.positional) names += " " + std::string(p);
    if (out.positional.size() < required) return usageError(&command, "missing" + names);
    return usageError(&command, "unexpected argument '" + out.positional[command.positional.size()] + "'");
  }
  return kExitOk;
}

}  // namespace aplod::cli
