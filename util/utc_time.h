#pragma once

#include <string>

namespace vo {

// "YYYY-MM-DDTHH:MM:SSZ" now: the one form in which stores, run records and
// reports keep times, so that they sort as text and compare across hosts.
std::string UtcTimestamp();

}  // namespace vo
