#pragma once

// Number formatting and row selection shared by the report writers (text,
// HTML), so both show the same digits. Internal to core/report: not part of the
// writers' contract. The number forms themselves are core/report/number_format.h's.

#include "core/report/number_format.h"
#include "core/report/report.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <map>
#include <string>
#include <vector>

namespace calib {
namespace report_internal {

// Fixed decimals used for a unit, or -1 for "6 significant digits" (units
// without a natural resolution: m, rad, unitless). Degrees to 1e-4 deg (0.36
// arcsec), millimetres and pixels to 1e-3: finer than any calibration here
// resolves, coarse enough to read.
inline int DecimalsForUnit(const std::string& unit) {
  if (unit == "deg") return 4;
  if (unit == "mm" || unit == "px") return 3;
  return -1;
}

// The unit a column name carries by convention ("error_mm" -> "mm", "angle_deg"
// -> "deg"), or "" when its suffix is not a unit we know.
inline std::string UnitFromColumnName(const std::string& column) {
  const size_t underscore = column.rfind('_');
  if (underscore == std::string::npos) return "";
  const std::string suffix = column.substr(underscore + 1);
  static const char* const kUnits[] = {
      "deg", "mm", "px", "m", "rad", "s", "ms"};
  for (const char* unit : kUnits) {
    if (suffix == unit) return suffix;
  }
  return "";
}

// True when `text` is a printed number with no non-zero digit ("-0.000", "-0").
inline bool IsPrintedZero(const std::string& text) {
  for (char c : text) {
    if (c >= '1' && c <= '9') return false;
  }
  return true;
}

// `value` as the report shows a number in `unit` (see DecimalsForUnit).
inline std::string FormatNumber(double value, const std::string& unit) {
  const int decimals = DecimalsForUnit(unit);
  if (decimals >= 0) return FormatFixedNoNegativeZero(value, decimals);
  return FormatSignificantNoNegativeZero(value, 6);
}

// A 1-sigma in `unit`: like FormatNumber, but a positive sigma too small for
// the unit's fixed decimals is shown with 2 significant digits rather than as a
// misleading 0.000.
inline std::string FormatSigma(double sigma, const std::string& unit) {
  std::string text = FormatNumber(sigma, unit);
  if (std::isfinite(sigma) && sigma != 0.0 && IsPrintedZero(text)) {
    text = FormatSignificant(sigma, 2);
  }
  return text;
}

// A cost or other figure of arbitrary magnitude.
inline std::string FormatGeneral(double value) {
  return FormatSignificantNoNegativeZero(value, 6);
}

// The cell at (row, column), or NaN when the row is shorter than the column
// list (the writers accept ragged tables rather than dropping a report).
inline double TableCell(const ReportTable& table, size_t row, size_t column) {
  if (row >= table.values.size() || column >= table.values[row].size()) {
    return std::nan("");
  }
  return table.values[row][column];
}

inline bool TableFlagged(const ReportTable& table, size_t row) {
  return row < table.flagged.size() && table.flagged[row];
}

inline std::string TableLabel(const ReportTable& table, size_t row) {
  if (row < table.labels.size()) return table.labels[row];
  return std::to_string(row);
}

// Number of rows of a table: the longest of labels, values and flagged.
inline size_t TableRows(const ReportTable& table) {
  return std::max(
      {table.labels.size(), table.values.size(), table.flagged.size()});
}

// Indices of the rows a writer keeps when at most `max_rows` fit (0 = no
// limit), in table order: the flagged rows first (the first `max_rows` of them
// when there are more), then the first unflagged rows until `max_rows` rows
// are chosen. Every writer cuts a table with this one rule.
inline std::vector<size_t> SelectRowsToShow(const ReportTable& table,
                                            size_t max_rows) {
  const size_t num_rows = TableRows(table);
  std::vector<size_t> rows;
  if (max_rows == 0 || num_rows <= max_rows) {
    rows.resize(num_rows);
    for (size_t i = 0; i < num_rows; ++i) rows[i] = i;
    return rows;
  }
  std::vector<bool> keep(num_rows, false);
  size_t budget = max_rows;
  for (size_t i = 0; i < num_rows && budget > 0; ++i) {
    if (TableFlagged(table, i)) {
      keep[i] = true;
      --budget;
    }
  }
  for (size_t i = 0; i < num_rows && budget > 0; ++i) {
    if (!keep[i]) {
      keep[i] = true;
      --budget;
    }
  }
  rows.reserve(max_rows);
  for (size_t i = 0; i < num_rows; ++i) {
    if (keep[i]) rows.push_back(i);
  }
  return rows;
}

// Number of flagged rows of a table.
inline size_t CountFlagged(const ReportTable& table) {
  const size_t num_rows = TableRows(table);
  size_t num_flagged = 0;
  for (size_t i = 0; i < num_rows; ++i) num_flagged += TableFlagged(table, i);
  return num_flagged;
}

// Number of flagged rows among `rows`.
inline size_t CountFlagged(const ReportTable& table,
                           const std::vector<size_t>& rows) {
  size_t num_flagged = 0;
  for (size_t row : rows) num_flagged += TableFlagged(table, row);
  return num_flagged;
}

// The first table of the report named `name`, or nullptr ("" names none).
inline const ReportTable* FindTable(const Report& report,
                                    const std::string& name) {
  if (name.empty()) return nullptr;
  for (const ReportTable& table : report.tables) {
    if (table.name == name) return &table;
  }
  return nullptr;
}

// Whether `outlier` is a row of one of the report's tables (ReportOutlier's
// table and row name one): the text and HTML show it there, with its reason,
// and not a second time among the outliers.
inline bool IsTableRow(const Report& report, const ReportOutlier& outlier) {
  const ReportTable* table = FindTable(report, outlier.table);
  return table != nullptr && outlier.row < TableRows(*table);
}

// The outliers that are rows of `table`, by row.
inline std::map<size_t, const ReportOutlier*> OutliersByRow(
    const Report& report, const ReportTable& table) {
  std::map<size_t, const ReportOutlier*> outliers;
  for (const ReportOutlier& outlier : report.outliers) {
    if (IsTableRow(report, outlier) &&
        FindTable(report, outlier.table) == &table) {
      outliers.emplace(outlier.row, &outlier);
    }
  }
  return outliers;
}

// The columns a residual table adds for its `shown` rows that are outliers
// (`outliers`, by row): "where" when some outlier's place is not its row's
// label ("data/calibration.txt:17" for line "17"), so that it is still found
// in the input, and "reason".
struct OutlierColumns {
  bool where = false;
  bool reason = false;
};

inline OutlierColumns OutlierColumnsOf(
    const ReportTable& table,
    const std::map<size_t, const ReportOutlier*>& outliers,
    const std::vector<size_t>& shown) {
  OutlierColumns columns;
  for (size_t row : shown) {
    const auto outlier = outliers.find(row);
    if (outlier == outliers.end()) continue;
    columns.reason = true;
    columns.where |= outlier->second->where != TableLabel(table, row);
  }
  return columns;
}

// The outliers listed in their own section: those that are no table's row.
inline std::vector<const ReportOutlier*> OutliersOutsideTables(
    const Report& report) {
  std::vector<const ReportOutlier*> outliers;
  for (const ReportOutlier& outlier : report.outliers) {
    if (!IsTableRow(report, outlier)) outliers.push_back(&outlier);
  }
  return outliers;
}

// The finite values of one column.
inline std::vector<double> FiniteColumn(const ReportTable& table,
                                        size_t column) {
  std::vector<double> values;
  const size_t num_rows = TableRows(table);
  values.reserve(num_rows);
  for (size_t i = 0; i < num_rows; ++i) {
    const double value = TableCell(table, i, column);
    if (std::isfinite(value)) values.push_back(value);
  }
  return values;
}

// How every cell of one residual-table column is printed, so that the decimal
// points line up: the unit's fixed decimals (DecimalsForUnit), or, for a column
// without one, the fixed decimals that give the largest |value| 6 significant
// digits; scientific notation (decimals == -1) when that largest |value| is
// below 1e-4 or at least 1e9.
struct ColumnFormat {
  std::string unit;
  int decimals = 6;
};

inline ColumnFormat MakeColumnFormat(const ReportTable& table, size_t column) {
  ColumnFormat format;
  if (column < table.columns.size())
    format.unit = UnitFromColumnName(table.columns[column]);
  format.decimals = DecimalsForUnit(format.unit);
  if (format.decimals >= 0) return format;
  double max_abs = 0.0;
  const size_t num_rows = TableRows(table);
  for (size_t i = 0; i < num_rows; ++i) {
    const double value = TableCell(table, i, column);
    if (std::isfinite(value)) max_abs = std::max(max_abs, std::abs(value));
  }
  if (max_abs == 0.0) {
    format.decimals = 1;
  } else if (max_abs < 1e-4 || max_abs >= 1e9) {
    format.decimals = -1;
  } else {
    const int integer_digits =
        static_cast<int>(std::floor(std::log10(max_abs))) + 1;
    format.decimals = std::clamp(6 - integer_digits, 0, 9);
  }
  return format;
}

inline std::string FormatCell(const ColumnFormat& format, double value) {
  if (format.decimals >= 0)
    return FormatFixedNoNegativeZero(value, format.decimals);
  return FormatScientificNoNegativeZero(value, 5);
}

}  // namespace report_internal
}  // namespace calib
