#include "cli/arguments.h"

#include <cstdio>
#include <cstdlib>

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

std::pair<std::string, std::string> SplitKeyValue(const std::string& text, const char* option) {
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0) throw InputError(std::string(option) + " " + text + ": expected KEY=VALUE");
  return {text.substr(0, eq), text.substr(eq + 1)};
}

}  // namespace vo::cli
