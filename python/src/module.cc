// The extension module vobench._core. The package vobench (python/vobench)
// re-exports it with the parts written in Python on top.

#include <pybind11/pybind11.h>

#include "python/src/bindings.h"
#include "python/src/convert.h"
#include "util/memory_tuning.h"
#include "vo_bench/version.h"

PYBIND11_MODULE(_core, m) {
  m.doc() = "vo-bench's C++ core: metrics, datasets and results stores (see docs/python.md).";
  m.attr("__version__") = vo::kToolVersion;
  vo::python::RegisterErrors(m);
  vo::python::RegisterMetrics(m);
  vo::python::RegisterDatasets(m);
  vo::python::RegisterStores(m);
  m.def("keep_freed_memory_in_process", &vo::KeepFreedMemoryInProcess,
        "Keep freed large blocks in the process heap (as the vo-bench executable does at start): on VMs where "
        "first-touching a page is slow, repeated million-pose evaluations then reuse memory instead of faulting "
        "it in again. Process-wide; the memory is not returned to the system.");
}
