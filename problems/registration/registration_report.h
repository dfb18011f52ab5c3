#pragma once

#include "core/geometry/point_pairs.h"
#include "core/geometry/rigid3.h"
#include "core/io/transform_yaml.h"
#include "core/report/report.h"
#include "problems/registration/registration_types.h"

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace calib::registration {

// How to present a registration result.
struct ReportOptions {
  // Frame names: the result is `<target>_from_<source>` ("robot_from_camera").
  std::string source_frame = "source";
  std::string target_frame = "target";
  // Present the inverse, `<source>_from_<target>`, instead (--invert).
  bool invert = false;
  // Ground truth of target_from_source, when known (synthetic data): adds a
  // truth column and the error against it.
  std::optional<Rigid3> truth;
  std::string title;
  std::string command_line;
  std::vector<std::pair<std::string, std::string>> inputs;
};

// The presented transform: the refined target_from_source, or its inverse with
// --invert, and its name ("robot_from_camera" / "camera_from_robot") and
// direction in words.
struct PresentedTransform {
  std::string name;
  std::string direction;  // "p_in_robot = robot_from_camera * p_in_camera"
  Eigen::Matrix4d matrix;
  TransformRecord
      record;  // for handeye.yaml (covariance in the presented direction)
};
// A transform target_from_source with its scale and covariance (6x6, or 7x7
// with the scale last; empty when unknown), presented per `options`.
PresentedTransform PresentEstimate(const Rigid3& target_from_source,
                                   double scale,
                                   const Eigen::MatrixXd& covariance,
                                   const ReportOptions& options);
PresentedTransform PresentRefined(const Result& result,
                                  const ReportOptions& options);
PresentedTransform PresentClosedForm(const Result& result,
                                     const ReportOptions& options);

// The parts of a report shared by every registration (points mode and ICP):
// the matrices (refined, closed form, the refined covariance in deg and mm) and
// the six values side by side (rotation vector in degrees, translation in mm,
// each with its 1-sigma, and the truth when known) ...
void AddTransformSection(const PresentedTransform& closed,
                         const PresentedTransform& refined,
                         const ReportOptions& options,
                         Report* report);
// ... and the metrics of the refined rotation's 1-sigma about each axis and,
// with a truth, both estimates' errors.
void AddTransformMetrics(const PresentedTransform& closed,
                         const PresentedTransform& refined,
                         const ReportOptions& options,
                         Report* report);
// The largest |closed - refined| over the six components in refined sigmas (0
// without a refined covariance).
double ClosedFormSigmasFromRefined(const PresentedTransform& closed,
                                   const PresentedTransform& refined);

// The report: both estimates side by side (rotation vector in degrees and
// translation in mm, each with its 1-sigma), metrics, the per-pair table
// labelled by input line, outliers located as "<file>:<line>", warnings, and
// the solver run.
Report MakeReport(const PointPairs& pairs,
                  const Result& result,
                  const ReportOptions& options);

}  // namespace calib::registration
