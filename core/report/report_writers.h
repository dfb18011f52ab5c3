#pragma once

#include <string>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "core/report/report.h"

namespace calib {

// A matrix printed as numpy prints it, `decimals` fixed decimals, columns aligned:
//   [[ 0.00609639,  0.00918406,  0.99993924,  0.46044048],
//    [-0.04944292,  0.99873755, -0.00887158, -0.13002717],
//    [ 0.00000000,  0.00000000,  0.00000000,  1.00000000]]
// (no trailing newline). Negative zero prints as " 0.00000000".
std::string FormatMatrixNumpy(const Eigen::MatrixXd& matrix, int decimals = 8);

// The terminal text of a report: title, notes, matrices, the closed-form vs refined table
// (value +- 1-sigma, unit), metrics, residual tables (at most `max_table_rows` rows each,
// flagged rows always shown, the rest summarised), outliers, warnings, solver runs.
std::string ReportToText(const Report& report, int max_table_rows = 60);

// Everything in the report as JSON, with "schema_version": Report::kSchemaVersion. Matrices are
// arrays of rows; missing optionals and non-finite numbers are null.
nlohmann::json ReportToJson(const Report& report);

// A self-contained HTML page (inline CSS and SVG charts, no external resource): the same
// sections as the text, a bar chart of the first column of each residual table with flagged
// rows in red, and each ReportImage embedded as a base64 data URI read from
// `image_folder`/path (a missing image is shown as a note, not an error).
std::string ReportToHtml(const Report& report, const std::string& image_folder);

}  // namespace calib
