#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace calib {

// The report model every calibration fills and every writer (text, JSON, HTML)
// reads. It knows no specific problem: a problem turns its Result into named
// values, matrices and tables. Writers: core/report/report_writers.h.

// One scalar unknown (or derived figure), closed form next to refined.
struct ReportValue {
  std::string group;  // "rotation", "translation", "intrinsics", ...
  std::string name;   // "rx", "tx", "fx", ...
  std::string unit;   // "deg", "mm", "px", "" (unitless)
  std::optional<double> closed_form;
  std::optional<double>
      closed_form_sigma;  // 1-sigma of the closed form, when known
  std::optional<double> refined;
  std::optional<double>
      refined_sigma;            // 1-sigma of the refined value, when known
  std::optional<double> truth;  // ground truth, when the data is synthetic
};

// A matrix worth printing: a transform, a covariance.
struct ReportMatrix {
  std::string name;  // "robot_from_camera (refined)", "covariance (refined)"
  std::string description;  // "p_in_robot = robot_from_camera * p_in_camera";
                            // units of entries
  Eigen::MatrixXd value;
};

// A scalar summary figure: RMS, leave-one-out error, counts.
struct ReportMetric {
  std::string name;  // "rms_error_mm"
  double value = 0.0;
  std::string unit;         // "mm"
  std::string description;  // one line saying what it is
};

// Per-observation residuals: one row per observation, labelled by where it came
// from.
struct ReportTable {
  std::string name;     // "pairs" (a JSON key: snake_case)
  std::string caption;  // one line for humans
  std::string
      label_column;  // header of the label column: "line", "image:corner"
  std::vector<std::string>
      columns;  // numeric column headers: "error_mm", "weight", ...
  std::vector<std::string> labels;  // one per row: "12", "left02.jpg:17"
  std::vector<std::vector<double>> values;  // rows x columns
  std::vector<bool> flagged;                // one per row: true for an outlier
};

// An observation that looks wrong, located so the user can find it in the
// input.
struct ReportOutlier {
  std::string where;   // "data/calibration.txt:17"
  double value = 0.0;  // the figure that flagged it (e.g. error in mm)
  std::string unit;
  std::string
      reason;  // "error 52.1 mm > 3.1 mm (3-sigma rule); robust weight 0.002"
  // The row of a residual table that holds the same observation, when one
  // does: `table` is that ReportTable's name ("" = none) and `row` its index.
  // The text and HTML writers then list the observation once, as that row
  // with this reason, instead of a second time under "Outliers".
  std::string table;
  size_t row = 0;
};

// One solver run (Ceres summary digest).
struct ReportSolverRun {
  std::string stage;         // "refinement"
  std::string brief_report;  // ceres::Solver::Summary::BriefReport()
  int iterations = 0;
  double initial_cost = 0.0;
  double final_cost = 0.0;
  std::string termination;  // "CONVERGENCE", "NO_CONVERGENCE", ...
  bool usable = false;
  double time_s = 0.0;
};

// A picture written next to the report (PNG), referenced by a path relative to
// the report.
struct ReportImage {
  std::string path;  // "residuals.png"
  std::string caption;
  // The encoded picture when the caller holds it in memory (it writes the
  // file itself, with the report, in one AtomicFileSet): the HTML writer
  // embeds these bytes instead of reading `path`. Not written to JSON.
  std::string bytes;
};

struct Report {
  static constexpr int kSchemaVersion = 1;

  std::string title;         // "calib_handeye --mode=points"
  std::string command_line;  // how it was run, to re-solve
  // Inputs and options used, in order: ("input", "data/calibration.txt"),
  // ("loss", "cauchy").
  std::vector<std::pair<std::string, std::string>> inputs;
  // Prose lines shown first: what the result means ("p_in_robot = ...").
  std::vector<std::string> notes;
  std::vector<ReportMatrix> matrices;
  std::vector<ReportValue> values;
  std::vector<ReportMetric> metrics;
  std::vector<ReportTable> tables;
  std::vector<ReportOutlier> outliers;
  std::vector<ReportSolverRun> solver_runs;
  std::vector<std::string> warnings;
  std::vector<ReportImage> images;
};

// The report every problem's MakeReport starts from: its title, how it was run
// and its inputs (the problem's ReportOptions), with nothing else filled yet.
inline Report StartReport(
    const std::string& title,
    const std::string& command_line,
    const std::vector<std::pair<std::string, std::string>>& inputs) {
  Report report;
  report.title = title;
  report.command_line = command_line;
  report.inputs = inputs;
  return report;
}

// Appends the metric {name, value, unit, description} to report->metrics.
inline void AddMetric(Report* report,
                      const std::string& name,
                      double value,
                      const std::string& unit,
                      const std::string& description) {
  report->metrics.push_back({name, value, unit, description});
}

}  // namespace calib
