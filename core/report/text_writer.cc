#include "core/optim/robust_scale.h"
#include "core/report/number_format.h"
#include "core/report/report_format.h"
#include "core/report/report_writers.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

namespace calib {
namespace {

using report_internal::FormatCell;
using report_internal::FormatGeneral;
using report_internal::FormatNumber;
using report_internal::FormatSigma;
using report_internal::IsPrintedZero;

std::string PadLeft(const std::string& text, size_t width) {
  if (text.size() >= width) return text;
  return std::string(width - text.size(), ' ') + text;
}

std::string PadRight(const std::string& text, size_t width) {
  if (text.size() >= width) return text;
  return text + std::string(width - text.size(), ' ');
}

// A plain-ASCII table: columns separated by " | ", a rule under the header,
// optional full-width group lines ("rotation") between rows.
class TextTable {
 public:
  enum class Align { kLeft, kRight };

  TextTable(std::vector<std::string> headers, std::vector<Align> aligns)
      : headers_(std::move(headers)), aligns_(std::move(aligns)) {
    aligns_.resize(headers_.size(), Align::kLeft);
  }

  void AddRow(std::vector<std::string> cells) {
    cells.resize(headers_.size());
    lines_.push_back({false, std::move(cells)});
  }
  void AddGroup(const std::string& group) { lines_.push_back({true, {group}}); }
  void AddRule() { lines_.push_back({true, {}}); }

  // Each line is prefixed by `indent`; trailing spaces are trimmed.
  std::string Render(const std::string& indent) const {
    std::vector<size_t> widths(headers_.size(), 0);
    for (size_t c = 0; c < headers_.size(); ++c) widths[c] = headers_[c].size();
    for (const Line& line : lines_) {
      if (line.is_group) continue;
      for (size_t c = 0; c < line.cells.size(); ++c) {
        widths[c] = std::max(widths[c], line.cells[c].size());
      }
    }
    std::string rule;
    for (size_t c = 0; c < widths.size(); ++c) {
      if (c > 0) rule += "-+-";
      rule += std::string(widths[c], '-');
    }
    std::ostringstream out;
    out << indent << TrimRight(RenderCells(headers_, widths, /*header=*/true))
        << "\n";
    out << indent << rule << "\n";
    for (const Line& line : lines_) {
      if (line.is_group) {
        out << indent << (line.cells.empty() ? rule : line.cells[0]) << "\n";
      } else {
        out << indent
            << TrimRight(RenderCells(line.cells, widths, /*header=*/false))
            << "\n";
      }
    }
    return out.str();
  }

 private:
  struct Line {
    bool is_group;
    std::vector<std::string> cells;
  };

  static std::string TrimRight(std::string text) {
    while (!text.empty() && text.back() == ' ') text.pop_back();
    return text;
  }

  std::string RenderCells(const std::vector<std::string>& cells,
                          const std::vector<size_t>& widths,
                          bool header) const {
    std::string text;
    for (size_t c = 0; c < widths.size(); ++c) {
      if (c > 0) text += " | ";
      const bool right = !header && aligns_[c] == Align::kRight;
      text +=
          right ? PadLeft(cells[c], widths[c]) : PadRight(cells[c], widths[c]);
    }
    return text;
  }

  std::vector<std::string> headers_;
  std::vector<Align> aligns_;
  std::vector<Line> lines_;
};

// A section heading: the title underlined with dashes.
void Heading(const std::string& title, std::ostringstream* out) {
  *out << "\n" << title << "\n" << std::string(title.size(), '-') << "\n";
}

// `text` with every line after the first indented by `indent`, so multi-line
// strings (a brief report, a note) stay inside their section.
std::string IndentContinuation(const std::string& text,
                               const std::string& indent) {
  std::string result;
  for (char c : text) {
    result += c;
    if (c == '\n') result += indent;
  }
  while (!result.empty() && (result.back() == ' ' || result.back() == '\n'))
    result.pop_back();
  return result;
}

// The "value +- sigma" cells of one column of the values table: the values
// right-aligned to each other, so the "+-" line up.
std::vector<std::string> ValueSigmaCells(
    const std::vector<std::optional<double>>& values,
    const std::vector<std::optional<double>>& sigmas,
    const std::vector<std::string>& units) {
  std::vector<std::string> value_text(values.size());
  std::vector<std::string> sigma_text(values.size());
  size_t value_width = 0;
  for (size_t i = 0; i < values.size(); ++i) {
    value_text[i] = values[i] ? FormatNumber(*values[i], units[i]) : "-";
    if (values[i] && sigmas[i])
      sigma_text[i] = FormatSigma(*sigmas[i], units[i]);
    value_width = std::max(value_width, value_text[i].size());
  }
  std::vector<std::string> cells(values.size());
  for (size_t i = 0; i < values.size(); ++i) {
    cells[i] = PadLeft(value_text[i], value_width);
    if (!sigma_text[i].empty()) cells[i] += " +- " + sigma_text[i];
  }
  return cells;
}

void WriteValues(const Report& report, std::ostringstream* out) {
  if (report.values.empty()) return;
  Heading("Closed form vs refined (+- 1 sigma)", out);
  const std::vector<ReportValue>& values = report.values;
  bool any_truth = false;
  std::vector<std::optional<double>> closed_form, closed_form_sigma, refined,
      refined_sigma;
  std::vector<std::string> units;
  for (const ReportValue& value : values) {
    any_truth = any_truth || value.truth.has_value();
    closed_form.push_back(value.closed_form);
    closed_form_sigma.push_back(value.closed_form_sigma);
    refined.push_back(value.refined);
    refined_sigma.push_back(value.refined_sigma);
    units.push_back(value.unit);
  }
  const std::vector<std::string> closed_form_cells =
      ValueSigmaCells(closed_form, closed_form_sigma, units);
  const std::vector<std::string> refined_cells =
      ValueSigmaCells(refined, refined_sigma, units);

  using Align = TextTable::Align;
  std::vector<std::string> headers = {
      "quantity", "closed form +- 1 sigma", "refined +- 1 sigma"};
  std::vector<Align> aligns = {Align::kLeft, Align::kLeft, Align::kLeft};
  if (any_truth) {
    headers.push_back("truth");
    aligns.push_back(Align::kRight);
  }
  headers.push_back("unit");
  aligns.push_back(Align::kLeft);
  TextTable table(headers, aligns);

  // Grouped by `group` in order of first appearance, keeping the order within a
  // group.
  std::vector<std::string> groups;
  for (const ReportValue& value : values) {
    if (std::find(groups.begin(), groups.end(), value.group) == groups.end()) {
      groups.push_back(value.group);
    }
  }
  const bool show_groups = groups.size() > 1 || !groups[0].empty();
  for (const std::string& group : groups) {
    if (show_groups) table.AddGroup(group.empty() ? "(other)" : group);
    for (size_t i = 0; i < values.size(); ++i) {
      if (values[i].group != group) continue;
      std::vector<std::string> cells = {
          (show_groups ? "  " : "") + values[i].name,
          closed_form_cells[i],
          refined_cells[i]};
      if (any_truth) {
        cells.push_back(values[i].truth
                            ? FormatNumber(*values[i].truth, values[i].unit)
                            : "-");
      }
      cells.push_back(values[i].unit);
      table.AddRow(cells);
    }
  }
  *out << table.Render("");
}

// A "<label_header> | value | unit | <note_header>" table, one row per item;
// `fields(item)` gives its label, value, unit and note.
template <typename Item, typename Fields>
void WriteValueTable(const std::string& label_header,
                     const std::string& note_header,
                     const std::vector<Item>& items,
                     const Fields& fields,
                     std::ostringstream* out) {
  using Align = TextTable::Align;
  TextTable table({label_header, "value", "unit", note_header},
                  {Align::kLeft, Align::kRight, Align::kLeft, Align::kLeft});
  for (const Item& item : items) {
    const auto [label, value, unit, note] = fields(item);
    table.AddRow({label, FormatNumber(value, unit), unit, note});
  }
  *out << table.Render("");
}

void WriteMetrics(const Report& report, std::ostringstream* out) {
  if (report.metrics.empty()) return;
  Heading("Metrics", out);
  WriteValueTable(
      "metric",
      "description",
      report.metrics,
      [](const ReportMetric& metric) {
        return std::tie(
            metric.name, metric.value, metric.unit, metric.description);
      },
      out);
}

// The line that closes a cut list: "... 980 more rows, 12 of them flagged (see
// report.json, or --max_rows)".
std::string MoreLine(size_t left_out,
                     size_t flagged_left_out,
                     const std::string& things) {
  std::string line = "... " + std::to_string(left_out) + " more " + things;
  if (flagged_left_out > 0) {
    line += ", " + std::to_string(flagged_left_out) + " of them flagged";
  }
  return line + " (see report.json, or --max_rows)\n";
}

void WriteResidualTable(const ReportTable& table,
                        const std::map<size_t, const ReportOutlier*>& outliers,
                        size_t max_rows,
                        std::ostringstream* out) {
  using report_internal::FiniteColumn;
  using report_internal::TableCell;
  using report_internal::TableFlagged;
  using report_internal::TableLabel;

  const size_t num_rows = report_internal::TableRows(table);
  const size_t num_flagged = report_internal::CountFlagged(table);
  std::string title = "Residuals: " + table.name + " (" +
                      std::to_string(num_rows) +
                      (num_rows == 1 ? " row" : " rows");
  if (num_flagged > 0) title += ", " + std::to_string(num_flagged) + " flagged";
  title += ")";
  Heading(title, out);
  if (!table.caption.empty()) *out << table.caption << "\n\n";
  if (num_rows == 0) {
    *out << "(no rows)\n";
    return;
  }

  const std::vector<size_t> shown =
      report_internal::SelectRowsToShow(table, max_rows);
  const report_internal::OutlierColumns outlier_columns =
      report_internal::OutlierColumnsOf(table, outliers, shown);

  using Align = TextTable::Align;
  std::vector<std::string> headers = {
      table.label_column.empty() ? "row" : table.label_column};
  std::vector<Align> aligns = {Align::kLeft};
  std::vector<report_internal::ColumnFormat> formats;
  for (size_t c = 0; c < table.columns.size(); ++c) {
    headers.push_back(table.columns[c]);
    aligns.push_back(Align::kRight);
    formats.push_back(report_internal::MakeColumnFormat(table, c));
  }
  const bool has_flag_column = num_flagged > 0;
  if (has_flag_column) {
    headers.push_back("flag");
    aligns.push_back(Align::kLeft);
  }
  if (outlier_columns.where) {
    headers.push_back("where");
    aligns.push_back(Align::kLeft);
  }
  if (outlier_columns.reason) {
    headers.push_back("reason");
    aligns.push_back(Align::kLeft);
  }
  TextTable text_table(headers, aligns);
  size_t previous = 0;
  for (size_t k = 0; k < shown.size(); ++k) {
    const size_t row = shown[k];
    // A "..." line where rows were skipped, so a reader sees the gaps.
    if (k > 0 && row != previous + 1) text_table.AddGroup("...");
    previous = row;
    std::vector<std::string> cells = {TableLabel(table, row)};
    for (size_t c = 0; c < table.columns.size(); ++c) {
      cells.push_back(FormatCell(formats[c], TableCell(table, row, c)));
    }
    if (has_flag_column) {
      cells.push_back(TableFlagged(table, row) ? "OUTLIER" : "");
    }
    const auto outlier = outliers.find(row);
    const bool is_outlier = outlier != outliers.end();
    if (outlier_columns.where)
      cells.push_back(is_outlier ? outlier->second->where : "");
    if (outlier_columns.reason)
      cells.push_back(is_outlier ? outlier->second->reason : "");
    text_table.AddRow(cells);
  }
  if (!shown.empty() && shown.back() + 1 != num_rows) {
    text_table.AddGroup("...");
  }

  // Min / median / max over all rows, so a cut table still summarises
  // everything.
  if (!table.columns.empty()) {
    text_table.AddRule();
    const char* const kStatNames[] = {"min", "median", "max"};
    std::vector<std::vector<std::string>> stats(3);
    for (int s = 0; s < 3; ++s) stats[s].push_back(kStatNames[s]);
    for (size_t c = 0; c < table.columns.size(); ++c) {
      std::vector<double> column = FiniteColumn(table, c);
      if (column.empty()) {
        for (int s = 0; s < 3; ++s) stats[s].push_back("-");
        continue;
      }
      const auto [min, max] = std::minmax_element(column.begin(), column.end());
      stats[0].push_back(FormatCell(formats[c], *min));
      stats[2].push_back(FormatCell(formats[c], *max));
      stats[1].push_back(
          FormatCell(formats[c], MedianAveraged(std::move(column))));
    }
    for (int s = 0; s < 3; ++s) text_table.AddRow(stats[s]);
  }
  *out << text_table.Render("");
  if (shown.size() < num_rows) {
    *out << MoreLine(num_rows - shown.size(),
                     num_flagged - report_internal::CountFlagged(table, shown),
                     "rows");
  }
}

// The outliers: those that are rows of a residual table were listed there, with
// their reasons, and are only counted here; the others are listed, at most
// `max_rows` of them.
void WriteOutliers(const Report& report,
                   size_t max_rows,
                   std::ostringstream* out) {
  if (report.outliers.empty()) return;
  Heading("Outliers (" + std::to_string(report.outliers.size()) + ")", out);
  const std::vector<const ReportOutlier*> listed =
      report_internal::OutliersOutsideTables(report);
  const size_t in_tables = report.outliers.size() - listed.size();
  if (in_tables > 0) {
    *out << "  " << in_tables << (in_tables == 1 ? " is a" : " are")
         << " flagged " << (in_tables == 1 ? "row" : "rows")
         << " of the residual tables above; the rows shown there give "
         << (in_tables == 1 ? "its reason" : "their reasons") << "\n";
  }
  if (listed.empty()) return;
  const size_t num_shown =
      max_rows == 0 ? listed.size() : std::min(listed.size(), max_rows);
  WriteValueTable(
      "where",
      "reason",
      std::vector<const ReportOutlier*>(listed.begin(),
                                        listed.begin() + num_shown),
      [](const ReportOutlier* outlier) {
        return std::tie(
            outlier->where, outlier->value, outlier->unit, outlier->reason);
      },
      out);
  if (num_shown < listed.size()) {
    *out << MoreLine(listed.size() - num_shown, 0, "outliers");
  }
}

void WriteSolverRuns(const Report& report, std::ostringstream* out) {
  if (report.solver_runs.empty()) return;
  Heading("Solver runs", out);
  for (const ReportSolverRun& run : report.solver_runs) {
    *out << (run.stage.empty() ? "(unnamed stage)" : run.stage) << ": "
         << (run.termination.empty() ? "?" : run.termination) << ", "
         << (run.usable ? "usable" : "NOT USABLE") << ", " << run.iterations
         << (run.iterations == 1 ? " iteration" : " iterations") << ", cost "
         << FormatGeneral(run.initial_cost) << " -> "
         << FormatGeneral(run.final_cost) << ", "
         << FormatFixedNoNegativeZero(run.time_s, 3) << " s\n";
    if (!run.brief_report.empty()) {
      *out << "  " << IndentContinuation(run.brief_report, "  ") << "\n";
    }
  }
}

}  // namespace

std::string FormatMatrixNumpy(const Eigen::MatrixXd& matrix, int decimals) {
  decimals = std::clamp(decimals, 0, 30);
  if (matrix.size() == 0) return "[]";
  // Every cell gets a sign column (a space when not negative), then all are
  // right-aligned to the widest, as numpy does with sign=' '.
  std::vector<std::string> cells;
  cells.reserve(static_cast<size_t>(matrix.size()));
  size_t width = 0;
  for (Eigen::Index r = 0; r < matrix.rows(); ++r) {
    for (Eigen::Index c = 0; c < matrix.cols(); ++c) {
      const double value = matrix(r, c);
      std::string cell;
      if (std::isnan(value)) {
        cell = " nan";
      } else if (std::isinf(value)) {
        cell = value > 0 ? " inf" : "-inf";
      } else {
        std::string magnitude =
            FormatFixedNoNegativeZero(std::abs(value), decimals);
        if (decimals == 0) magnitude += ".";  // numpy prints 1. for precision 0
        const bool negative = value < 0 && !IsPrintedZero(magnitude);
        cell = (negative ? "-" : " ") + magnitude;
      }
      width = std::max(width, cell.size());
      cells.push_back(std::move(cell));
    }
  }
  std::string text = "[";
  size_t k = 0;
  for (Eigen::Index r = 0; r < matrix.rows(); ++r) {
    if (r > 0) text += ",\n ";
    text += "[";
    for (Eigen::Index c = 0; c < matrix.cols(); ++c) {
      if (c > 0) text += ", ";
      // cells are stored row-major (the loops above), whatever Eigen's storage
      // order.
      text += PadLeft(cells[k++], width);
    }
    text += "]";
  }
  text += "]";
  return text;
}

std::string ReportToText(const Report& report, size_t max_rows) {
  std::ostringstream out;
  const std::string title =
      report.title.empty() ? "calib report" : report.title;
  out << title << "\n" << std::string(title.size(), '=') << "\n";
  if (!report.command_line.empty())
    out << "command line: " << report.command_line << "\n";
  if (!report.warnings.empty()) {
    out << "(" << report.warnings.size()
        << (report.warnings.size() == 1 ? " warning" : " warnings")
        << ", listed below)\n";
  }

  if (!report.notes.empty()) {
    Heading("Notes", &out);
    for (const std::string& note : report.notes) {
      out << "  " << IndentContinuation(note, "  ") << "\n";
    }
  }

  if (!report.matrices.empty()) {
    Heading("Matrices", &out);
    for (size_t i = 0; i < report.matrices.size(); ++i) {
      const ReportMatrix& matrix = report.matrices[i];
      if (i > 0) out << "\n";
      out << matrix.name << " (" << matrix.value.rows() << "x"
          << matrix.value.cols() << ")\n";
      if (!matrix.description.empty()) {
        out << "  " << IndentContinuation(matrix.description, "  ") << "\n";
      }
      out << FormatMatrixNumpy(matrix.value) << "\n";
    }
  }

  WriteValues(report, &out);
  WriteMetrics(report, &out);
  for (const ReportTable& table : report.tables) {
    WriteResidualTable(
        table, report_internal::OutliersByRow(report, table), max_rows, &out);
  }
  WriteOutliers(report, max_rows, &out);

  if (!report.warnings.empty()) {
    Heading("Warnings (" + std::to_string(report.warnings.size()) + ")", &out);
    for (const std::string& warning : report.warnings) {
      out << "  ! " << IndentContinuation(warning, "    ") << "\n";
    }
  }

  WriteSolverRuns(report, &out);

  if (!report.inputs.empty()) {
    Heading("Inputs", &out);
    size_t key_width = 0;
    for (const auto& [key, value] : report.inputs)
      key_width = std::max(key_width, key.size());
    for (const auto& [key, value] : report.inputs) {
      out << "  " << PadRight(key, key_width) << " : " << value << "\n";
    }
  }

  if (!report.images.empty()) {
    Heading("Images", &out);
    for (const ReportImage& image : report.images) {
      out << "  " << image.path;
      if (!image.caption.empty()) out << " -- " << image.caption;
      out << "\n";
    }
  }
  return out.str();
}

}  // namespace calib
