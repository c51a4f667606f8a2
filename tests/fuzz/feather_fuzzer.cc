// libFuzzer entry point for the Arrow IPC reader: any input must either read
// or throw InputError; anything else (a crash, a sanitizer report, another
// exception type, an allocation past libFuzzer's malloc limit) is a finding.

#include <cstddef>
#include <cstdint>
#include <span>

#include "loaders/arrow_ipc.h"
#include "util/input_error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const vo::ArrowTable table = vo::ReadFeatherBuffer(std::span<const std::uint8_t>(data, size), "fuzz.feather");
    for (const vo::ArrowColumn& column : table.columns) {
      // The invariants callers rely on: one value and one validity flag per row.
      if (column.valid.size() != table.num_rows ||
          column.ints.size() + column.doubles.size() + column.strings.size() != table.num_rows) {
        __builtin_trap();
      }
    }
  } catch (const vo::InputError&) {
  }
  return 0;
}
