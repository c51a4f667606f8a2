// vobench stores: a results store read through ResultsStore's public
// interface (benchmark/results_store.h), its records as dicts with the keys of
// benchmark/results_json.h, and the report document of `vo-bench report
// --format json` built by the report module itself (reports/report.h).

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <pybind11/stl.h>

#include "benchmark/results_json.h"
#include "benchmark/results_store.h"
#include "metrics/evaluation_json.h"
#include "python/src/bindings.h"
#include "python/src/convert.h"
#include "reports/leaderboard.h"
#include "reports/report.h"

namespace vo::python {
namespace {

std::vector<std::string> Names(const py::handle& value) {
  std::vector<std::string> out;
  if (value.is_none()) return out;
  if (py::isinstance<py::str>(value)) return {value.cast<std::string>()};
  for (const py::handle& item : value) out.push_back(py::str(item).cast<std::string>());
  return out;
}

py::list SegmentRows(const std::string& sequence, const std::vector<SegmentError>& segments) {
  const std::vector<std::string>& columns = SegmentErrorColumns();
  py::list rows;
  for (const SegmentError& s : segments) {
    const nlohmann::json row = SegmentRow(s);
    py::dict d;
    d["sequence"] = sequence;
    for (std::size_t c = 0; c < columns.size(); ++c) d[py::str(columns[c])] = ToPython(row[c]);
    rows.append(d);
  }
  return rows;
}

}  // namespace

void RegisterStores(py::module_& m) {
  py::class_<ResultsStore>(m, "_Store")
      .def(py::init([](const std::string& location, bool create) {
             // As `vo-bench report --db` refuses a missing file (a URL names a database the server has).
             std::error_code ec;
             if (!create && !IsStoreUrl(location) && !std::filesystem::is_regular_file(location, ec)) {
               ThrowInputError(DescribeStoreLocation(location) + ": no such results store");
             }
             py::gil_scoped_release release;
             return std::make_unique<ResultsStore>(location);
           }),
           py::arg("location"), py::arg("create") = false)
      .def_property_readonly("location", &ResultsStore::description,
                             "the file's absolute path, or the URL with its password masked")
      .def("runs",
           [](ResultsStore& s) {
             py::list rows;
             for (const RunRecord& r : s.Runs()) rows.append(ToPython(ToJson(r)));
             return rows;
           })
      .def(
          "sequences",
          [](ResultsStore& s, py::object run) {
            py::list rows;
            std::vector<std::int64_t> ids;
            if (run.is_none()) {
              for (const RunRecord& r : s.Runs()) ids.push_back(r.id);
            } else {
              ids.push_back(run.cast<std::int64_t>());
            }
            for (std::int64_t id : ids) {
              for (const SequenceRecord& r : s.Sequences(id)) rows.append(ToPython(ToJson(r)));
            }
            return rows;
          },
          py::arg("run") = py::none())
      .def(
          "segments",
          [](ResultsStore& s, std::int64_t run, py::object sequence) {
            py::list rows;
            if (!sequence.is_none()) {
              const std::string id = sequence.cast<std::string>();
              for (const py::handle& row : SegmentRows(id, s.Segments(run, id))) rows.append(row);
              return rows;
            }
            for (const auto& [id, segments] : s.SegmentsOfRun(run)) {
              for (const py::handle& row : SegmentRows(id, segments)) rows.append(row);
            }
            return rows;
          },
          py::arg("run"), py::arg("sequence") = py::none())
      .def(
          "trajectory",
          [](ResultsStore& s, std::int64_t run, const std::string& sequence, const std::string& kind) {
            if (kind != "gt" && kind != "estimate") ThrowInputError("kind: '" + kind + "'; expected gt or estimate");
            return s.LoadTrajectory(run, sequence, kind);
          },
          py::arg("run"), py::arg("sequence"), py::arg("kind") = "estimate")
      .def(
          "report",
          [](ResultsStore& s, py::handle protocol, py::handle datasets, py::handle methods, py::handle by,
             const std::string& metric, bool sequences) {
            reports::ReportOptions options;
            options.leaderboard.protocol = &ProtocolArg(protocol);
            options.metric = reports::MetricOption(metric);
            options.leaderboard.datasets = Names(datasets);
            options.leaderboard.methods = Names(methods);
            // by: "weather", ["weather", "time_of_day"] (one breakdown each) or [["weather", "time_of_day"]].
            if (!by.is_none()) {
              std::vector<py::object> groups;
              if (py::isinstance<py::str>(by)) {
                groups.push_back(py::reinterpret_borrow<py::object>(by));
              } else {
                for (const py::handle& g : by) groups.push_back(py::reinterpret_borrow<py::object>(g));
              }
              for (const py::object& g : groups) {
                const std::vector<std::string> tags = Names(g);
                options.breakdowns.push_back(tags);
                options.by_tags.insert(options.by_tags.end(), tags.begin(), tags.end());
              }
            }
            options.sequences = sequences;
            nlohmann::json document;
            {
              py::gil_scoped_release release;
              document = reports::ReportJson(reports::BuildReport(s, options, false));
            }
            return ToPython(document);
          },
          py::arg("protocol") = "zerovo", py::arg("datasets") = py::none(), py::arg("methods") = py::none(),
          py::arg("by") = py::none(), py::arg("metric") = "ate", py::arg("sequences") = false);
}

}  // namespace vo::python
