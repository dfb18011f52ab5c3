#include "core/report/report_format.h"
#include "core/report/report_writers.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace calib {
namespace {

using json = nlohmann::json;

// Length of the valid UTF-8 sequence starting at text[i], or 0 when it is not
// one (overlong forms, surrogates and code points above U+10FFFF are invalid,
// RFC 3629).
size_t Utf8SequenceLength(const std::string& text, size_t i) {
  const auto byte = [&](size_t k) {
    return static_cast<unsigned char>(text[k]);
  };
  const unsigned char lead = byte(i);
  if (lead < 0x80) return 1;
  size_t length = 0;
  unsigned char min_second = 0x80;
  unsigned char max_second = 0xBF;
  if (lead >= 0xC2 && lead <= 0xDF) {
    length = 2;
  } else if (lead >= 0xE0 && lead <= 0xEF) {
    length = 3;
    if (lead == 0xE0) min_second = 0xA0;  // overlong
    if (lead == 0xED) max_second = 0x9F;  // surrogates
  } else if (lead >= 0xF0 && lead <= 0xF4) {
    length = 4;
    if (lead == 0xF0) min_second = 0x90;  // overlong
    if (lead == 0xF4) max_second = 0x8F;  // above U+10FFFF
  } else {
    return 0;
  }
  if (i + length > text.size()) return 0;
  if (byte(i + 1) < min_second || byte(i + 1) > max_second) return 0;
  for (size_t k = 2; k < length; ++k) {
    if ((byte(i + k) & 0xC0) != 0x80) return 0;
  }
  return length;
}

// `text` as valid UTF-8, each invalid byte replaced by U+FFFD. Labels and paths
// may come from file names in any encoding, and nlohmann::json::dump() throws
// on invalid UTF-8; a report must always be writable.
json Utf8(const std::string& text) {
  std::string result;
  result.reserve(text.size());
  size_t i = 0;
  while (i < text.size()) {
    const size_t length = Utf8SequenceLength(text, i);
    if (length == 0) {
      result += "\xEF\xBF\xBD";
      ++i;
    } else {
      result.append(text, i, length);
      i += length;
    }
  }
  return result;
}

// A number, or null when it is not finite (JSON has no NaN or infinity).
json Number(double value) {
  if (!std::isfinite(value)) return nullptr;
  return value;
}

json Optional(const std::optional<double>& value) {
  if (!value) return nullptr;
  return Number(*value);
}

// A JSON array of `to_json(item)` for each item of [begin, end), or of
// `items`: every list of the report is written this way.
template <typename Iterator, typename ToJson>
json ArrayOf(Iterator begin, Iterator end, const ToJson& to_json) {
  json array = json::array();
  for (Iterator item = begin; item != end; ++item)
    array.push_back(to_json(*item));
  return array;
}

template <typename Items, typename ToJson>
json ArrayOf(const Items& items, const ToJson& to_json) {
  return ArrayOf(items.begin(), items.end(), to_json);
}

json MatrixToJson(const ReportMatrix& matrix) {
  json data = json::array();
  for (Eigen::Index r = 0; r < matrix.value.rows(); ++r) {
    json row = json::array();
    for (Eigen::Index c = 0; c < matrix.value.cols(); ++c)
      row.push_back(Number(matrix.value(r, c)));
    data.push_back(std::move(row));
  }
  return {{"name", Utf8(matrix.name)},
          {"description", Utf8(matrix.description)},
          {"rows", matrix.value.rows()},
          {"cols", matrix.value.cols()},
          {"data", std::move(data)}};
}

// The table with at most `max_rows` rows (0 = all), chosen by the writers'
// one rule (SelectRowsToShow), and how many it left out.
json TableToJson(const ReportTable& table, size_t max_rows) {
  const size_t num_rows = report_internal::TableRows(table);
  const std::vector<size_t> kept =
      report_internal::SelectRowsToShow(table, max_rows);
  json rows = ArrayOf(kept, [&table](size_t i) {
    // Ragged rows are written as they are (a short row stays short); the
    // writers accept them.
    return json{{"label", Utf8(report_internal::TableLabel(table, i))},
                {"values",
                 i < table.values.size() ? ArrayOf(table.values[i], Number)
                                         : json::array()},
                {"flagged", report_internal::TableFlagged(table, i)}};
  });
  return {{"name", Utf8(table.name)},
          {"caption", Utf8(table.caption)},
          {"label_column", Utf8(table.label_column)},
          {"columns", ArrayOf(table.columns, Utf8)},
          {"rows", std::move(rows)},
          {"rows_left_out", num_rows - kept.size()}};
}

}  // namespace

json ReportToJson(const Report& report, size_t max_rows) {
  json result = json::object();
  result["schema_version"] = Report::kSchemaVersion;
  result["title"] = Utf8(report.title);
  result["command_line"] = Utf8(report.command_line);
  result["inputs"] = ArrayOf(report.inputs, [](const auto& input) {
    return json{{"key", Utf8(input.first)}, {"value", Utf8(input.second)}};
  });
  result["notes"] = ArrayOf(report.notes, Utf8);
  result["matrices"] = ArrayOf(report.matrices, MatrixToJson);
  result["values"] = ArrayOf(report.values, [](const ReportValue& value) {
    return json{{"group", Utf8(value.group)},
                {"name", Utf8(value.name)},
                {"unit", Utf8(value.unit)},
                {"closed_form", Optional(value.closed_form)},
                {"closed_form_sigma", Optional(value.closed_form_sigma)},
                {"refined", Optional(value.refined)},
                {"refined_sigma", Optional(value.refined_sigma)},
                {"truth", Optional(value.truth)}};
  });
  result["metrics"] = ArrayOf(report.metrics, [](const ReportMetric& metric) {
    return json{{"name", Utf8(metric.name)},
                {"value", Number(metric.value)},
                {"unit", Utf8(metric.unit)},
                {"description", Utf8(metric.description)}};
  });
  result["tables"] = ArrayOf(report.tables, [&](const ReportTable& table) {
    return TableToJson(table, max_rows);
  });

  const size_t num_outliers = max_rows == 0
                                  ? report.outliers.size()
                                  : std::min(report.outliers.size(), max_rows);
  result["outliers"] = ArrayOf(report.outliers.begin(),
                               report.outliers.begin() + num_outliers,
                               [](const ReportOutlier& outlier) {
                                 return json{{"where", Utf8(outlier.where)},
                                             {"value", Number(outlier.value)},
                                             {"unit", Utf8(outlier.unit)},
                                             {"reason", Utf8(outlier.reason)}};
                               });
  result["outliers_left_out"] = report.outliers.size() - num_outliers;

  result["solver_runs"] =
      ArrayOf(report.solver_runs, [](const ReportSolverRun& run) {
        return json{{"stage", Utf8(run.stage)},
                    {"brief_report", Utf8(run.brief_report)},
                    {"iterations", run.iterations},
                    {"initial_cost", Number(run.initial_cost)},
                    {"final_cost", Number(run.final_cost)},
                    {"termination", Utf8(run.termination)},
                    {"usable", run.usable},
                    {"time_s", Number(run.time_s)}};
      });
  result["warnings"] = ArrayOf(report.warnings, Utf8);
  result["images"] = ArrayOf(report.images, [](const ReportImage& image) {
    return json{{"path", Utf8(image.path)}, {"caption", Utf8(image.caption)}};
  });
  return result;
}

}  // namespace calib
