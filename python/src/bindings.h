#pragma once

#include <pybind11/pybind11.h>

namespace vo::python {

// One function per part of the module, called once from module.cc.
void RegisterMetrics(pybind11::module_& m);   // metrics_bindings.cc
void RegisterDatasets(pybind11::module_& m);  // dataset_bindings.cc
void RegisterStores(pybind11::module_& m);    // store_bindings.cc

}  // namespace vo::python
