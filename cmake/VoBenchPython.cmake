# Finds what the vobench Python module needs and sets VO_BENCH_PYTHON_FOUND.
# Debian's packages (pybind11-dev, python3-numpy, python3-pandas, python3-torch)
# belong to /usr/bin/python3, which is not the first python3 on PATH when pyenv
# or a venv is active: prefer it unless Python3_EXECUTABLE is given.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter the vobench module is built for")
endif()
set(VO_BENCH_PYTHON_FOUND OFF)
find_package(Python3 3.9 COMPONENTS Interpreter Development.Module NumPy)
if(NOT Python3_FOUND)
  message(STATUS "vobench Python module not built: no Python 3 interpreter with headers and NumPy "
                 "(Debian: python3-dev python3-numpy)")
  return()
endif()
# pybind11's config uses the Python3 just found (its FindPython mode).
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(STATUS "vobench Python module not built: pybind11 not found (Debian: pybind11-dev)")
  return()
endif()
set(VO_BENCH_PYTHON_FOUND ON)
message(STATUS "vobench Python module: ${Python3_EXECUTABLE} (Python ${Python3_VERSION}, NumPy ${Python3_NumPy_VERSION}, "
               "pybind11 ${pybind11_VERSION})")
