#pragma once

#include <optional>
#include <string>
#include <utility>

#include <CLI/CLI.hpp>

namespace vo::cli {

// Parses a command's arguments. nullopt: go on with the command; otherwise
// the exit code to return at once: kExitOk after --help (CLI11 printed the
// help), kExitUsage after a usage error (CLI11 printed what was wrong).
std::optional<int> ParseArguments(CLI::App& app, int argc, char** argv);

// "KEY=VALUE" of a repeated option such as --tag or --method-option; throws
// InputError naming the option when there is no '=' or no key.
std::pair<std::string, std::string> SplitKeyValue(const std::string& text, const char* option);

}  // namespace vo::cli
