#include "apps/report_flags.h"

#include "core/report/report_writers.h"

#include <gflags/gflags.h>

DEFINE_uint32(max_rows,
              calib::kDefaultMaxTextRows,
              "Rows per table printed in the terminal report: the flagged "
              "rows first, then the others in order, with a line saying how "
              "many were left out (report.json has more); 0 = no limit.");
DEFINE_uint32(max_report_rows,
              calib::kDefaultMaxReportRows,
              "Rows per table (and outliers) kept in report.json, chosen the "
              "same way, with a field saying how many were left out; "
              "report.html shows at most 500 of them. 0 = no limit.");

namespace calib {

size_t MaxTextRows() { return FLAGS_max_rows; }

size_t MaxReportRows() { return FLAGS_max_report_rows; }

}  // namespace calib
