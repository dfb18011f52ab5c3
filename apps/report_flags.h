#pragma once

#include <cstddef>

namespace calib {

// --max_rows and --max_report_rows, defined once for every app that writes a
// report (calib_camera, calib_thermal, calib_handeye, calib_register): the
// bounds it passes to the report writers (core/report/report_writers.h).
// Both are unsigned flags, so ParseAppCommandLine refuses a negative value
// (exit 2); 0 means no limit.

// --max_rows: rows per residual table (and of outliers) in the terminal text.
size_t MaxTextRows();

// --max_report_rows: rows per residual table (and of outliers) in report.json;
// report.html shows at most 500 of them, fewer when this is smaller.
size_t MaxReportRows();

}  // namespace calib
