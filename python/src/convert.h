#pragma once

// What every binding file shares: JSON to Python, the error classes, vectors
// handed to NumPy without a copy, and trajectories to and from arrays.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "metrics/alignment.h"
#include "metrics/protocol.h"
#include "metrics/trajectory.h"

namespace vo::python {

namespace py = pybind11;

// nlohmann::json to the Python value json.loads gives for its dump(): null,
// bool, int, float, str, list, dict. A NaN or infinite number becomes None, as
// dump() prints it; invalid UTF-8 is replaced, as the report writer does.
py::object ToPython(const nlohmann::json& j);

// vobench.InputError (a ValueError), vobench.OptionError and
// vobench.StoreError (both InputErrors), created once by RegisterErrors; the
// translator turns vo::InputError, vo::OptionError and vo::StoreError into
// them with the same message and the attributes `file` and `line` (None when
// the error names no file or line); an OptionError also carries `option`
// and `value` as the command line names them ("--rpe-unit", "km") and
// `keyword`, the vobench argument for that option ("rpe_unit").
void RegisterErrors(py::module_& m);
// Raises vobench.InputError with `message` (for checks made in the bindings).
[[noreturn]] void ThrowInputError(const std::string& message);

// The name a keyword argument gives: a str as it is, a vobench.Protocol as
// its id, a vobench enum (Alignment, RpeUnit, ...) as its command-line name.
// TypeError naming `keyword` for anything else.
std::string NameArg(const py::handle& value, const char* keyword);
// A vobench.Protocol or a protocol name; OptionError "--protocol X: unknown
// protocol; expected zerovo, kitti or evo; did you mean ..." otherwise.
const Protocol& ProtocolArg(const py::handle& value);

// A NumPy array over the contents of `values`, which it takes over: no copy.
// `shape`/`strides` describe the elements (strides in bytes); the default is
// one dimension of values.size() elements.
template <typename T>
py::array TakeVector(std::vector<T>&& values, const py::dtype& dtype, std::vector<py::ssize_t> shape = {},
                     std::vector<py::ssize_t> strides = {}) {
  auto owner = std::make_unique<std::vector<T>>(std::move(values));
  if (shape.empty()) {
    shape = {static_cast<py::ssize_t>(owner->size())};
    strides = {static_cast<py::ssize_t>(sizeof(T))};
  }
  void* data = owner->data();
  py::capsule free_when_done(owner.get(), [](void* p) { delete static_cast<std::vector<T>*>(p); });
  owner.release();
  return py::array(dtype, std::move(shape), std::move(strides), data, free_when_done);
}

template <typename T>
py::array TakeVector(std::vector<T>&& values) {
  return TakeVector(std::move(values), py::dtype::of<T>());
}

// A read-only N x 3 x 4 view [R | t] of the poses of `trajectory`, whose
// lifetime is tied to `owner` (the Python object holding the trajectory).
// Rigid3d stores R column-major then t: exactly a column-major 3 x 4 matrix.
py::array PosesView(const Trajectory& trajectory, py::handle owner);
// A read-only N x 3 view of the positions, tied to `owner`.
py::array PositionsView(const Trajectory& trajectory, py::handle owner);
// N x 4 x 4 homogeneous matrices, one copy.
py::array_t<double> PoseMatrices(const std::vector<Rigid3d>& poses);

// Poses from an array-like of shape N x 3 x 4, N x 4 x 4 or N x 12 (row-major
// [R | t]) of real numbers, any strides. Raises vobench.InputError naming
// `name` for another shape, a complex/bool/object/string dtype or a 4 x 4 whose
// last row is not 0 0 0 1; TypeError for an object that is not array-like.
std::vector<Rigid3d> PosesFromArray(const py::handle& array, const std::string& name);
// A 1-D int64 array of `expected` entries (stamps in ns, frame ids).
std::vector<std::int64_t> IntegersFromArray(const py::handle& array, std::size_t expected, const std::string& name);
// Seconds (float) to int64 ns, rounded to the nearest nanosecond.
std::vector<std::int64_t> SecondsToNanoseconds(const py::handle& array, std::size_t expected, const std::string& name);

// A Trajectory from a vobench.Trajectory (copied) or from arrays: poses as
// PosesFromArray, stamps in seconds or ns (not both), frame ids; then every
// check ReadTrajectory makes on a file (ValidateTrajectory).
Trajectory ToTrajectory(const py::handle& poses, const py::handle& stamps, const py::handle& stamps_ns,
                        const py::handle& frame_ids, const std::string& name);

}  // namespace vo::python
