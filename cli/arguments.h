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

// A count option (--jobs, --snippet, --max-plots, ...). CLI11 reads "-1" into
// an unsigned variable as a huge number, so the value is read signed and
// checked against [minimum, maximum] here: outside, an InputError
// "--jobs 100000: expected 1..16 (why)" names the option. `why_maximum`
// explains the upper bound when there is one.
CLI::Option* AddCount(CLI::App& app, const std::string& name, std::size_t& value, const std::string& help,
                      std::size_t minimum, std::size_t maximum, const std::string& why_maximum = "");
CLI::Option* AddCount(CLI::App& app, const std::string& name, int& value, const std::string& help, int minimum,
                      int maximum, const std::string& why_maximum = "");

// The most parallel jobs (run workers, render threads) any command starts:
// 8 per core. More cannot help (each job holds a backend, a prefetch thread
// and a sequence in memory), and 100000 threads end the process.
int MaxParallelJobs();
std::string MaxParallelJobsReason();

// "KEY=VALUE" of a repeated option such as --tag or --method-option; throws
// InputError naming the option when there is no '=' or no key.
std::pair<std::string, std::string> SplitKeyValue(const std::string& text, const char* option);

}  // namespace vo::cli
