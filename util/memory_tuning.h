#pragma once

namespace vo {

// Keeps freed large blocks in the process heap instead of returning them to
// the kernel. On the Firecracker VMs this project runs on, first-touching a
// fresh page costs ~3 ms per MB (measured: 300 ms to fill 96 MB, 4 ms when the
// memory is reused), so a million-pose evaluation that allocates and frees
// trajectory-sized buffers would spend most of its time in page faults.
// Called once at the start of the vo-bench executable and the benchmarks.
void KeepFreedMemoryInProcess();

}  // namespace vo
