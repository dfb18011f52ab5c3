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
  json columns = json::array();
  for (const std::string& column : table.columns)
    columns.push_back(Utf8(column));
  json rows = json::array();
  const size_t num_rows = report_internal::TableRows(table);
  const std::vector<size_t> kept =
      report_internal::SelectRowsToShow(table, max_rows);
  for (size_t i : kept) {
    json values = json::array();
    // Ragged rows are written as they are (a short row stays short); the
    // writers accept them.
    if (i < table.values.size()) {
      for (double value : table.values[i]) values.push_back(Number(value));
    }
    rows.push_back({{"label", Utf8(report_internal::TableLabel(table, i))},
                    {"values", std::move(values)},
                    {"flagged", report_internal::TableFlagged(table, i)}});
  }
  return {{"name", Utf8(table.name)},
          {"caption", Utf8(table.caption)},
          {"label_column", Utf8(table.label_column)},
          {"columns", std::move(columns)},
          {"rows", std::move(rows)},
          {"rows_left_out", num_rows - kept.size()}};
}

}  // namespace

json ReportToJson(const Report& report, size_t max_rows) {
  json result = json::object();
  result["schema_version"] = Report::kSchemaVersion;
  result["title"] = Utf8(report.title);
  result["command_line"] = Utf8(report.command_line);

  json inputs = json::array();
  for (const auto& [key, value] : report.inputs) {
    inputs.push_back({{"key", Utf8(key)}, {"value", Utf8(value)}});
  }
  result["inputs"] = std::move(inputs);

  json notes = json::array();
  for (const std::string& note : report.notes) notes.push_back(Utf8(note));
  result["notes"] = std::move(notes);

  json matrices = json::array();
  for (const ReportMatrix& matrix : report.matrices)
    matrices.push_back(MatrixToJson(matrix));
  result["matrices"] = std::move(matrices);

  json values = json::array();
  for (const ReportValue& value : report.values) {
    values.push_back({{"group", Utf8(value.group)},
                      {"name", Utf8(value.name)},
                      {"unit", Utf8(value.unit)},
                      {"closed_form", Optional(value.closed_form)},
                      {"closed_form_sigma", Optional(value.closed_form_sigma)},
                      {"refined", Optional(value.refined)},
                      {"refined_sigma", Optional(value.refined_sigma)},
                      {"truth", Optional(value.truth)}});
  }
  result["values"] = std::move(values);

  json metrics = json::array();
  for (const ReportMetric& metric : report.metrics) {
    metrics.push_back({{"name", Utf8(metric.name)},
                       {"value", Number(metric.value)},
                       {"unit", Utf8(metric.unit)},
                       {"description", Utf8(metric.description)}});
  }
  result["metrics"] = std::move(metrics);

  json tables = json::array();
  for (const ReportTable& table : report.tables)
    tables.push_back(TableToJson(table, max_rows));
  result["tables"] = std::move(tables);

  json outliers = json::array();
  const size_t num_outliers = max_rows == 0
                                  ? report.outliers.size()
                                  : std::min(report.outliers.size(), max_rows);
  for (size_t i = 0; i < num_outliers; ++i) {
    const ReportOutlier& outlier = report.outliers[i];
    outliers.push_back({{"where", Utf8(outlier.where)},
                        {"value", Number(outlier.value)},
                        {"unit", Utf8(outlier.unit)},
                        {"reason", Utf8(outlier.reason)}});
  }
  result["outliers"] = std::move(outliers);
  result["outliers_left_out"] = report.outliers.size() - num_outliers;

  json solver_runs = json::array();
  for (const ReportSolverRun& run : report.solver_runs) {
    solver_runs.push_back({{"stage", Utf8(run.stage)},
                           {"brief_report", Utf8(run.brief_report)},
                           {"iterations", run.iterations},
                           {"initial_cost", Number(run.initial_cost)},
                           {"final_cost", Number(run.final_cost)},
                           {"termination", Utf8(run.termination)},
                           {"usable", run.usable},
                           {"time_s", Number(run.time_s)}});
  }
  result["solver_runs"] = std::move(solver_runs);

  json warnings = json::array();
  for (const std::string& warning : report.warnings)
    warnings.push_back(Utf8(warning));
  result["warnings"] = std::move(warnings);

  json images = json::array();
  for (const ReportImage& image : report.images) {
    images.push_back(
        {{"path", Utf8(image.path)}, {"caption", Utf8(image.caption)}});
  }
  result["images"] = std::move(images);
  return result;
}

}  // namespace calib
