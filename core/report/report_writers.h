#pragma once

#include "core/report/report.h"

#include <Eigen/Core>
#include <nlohmann/json.hpp>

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

// The terminal text of a report, plain ASCII ("+-" for plus-minus) when the
// report's strings are: title (underlined) and command line, notes, matrices
// (FormatMatrixNumpy), the closed-form vs refined table (columns quantity |
// closed form +- 1 sigma | refined +- 1 sigma | truth | unit, the truth column
// only when some value has one, rows grouped by `group` in order of first
// appearance), metrics, residual tables, outliers, warnings, solver runs,
// inputs, images. Empty sections are left out. A residual table shows at most
// `max_table_rows` rows: every flagged row (even when they alone are more),
// then the first unflagged ones, with "..." where rows are skipped, min /
// median / max of every column over all rows, and a line saying how many rows
// were left out and that report.json has them all.
std::string ReportToText(const Report& report, int max_table_rows = 60);

// Everything in the report as JSON:
//   {"schema_version": Report::kSchemaVersion, "title", "command_line",
//    "inputs": [{"key", "value"}...] (an array, to keep the order),
//    "notes": [...], "matrices": [{"name", "description", "rows", "cols",
//    "data": [[row]...]}], "values": [{"group", "name", "unit", "closed_form",
//    "closed_form_sigma", "refined",
//                "refined_sigma", "truth"}], "metrics": [{"name", "value",
//                "unit", "description"}],
//    "tables": [{"name", "caption", "label_column", "columns",
//                "rows": [{"label", "values": [...], "flagged"}]}],
//    "outliers": [{"where", "value", "unit", "reason"}],
//    "solver_runs": [{"stage", "brief_report", "iterations", "initial_cost",
//    "final_cost",
//                     "termination", "usable", "time_s"}],
//    "warnings": [...], "images": [{"path", "caption"}]}
// Missing optionals and non-finite numbers are null. Strings that are not valid
// UTF-8 (file names in another encoding) have each bad byte replaced by U+FFFD,
// so dump() cannot throw.
nlohmann::json ReportToJson(const Report& report);

// A self-contained HTML5 page (inline CSS and SVG, no script, font or other
// external resource; every report string escaped): a header with the title,
// command line and at-a-glance chips, then the same sections as the text. Each
// residual table gets a chart of its first column: a bar per row, flagged rows
// red and marked under the axis, a dashed line at the median; above 2000 rows a
// histogram of that column instead (flagged counts stacked in red). The table
// itself shows at most 500 rows (flagged rows always), with a note pointing to
// report.json. Each ReportImage is embedded as a base64 data URI read from
// `image_folder` + "/" + path (path as given when `image_folder` is empty; MIME
// type from the extension, PNG by default); a missing or empty file is shown as
// a visible note, not an error. A residual table adds at most ~0.5 MB to the
// page whatever its number of rows (images add their own size).
std::string ReportToHtml(const Report& report, const std::string& image_folder);

}  // namespace calib
