#include "cli/arguments.h"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <thread>

#include "cli/commands.h"
#include "util/did_you_mean.h"
#include "util/input_error.h"

namespace vo::cli {
namespace {

// An argument that looks like an option (and not like a negative number).
bool LooksLikeOption(const std::string& arg) {
  if (arg.size() < 2 || arg[0] != '-') return false;
  char* end = nullptr;
  std::strtod(arg.c_str(), &end);
  return end == nullptr || *end != '\0';
}

std::vector<std::string> OptionNames(const CLI::App& app) {
  std::vector<std::string> names;
  for (const CLI::Option* option : app.get_options()) {
    for (const std::string& l : option->get_lnames()) names.push_back("--" + l);
    for (const std::string& s : option->get_snames()) names.push_back("-" + s);
  }
  return names;
}

}  // namespace

std::optional<int> ParseArguments(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return app.exit(e) == 0 ? kExitOk : kExitUsage;
  } catch (const CLI::ParseError& e) {
    // An option the command does not have is the likeliest mistake, and
    // CLI11 may report something else first (a required option "missing"
    // because its name was mistyped): name the unknown option and the
    // closest real one.
    for (const std::string& arg : app.remaining()) {
      if (!LooksLikeOption(arg)) continue;
      const std::string name = arg.substr(0, arg.find('='));
      if (app.get_option_no_throw(name) != nullptr) continue;
      const std::string hint = DidYouMean(name, OptionNames(app), false);
      std::fprintf(stderr, "%s: error: unknown option %s%s\nRun with --help for the options.\n", app.get_name().c_str(),
                   name.c_str(), hint.empty() ? "" : ("; " + hint).c_str());
      return kExitUsage;
    }
    return app.exit(e) == 0 ? kExitOk : kExitUsage;
  }
  return std::nullopt;
}

namespace {

template <typename T>
CLI::Option* AddCheckedCount(CLI::App& app, const std::string& name, T& value, const std::string& help,
                             long long minimum, long long maximum, const std::string& why_maximum) {
  // Read as text and parsed here, so that the message quotes what was typed
  // (CLI11 would clamp 99999999999999999999 to 9223372036854775807 first).
  CLI::Option* option = app.add_option_function<std::string>(
      name,
      [&value, name, minimum, maximum, why_maximum](const std::string& given) {
        long long parsed = 0;
        const char* end = given.data() + given.size();
        const auto [stop, error] = std::from_chars(given.data(), end, parsed);
        const bool integer = stop == end && error != std::errc::invalid_argument;  // out of range is still one
        if (!integer || error != std::errc() || parsed < minimum || parsed > maximum) {
          throw InputError(name + " " + given + ": expected " + (integer ? "" : "an integer ") +
                           std::to_string(minimum) + ".." + std::to_string(maximum) +
                           (why_maximum.empty() ? "" : " (" + why_maximum + ")"));
        }
        value = static_cast<T>(parsed);
      },
      help);
  option->type_name("INT");
  option->default_str(std::to_string(value));
  return option;
}

}  // namespace

CLI::Option* AddCount(CLI::App& app, const std::string& name, std::size_t& value, const std::string& help,
                      std::size_t minimum, std::size_t maximum, const std::string& why_maximum) {
  constexpr auto kLongMax = static_cast<std::size_t>(std::numeric_limits<long long>::max());
  return AddCheckedCount(app, name, value, help, static_cast<long long>(std::min(minimum, kLongMax)),
                         static_cast<long long>(std::min(maximum, kLongMax)), why_maximum);
}

CLI::Option* AddCount(CLI::App& app, const std::string& name, int& value, const std::string& help, int minimum,
                      int maximum, const std::string& why_maximum) {
  return AddCheckedCount(app, name, value, help, minimum, maximum, why_maximum);
}

int MaxParallelJobs() { return 8 * static_cast<int>(std::max(1u, std::thread::hardware_concurrency())); }

std::string MaxParallelJobsReason() {
  return "8 per core of the " + std::to_string(std::max(1u, std::thread::hardware_concurrency())) +
         " cores of this machine";
}

std::pair<std::string, std::string> SplitKeyValue(const std::string& text, const char* option) {
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0) throw InputError(std::string(option) + " " + text + ": expected KEY=VALUE");
  return {text.substr(0, eq), text.substr(eq + 1)};
}

}  // namespace vo::cli
