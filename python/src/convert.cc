#include "python/src/convert.h"

#include <cmath>
#include <cstdio>
#include <cstddef>
#include <limits>

#include "benchmark/results_store.h"
#include "metrics/protocol.h"
#include "metrics/trajectory_io.h"
#include "util/did_you_mean.h"
#include "util/input_error.h"

namespace vo::python {
namespace {

// Created by RegisterErrors and never freed: the module lives as long as the
// interpreter, and the translator may run until then.
PyObject* g_input_error = nullptr;
PyObject* g_option_error = nullptr;
PyObject* g_store_error = nullptr;

py::str Utf8(const std::string& text) {
  PyObject* s = PyUnicode_DecodeUTF8(text.data(), static_cast<Py_ssize_t>(text.size()), "replace");
  if (s == nullptr) throw py::error_already_set();
  return py::reinterpret_steal<py::str>(s);
}

py::object MakeError(PyObject* type, const InputError& error) {
  py::object instance = py::reinterpret_borrow<py::object>(type)(Utf8(error.what()));
  instance.attr("file") = error.file().empty() ? py::none() : py::object(Utf8(error.file()));
  instance.attr("line") = error.line() == 0 ? py::none() : py::object(py::int_(error.line()));
  return instance;
}

// "--rpe-unit" is rpe_unit, "--t-start/--t-end" t_start/t_end: vobench's
// keywords are the options' names, but for the selection of Dataset.sequences.
std::string Keyword(const std::string& option) {
  if (option == "--sequence") return "ids";
  if (option == "--tag") return "tags";
  std::string keyword;
  for (std::size_t i = 0; i < option.size(); ++i) {
    if (option[i] == '-' && (i == 0 || option[i - 1] == '-' || option[i - 1] == '/')) continue;
    keyword += option[i] == '-' ? '_' : option[i];
  }
  return keyword;
}

// The dtype kinds that hold real numbers: float, signed and unsigned int.
void CheckRealDtype(const py::array& array, const std::string& name) {
  const char kind = array.dtype().kind();
  if (kind == 'f' || kind == 'i' || kind == 'u') return;
  ThrowInputError(name + ": found dtype " + py::str(array.dtype()).cast<std::string>() +
                  "; expected real numbers (a float or integer array)");
}

py::array AsArray(const py::handle& object, const std::string& name) {
  if (py::isinstance<py::array>(object)) return py::reinterpret_borrow<py::array>(object);
  // Lists, tuples, torch tensors (__array__): NumPy decides, and an object it
  // cannot make numeric becomes an object or string array rejected below.
  py::module_ numpy = py::module_::import("numpy");
  py::object converted;
  try {
    converted = numpy.attr("asarray")(object);
  } catch (py::error_already_set&) {
    throw py::type_error(name + ": expected an array-like of numbers, found " +
                         py::str(py::type::of(object)).cast<std::string>());
  }
  py::array array = py::reinterpret_borrow<py::array>(converted);
  if (array.ndim() == 0) {  // a scalar, None, a dict...: NumPy wraps it, but it holds no poses
    throw py::type_error(name + ": expected an array-like of numbers, found " +
                         py::str(py::type::of(object)).cast<std::string>());
  }
  return array;
}

std::string ShapeText(const py::array& array) {
  std::string text = "(";
  for (py::ssize_t d = 0; d < array.ndim(); ++d) text += (d ? ", " : "") + std::to_string(array.shape(d));
  return text + (array.ndim() == 1 ? ",)" : ")");
}

}  // namespace

std::string NameArg(const py::handle& value, const char* keyword) {
  if (py::isinstance<py::str>(value)) return value.cast<std::string>();
  if (py::isinstance<Protocol>(value)) return value.cast<const Protocol&>().Id();
  // The vobench enums carry their command-line names as `id`.
  if (py::hasattr(py::type::of(value), "__members__") && py::hasattr(value, "id")) {
    return py::str(value.attr("id")).cast<std::string>();
  }
  throw py::type_error(std::string(keyword) + ": expected a name (str) or a vobench enum, found " +
                       py::str(py::type::of(value)).cast<std::string>());
}

const Protocol& ProtocolArg(const py::handle& value) {
  if (py::isinstance<Protocol>(value)) return value.cast<const Protocol&>();
  const std::string name = NameArg(value, "protocol");
  const Protocol* protocol = FindProtocol(name);
  if (protocol == nullptr) throw OptionError("--protocol", name, "unknown protocol; " + ExpectedNames(name, ProtocolNames()));
  return *protocol;
}

py::object ToPython(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null:
    case nlohmann::json::value_t::discarded:
      return py::none();
    case nlohmann::json::value_t::boolean:
      return py::bool_(j.get<bool>());
    case nlohmann::json::value_t::number_integer:
      return py::int_(j.get<std::int64_t>());
    case nlohmann::json::value_t::number_unsigned:
      return py::int_(j.get<std::uint64_t>());
    case nlohmann::json::value_t::number_float: {
      const double v = j.get<double>();
      if (!std::isfinite(v)) return py::none();
      return py::float_(v);
    }
    case nlohmann::json::value_t::string:
      return Utf8(j.get_ref<const std::string&>());
    case nlohmann::json::value_t::array: {
      py::list list(j.size());
      std::size_t i = 0;
      for (const nlohmann::json& item : j) list[i++] = ToPython(item);
      return list;
    }
    case nlohmann::json::value_t::object: {
      py::dict dict;
      for (const auto& [key, value] : j.items()) dict[Utf8(key)] = ToPython(value);
      return dict;
    }
    case nlohmann::json::value_t::binary: {
      const auto& bytes = j.get_binary();
      return py::bytes(reinterpret_cast<const char*>(bytes.data()), bytes.size());
    }
  }
  return py::none();
}

void RegisterErrors(py::module_& m) {
  g_input_error = PyErr_NewExceptionWithDoc(
      "vobench.InputError",
      "Input vo-bench cannot use: the message is the command line's, \"FILE:LINE: found ...; expected ...\". "
      "Attributes file and line (None when not tied to one).",
      PyExc_ValueError, nullptr);
  g_option_error = PyErr_NewExceptionWithDoc(
      "vobench.OptionError",
      "An argument value vo-bench cannot use (an unknown name, an impossible number): the message is the command "
      "line's, \"--OPTION VALUE: ...\". Attributes option and value as the command line names them, and keyword, "
      "the vobench argument (\"--rpe-unit\" is rpe_unit).",
      g_input_error, nullptr);
  g_store_error = PyErr_NewExceptionWithDoc(
      "vobench.StoreError", "The results store cannot do what was asked (open, migrate, read).", g_input_error,
      nullptr);
  if (g_input_error == nullptr || g_option_error == nullptr || g_store_error == nullptr) {
    throw py::error_already_set();
  }
  m.add_object("InputError", py::handle(g_input_error));
  m.add_object("OptionError", py::handle(g_option_error));
  m.add_object("StoreError", py::handle(g_store_error));
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const StoreError& e) {
      PyErr_SetObject(g_store_error, MakeError(g_store_error, e).ptr());
    } catch (const OptionError& e) {
      py::object instance = MakeError(g_option_error, e);
      instance.attr("option") = e.option();
      instance.attr("value") = e.value();
      instance.attr("keyword") = Keyword(e.option());
      PyErr_SetObject(g_option_error, instance.ptr());
    } catch (const InputError& e) {
      PyErr_SetObject(g_input_error, MakeError(g_input_error, e).ptr());
    }
  });
}

void ThrowInputError(const std::string& message) { throw InputError(message); }

py::array PosesView(const Trajectory& trajectory, py::handle owner) {
  static_assert(sizeof(Rigid3d) == 12 * sizeof(double), "Rigid3d is a 3x4 block of doubles");
  const Rigid3d* first = trajectory.poses.data();
  const py::ssize_t n = static_cast<py::ssize_t>(trajectory.size());
  constexpr py::ssize_t d = sizeof(double);
  // Element (i, row, col) of the column-major [R | t] of pose i.
  py::array view(py::dtype::of<double>(), {n, py::ssize_t{3}, py::ssize_t{4}},
                 {static_cast<py::ssize_t>(sizeof(Rigid3d)), d, 3 * d},
                 n > 0 ? first->rotation.data() : nullptr, owner);
  py::detail::array_proxy(view.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return view;
}

py::array PositionsView(const Trajectory& trajectory, py::handle owner) {
  const py::ssize_t n = static_cast<py::ssize_t>(trajectory.size());
  py::array view(py::dtype::of<double>(), {n, py::ssize_t{3}},
                 {static_cast<py::ssize_t>(sizeof(Rigid3d)), static_cast<py::ssize_t>(sizeof(double))},
                 n > 0 ? trajectory.poses.front().translation.data() : nullptr, owner);
  py::detail::array_proxy(view.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return view;
}

py::array_t<double> PoseMatrices(const std::vector<Rigid3d>& poses) {
  const py::ssize_t n = static_cast<py::ssize_t>(poses.size());
  py::array_t<double> out({n, py::ssize_t{4}, py::ssize_t{4}});
  double* p = out.mutable_data();
  for (const Rigid3d& pose : poses) {
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) *p++ = pose.rotation(r, c);
      *p++ = pose.translation(r);
    }
    *p++ = 0.0;
    *p++ = 0.0;
    *p++ = 0.0;
    *p++ = 1.0;
  }
  return out;
}

std::vector<Rigid3d> PosesFromArray(const py::handle& object, const std::string& name) {
  const py::array array = AsArray(object, name);
  CheckRealDtype(array, name);
  const bool nx3x4 = array.ndim() == 3 && array.shape(1) == 3 && array.shape(2) == 4;
  const bool nx4x4 = array.ndim() == 3 && array.shape(1) == 4 && array.shape(2) == 4;
  const bool nx12 = array.ndim() == 2 && array.shape(1) == 12;
  if (!nx3x4 && !nx4x4 && !nx12) {
    ThrowInputError(name + ": found an array of shape " + ShapeText(array) +
                    "; expected poses of shape Nx3x4, Nx4x4 or Nx12 (row-major [R | t])");
  }
  // One conversion to C-contiguous doubles (a no-op for such input): strided,
  // Fortran-ordered, float32 and integer arrays all go through it.
  const auto values = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(array);
  if (!values) throw py::error_already_set();
  const std::size_t n = static_cast<std::size_t>(array.shape(0));
  const std::size_t stride = nx4x4 ? 16 : 12;
  const double* data = values.data();
  // Each pose is written once (no default construction first) and checked while in cache: a
  // million poses are 96 MB, and a second pass over them costs as much as the first.
  std::vector<Rigid3d> poses;
  poses.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double* m = data + i * stride;
    const Eigen::Map<const Eigen::Matrix<double, 3, 4, Eigen::RowMajor>> rt(m);
    const Rigid3d& pose = poses.emplace_back(rt.leftCols<3>(), rt.col(3));
    ValidatePose(pose, name, i);
    if (nx4x4 && !(m[12] == 0.0 && m[13] == 0.0 && m[14] == 0.0 && m[15] == 1.0)) {
      char row[128];
      std::snprintf(row, sizeof row, "%g %g %g %g", m[12], m[13], m[14], m[15]);
      ThrowInputError(name + " pose " + std::to_string(i) + ": found last row " + row +
                      "; expected 0 0 0 1 (a homogeneous rigid transform)");
    }
  }
  return poses;
}

std::vector<std::int64_t> IntegersFromArray(const py::handle& object, std::size_t expected, const std::string& name) {
  const py::array array = AsArray(object, name);
  const char kind = array.dtype().kind();
  if (kind != 'i' && kind != 'u') {
    ThrowInputError(name + ": found dtype " + py::str(array.dtype()).cast<std::string>() +
                    "; expected integers (int64 nanoseconds or frame ids)");
  }
  if (array.ndim() != 1 || static_cast<std::size_t>(array.shape(0)) != expected) {
    ThrowInputError(name + ": found an array of shape " + ShapeText(array) + "; expected (" + std::to_string(expected) +
                    ",), one per pose");
  }
  if (kind == 'u' && array.itemsize() == 8) {
    const auto u = py::array_t<std::uint64_t, py::array::c_style | py::array::forcecast>::ensure(array);
    for (py::ssize_t i = 0; i < u.size(); ++i) {
      if (u.data()[i] > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) {
        ThrowInputError(name + "[" + std::to_string(i) + "]: found " + std::to_string(u.data()[i]) +
                        "; expected a value within int64");
      }
    }
  }
  const auto values = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(array);
  if (!values) throw py::error_already_set();
  return std::vector<std::int64_t>(values.data(), values.data() + values.size());
}

std::vector<std::int64_t> SecondsToNanoseconds(const py::handle& object, std::size_t expected,
                                               const std::string& name) {
  const py::array array = AsArray(object, name);
  CheckRealDtype(array, name);
  if (array.ndim() != 1 || static_cast<std::size_t>(array.shape(0)) != expected) {
    ThrowInputError(name + ": found an array of shape " + ShapeText(array) + "; expected (" + std::to_string(expected) +
                    ",), one per pose");
  }
  const auto values = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(array);
  if (!values) throw py::error_already_set();
  std::vector<std::int64_t> ns(expected);
  for (std::size_t i = 0; i < expected; ++i) {
    const double seconds = values.data()[i];
    // |t| < 9.2e9 s keeps t * 1e9 inside int64.
    if (!std::isfinite(seconds) || std::abs(seconds) >= 9.2e9) {
      char text[64];
      std::snprintf(text, sizeof text, "%g", seconds);
      ThrowInputError(name + "[" + std::to_string(i) + "]: found " + text +
                      "; expected a finite number of seconds within the int64 nanosecond range");
    }
    ns[i] = std::llround(seconds * 1e9);
  }
  return ns;
}

Trajectory ToTrajectory(const py::handle& poses, const py::handle& stamps, const py::handle& stamps_ns,
                        const py::handle& frame_ids, const std::string& name) {
  Trajectory trajectory;
  const bool checked = py::isinstance<Trajectory>(poses);
  if (checked) {
    trajectory = poses.cast<const Trajectory&>();
    // A vobench.Trajectory was checked when it was made.
    if (stamps.is_none() && stamps_ns.is_none() && frame_ids.is_none()) return trajectory;
  } else {
    trajectory.poses = PosesFromArray(poses, name);
  }
  if (!stamps.is_none() && !stamps_ns.is_none()) {
    ThrowInputError(name + ": found stamps in seconds and in nanoseconds; expected one of them");
  }
  if (!stamps.is_none()) trajectory.t_ns = SecondsToNanoseconds(stamps, trajectory.size(), name + " stamps");
  if (!stamps_ns.is_none()) trajectory.t_ns = IntegersFromArray(stamps_ns, trajectory.size(), name + " stamps_ns");
  if (!frame_ids.is_none()) trajectory.frame_ids = IntegersFromArray(frame_ids, trajectory.size(), name + " frame_ids");
  // Poses from an array were checked as they were converted; a Trajectory's when it was made.
  ValidateTrajectory(trajectory, name, /*check_poses=*/false);
  return trajectory;
}

}  // namespace vo::python
