#include "util/memory_tuning.h"

#include <malloc.h>

namespace vo {

void KeepFreedMemoryInProcess() {
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
}

}  // namespace vo
