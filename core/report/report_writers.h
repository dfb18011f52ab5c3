#pragma once

#include "core/report/report.h"

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <cstddef>
#include <string>

namespace calib {

// The report writers. None of them throws, and none rejects a report: a table
// whose labels, values and flagged differ in length (or a row shorter than
// `columns`) is written with the missing cells empty (text, HTML) or absent
// (JSON), so a report never costs a calibration.
//
// Numbers in the text and HTML are printed per unit: "deg" with 4 decimals,
// "mm" and "px" with 3, anything else with 6 significant digits; a
// residual-table column takes its unit from its name's suffix ("error_mm") and
// one number of decimals for all its cells, so the decimal points line up. A
// 1-sigma too small for its unit's decimals is shown with 2 significant digits
// instead of 0.000. JSON holds the full double precision.

// A matrix printed as numpy prints it with `decimals` fixed decimals (clamped
// to [0, 30]):
//   [[ 0.00609639,  0.00918406,  0.99993924,  0.46044048],
//    [-0.04944292,  0.99873755, -0.00887158, -0.13002717],
//    [ 0.00000000,  0.00000000,  0.00000000,  1.00000000]]
// Every entry gets a sign column (a space unless negative) and all are
// right-aligned to the widest; rows are separated by ",\n " and there is no
// trailing newline. This is numpy's `np.array2string(m, separator=', ', sign='
// ')` with `floatmode='fixed'`, which is also the default look whenever the
// matrix has a negative entry; two deliberate differences: a value that rounds
// to zero prints as " 0.00000000", never "-0.00000000", and rows are never
// wrapped (numpy wraps at 75 characters). NaN and infinities print as "nan",
// "inf", "-inf"; an empty matrix as "[]".
std::string FormatMatrixNumpy(const Eigen::MatrixXd& matrix, int decimals = 8);

// Rows per residual table in the terminal text (the apps' --max_rows), and
// per residual table and outlier list in report.json (--max_report_rows), when
// the caller does not say; 0 means no limit in both.
constexpr size_t kDefaultMaxTextRows = 40;
constexpr size_t kDefaultMaxReportRows = 100000;

// Cutting a long table (every writer, one rule: SelectRowsToShow in
// report_format.h): the rows kept are the flagged ones first (every one up to
// the bound; the first ones in table order when there are more), then the
// unflagged ones in table order until the bound; they are written in table
// order. Min / median / max still cover every row.
//
// Each flagged observation once: an outlier that names its table row
// (ReportOutlier::table, ::row) is shown in the text and HTML as that row, with
// its place in a "where" column (when some outlier's place is not its row's
// label: "data/calibration.txt:17" for line "17") and its reason in a "reason"
// column; the Outliers section only counts those and lists the others.

// The terminal text of a report, plain ASCII ("+-" for plus-minus) when the
// report's strings are: title (underlined) and command line, notes, matrices
// (FormatMatrixNumpy), the closed-form vs refined table (columns quantity |
// closed form +- 1 sigma | refined +- 1 sigma | truth | unit, the truth column
// only when some value has one, rows grouped by `group` in order of first
// appearance), metrics, residual tables, outliers, warnings, solver runs,
// inputs, images. Empty sections are left out. A residual table shows at most
// `max_rows` rows (0 = all), with "..." where rows are skipped, min / median /
// max of every column over all rows, and, when cut, the line "... N more rows[,
// K of them flagged] (see report.json, or --max_rows)". The outliers that are
// no table's row are listed at most `max_rows`, with "... N more outliers
// (...)" the same way.
std::string ReportToText(const Report& report,
                         size_t max_rows = kDefaultMaxTextRows);

// Everything in the report as JSON:
//   {"schema_version": Report::kSchemaVersion, "title", "command_line",
//    "inputs": [{"key", "value"}...] (an array, to keep the order),
//    "notes": [...], "matrices": [{"name", "description", "rows", "cols",
//    "data": [[row]...]}], "values": [{"group", "name", "unit", "closed_form",
//    "closed_form_sigma", "refined",
//                "refined_sigma", "truth"}], "metrics": [{"name", "value",
//                "unit", "description"}],
//    "tables": [{"name", "caption", "label_column", "columns",
//                "rows": [{"label", "values": [...], "flagged"}],
//                "rows_left_out"}],
//    "outliers": [{"where", "value", "unit", "reason"}], "outliers_left_out",
//    "solver_runs": [{"stage", "brief_report", "iterations", "initial_cost",
//    "final_cost",
//                     "termination", "usable", "time_s"}],
//    "warnings": [...], "images": [{"path", "caption"}]}
// A table keeps at most `max_rows` rows (0 = all; chosen as above) and
// "rows_left_out" says how many it left out (0 when none); "outliers" keeps
// the first `max_rows` outliers and "outliers_left_out" counts the rest.
// Missing optionals and non-finite numbers are null. Strings that are not valid
// UTF-8 (file names in another encoding) have each bad byte replaced by U+FFFD,
// so dump() cannot throw.
nlohmann::json ReportToJson(const Report& report,
                            size_t max_rows = kDefaultMaxReportRows);

// A self-contained HTML5 page (inline CSS and SVG, no script, font or other
// external resource; every report string escaped): a header with the title,
// command line and at-a-glance chips, then the same sections as the text. Each
// residual table gets a chart of its first column: a bar per row, flagged rows
// red and marked under the axis, a dashed line at the median; above 2000 rows a
// histogram of that column instead (flagged counts stacked in red). The table
// itself shows at most 500 rows, and at most `max_rows` when that is smaller
// and not 0 (chosen as above), with a note of how many it left out, pointing
// to report.json; the Outliers section the same. Each ReportImage is embedded
// as a base64 data URI read from `image_folder` + "/" + path (path as given
// when `image_folder` is empty; MIME type from the extension, PNG by default);
// a missing or empty file is shown as a visible note, not an error. A residual
// table adds at most ~0.5 MB to the page whatever its number of rows (images
// add their own size).
std::string ReportToHtml(const Report& report,
                         const std::string& image_folder,
                         size_t max_rows = kDefaultMaxReportRows);

}  // namespace calib
