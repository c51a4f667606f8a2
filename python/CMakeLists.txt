# The vobench Python package: the pybind11 extension `vobench._core` over the
# libraries of every folder, and the pure-Python parts (python/vobench/*.py:
# the result types, the frame-pair dataset, pandas tables). In the build tree
# the package is assembled in build/python/vobench, so that
#   PYTHONPATH=build/python /usr/bin/python3 -c "import vobench"
# works without installing (docs/python.md).

pybind11_add_module(vobench_core MODULE NO_EXTRAS
  src/module.cc
  src/convert.cc
  src/metrics_bindings.cc
  src/dataset_bindings.cc
  src/store_bindings.cc)
# NO_EXTRAS: no LTO and no stripping, which pybind11 adds by default and which
# cost minutes of link time on two cores; visibility as pybind11 recommends.
set_target_properties(vobench_core PROPERTIES
  OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/vobench
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
target_include_directories(vobench_core PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(vobench_core PRIVATE vo_reports vo_benchmark vo_loaders vo_metrics vo_util
  nlohmann_json::nlohmann_json ${OpenCV_LIBS})
# The static libraries inside stay private to the module.
target_link_options(vobench_core PRIVATE -Wl,--exclude-libs,ALL)
vo_bench_set_warnings(vobench_core)

# The pure-Python modules next to the extension (re-copied when they change:
# configure_file makes them configure dependencies).
set(VO_BENCH_PYTHON_SOURCES __init__.py _results.py frame_pairs.py tables.py)
foreach(file ${VO_BENCH_PYTHON_SOURCES})
  configure_file(vobench/${file} ${CMAKE_CURRENT_BINARY_DIR}/vobench/${file} COPYONLY)
endforeach()

# `cmake --install build --prefix P` puts the package in
# P/lib/python3.X/dist-packages: on sys.path of Debian's /usr/bin/python3 for
# P = /usr/local (and of a venv made with --system-site-packages); any other
# prefix goes on PYTHONPATH or in a .pth file (docs/python.md).
set(VO_BENCH_PYTHON_INSTALL_DIR
    "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where `cmake --install` puts the vobench package, relative to the prefix")
install(TARGETS vobench_core LIBRARY DESTINATION ${VO_BENCH_PYTHON_INSTALL_DIR}/vobench COMPONENT python)
foreach(file ${VO_BENCH_PYTHON_SOURCES})
  install(FILES vobench/${file} DESTINATION ${VO_BENCH_PYTHON_INSTALL_DIR}/vobench COMPONENT python)
endforeach()
