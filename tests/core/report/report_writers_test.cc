#include "core/report/report_writers.h"

#include "core/report/report.h"

#include <Eigen/Core>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

namespace calib {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

// A valid 1x1 red RGBA PNG (70 bytes: signature, IHDR, IDAT, IEND), as base64.
constexpr char kTinyPngBase64[] =
    "iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAYAAAAfFcSJAAAADUlEQVR42mP8z8DwHwAFBQIAX8"
    "jx0gAAAABJRU5ErkJggg==";

std::string DecodeBase64(const std::string& text) {
  std::string bytes;
  unsigned int buffer = 0;
  int bits = 0;
  for (char c : text) {
    int value = -1;
    if (c >= 'A' && c <= 'Z') value = c - 'A';
    if (c >= 'a' && c <= 'z') value = c - 'a' + 26;
    if (c >= '0' && c <= '9') value = c - '0' + 52;
    if (c == '+') value = 62;
    if (c == '/') value = 63;
    if (value < 0) continue;  // '=' padding
    buffer = (buffer << 6) | static_cast<unsigned int>(value);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      bytes += static_cast<char>((buffer >> bits) & 0xFF);
    }
  }
  return bytes;
}

size_t CountOccurrences(const std::string& text, const std::string& needle) {
  size_t count = 0;
  for (size_t at = text.find(needle); at != std::string::npos;
       at = text.find(needle, at + 1)) {
    ++count;
  }
  return count;
}

// A test folder that exists (gtest's TempDir) holding a file `name` with
// `bytes`.
std::string WriteTempFile(const std::string& name, const std::string& bytes) {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream file(path, std::ios::binary);
  file << bytes;
  return path;
}

Eigen::MatrixXd IssueMatrix() {
  Eigen::MatrixXd matrix(4, 4);
  matrix << 0.00609639, 0.00918406, 0.99993924, 0.46044048,  //
      -0.04944292, 0.99873755, -0.00887158, -0.13002717,     //
      -0.99875835, -0.04938583, 0.00654278, 0.61125747,      //
      0.0, 0.0, 0.0, 1.0;
  return matrix;
}

// A report with every field filled.
Report FullReport() {
  Report report;
  report.title = "calib_handeye --mode=points";
  report.command_line =
      "calib_handeye --mode=points --input=data/calibration.txt --loss=cauchy";
  report.inputs = {{"input", "data/calibration.txt"},
                   {"loss", "cauchy"},
                   {"loss_scale", "2"}};
  report.notes = {"p_in_robot = robot_from_camera * p_in_camera"};
  report.matrices.push_back(
      {"robot_from_camera (refined)",
       "p_in_robot = robot_from_camera * p_in_camera; metres",
       IssueMatrix()});
  report.matrices.push_back(
      {"covariance (refined)", "deg^2", Eigen::MatrixXd::Identity(2, 2)});

  ReportValue rx;
  rx.group = "rotation";
  rx.name = "rx";
  rx.unit = "deg";
  rx.closed_form = 12.345678;
  rx.closed_form_sigma = 0.25;
  rx.refined = 12.3;
  rx.refined_sigma = 0.0123;
  rx.truth = 12.3001;
  ReportValue tx;
  tx.group = "translation";
  tx.name = "tx";
  tx.unit = "mm";
  tx.closed_form = 460.44;
  tx.refined = 460.5;
  tx.refined_sigma = 0.7;
  ReportValue scale;
  scale.group = "translation";
  scale.name = "scale";
  scale.refined = 1.0000123456;
  report.values = {rx, tx, scale};

  report.metrics.push_back(
      {"rms_error_mm", 1.2345, "mm", "RMS of the 3-D point distances"});
  report.metrics.push_back({"num_pairs", 5, "", "point pairs used"});

  ReportTable table;
  table.name = "pairs";
  table.caption = "distance of each point pair after refinement";
  table.label_column = "line";
  table.columns = {"error_mm", "weight"};
  for (int i = 0; i < 5; ++i) {
    table.labels.push_back(std::to_string(i + 1));
    table.values.push_back({0.5 + 0.1 * i, 1.0});
    table.flagged.push_back(false);
  }
  table.values[3] = {52.1, 0.002};
  table.flagged[3] = true;
  report.tables.push_back(table);

  report.outliers.push_back({"data/calibration.txt:4",
                             52.1,
                             "mm",
                             "error 52.1 mm > 3.1 mm (3-sigma rule)",
                             "",
                             0});

  ReportSolverRun run;
  run.stage = "refinement";
  run.brief_report =
      "Ceres Solver Report: Iterations: 7, Initial cost: 1.2e+02";
  run.iterations = 7;
  run.initial_cost = 120.0;
  run.final_cost = 0.34;
  run.termination = "CONVERGENCE";
  run.usable = true;
  run.time_s = 0.012;
  report.solver_runs.push_back(run);

  report.warnings = {"only 5 point pairs: the covariance is rough"};
  report.images = {{"residuals.png", "residual per pair", ""}};
  return report;
}

// A table of `num_rows` rows of two columns, every `flag_every`-th row flagged.
ReportTable LargeTable(int num_rows, int flag_every) {
  ReportTable table;
  table.name = "corners";
  table.caption = "reprojection error per corner";
  table.label_column = "image:corner";
  table.columns = {"error_px", "weight"};
  table.labels.reserve(num_rows);
  table.values.reserve(num_rows);
  for (int i = 0; i < num_rows; ++i) {
    table.labels.push_back("left" + std::to_string(i / 54) +
                           ".jpg:" + std::to_string(i % 54));
    const bool flagged = i % flag_every == flag_every - 1;
    table.values.push_back(
        {flagged ? 25.0 + i % 7 : 0.1 + 0.01 * (i % 37), 1.0});
    table.flagged.push_back(flagged);
  }
  return table;
}

// --- FormatMatrixNumpy
// -------------------------------------------------------------------

TEST(FormatMatrixNumpy, MatchesNumpyOnTheIssueExample) {
  const std::string expected =
      "[[ 0.00609639,  0.00918406,  0.99993924,  0.46044048],\n"
      " [-0.04944292,  0.99873755, -0.00887158, -0.13002717],\n"
      " [-0.99875835, -0.04938583,  0.00654278,  0.61125747],\n"
      " [ 0.00000000,  0.00000000,  0.00000000,  1.00000000]]";
  EXPECT_EQ(FormatMatrixNumpy(IssueMatrix()), expected);
  EXPECT_EQ(FormatMatrixNumpy(IssueMatrix(), 8), expected);
}

TEST(FormatMatrixNumpy, NegativeZeroPrintsAsZero) {
  Eigen::MatrixXd matrix(1, 3);
  matrix << -0.0, -1e-12, 0.0;
  EXPECT_EQ(FormatMatrixNumpy(matrix),
            "[[ 0.00000000,  0.00000000,  0.00000000]]");
  matrix << -0.0, -0.5, 0.0;
  EXPECT_EQ(FormatMatrixNumpy(matrix),
            "[[ 0.00000000, -0.50000000,  0.00000000]]");
}

TEST(FormatMatrixNumpy, OneByOne) {
  EXPECT_EQ(FormatMatrixNumpy(Eigen::MatrixXd::Constant(1, 1, 2.5)),
            "[[ 2.50000000]]");
  EXPECT_EQ(FormatMatrixNumpy(Eigen::MatrixXd::Constant(1, 1, -2.5), 3),
            "[[-2.500]]");
}

TEST(FormatMatrixNumpy, SixBySixIsAlignedToTheWidestEntry) {
  Eigen::MatrixXd matrix = Eigen::MatrixXd::Identity(6, 6) * 1e-4;
  matrix(0, 5) = -123.5;
  matrix(5, 0) = 42.0;
  const std::string text = FormatMatrixNumpy(matrix, 4);
  // numpy 1.24: np.set_printoptions(precision=4, floatmode='fixed',
  // suppress=True, linewidth=10000); np.array2string(matrix, separator=', ').
  const std::string expected =
      "[[   0.0001,    0.0000,    0.0000,    0.0000,    0.0000, -123.5000],\n"
      " [   0.0000,    0.0001,    0.0000,    0.0000,    0.0000,    0.0000],\n"
      " [   0.0000,    0.0000,    0.0001,    0.0000,    0.0000,    0.0000],\n"
      " [   0.0000,    0.0000,    0.0000,    0.0001,    0.0000,    0.0000],\n"
      " [   0.0000,    0.0000,    0.0000,    0.0000,    0.0001,    0.0000],\n"
      " [  42.0000,    0.0000,    0.0000,    0.0000,    0.0000,    0.0001]]";
  EXPECT_EQ(text, expected);
  EXPECT_NE(text.back(), '\n');
}

TEST(FormatMatrixNumpy, EmptyAndNonFinite) {
  EXPECT_EQ(FormatMatrixNumpy(Eigen::MatrixXd(0, 0)), "[]");
  Eigen::MatrixXd matrix(1, 3);
  matrix << std::nan(""), std::numeric_limits<double>::infinity(), -1.0;
  EXPECT_EQ(FormatMatrixNumpy(matrix, 2), "[[  nan,   inf, -1.00]]");
}

// --- ReportToText
// ------------------------------------------------------------------------

TEST(ReportToText, ContainsEverySection) {
  const std::string text = ReportToText(FullReport());
  for (const char* section : {"calib_handeye --mode=points",
                              "command line: calib_handeye",
                              "Notes",
                              "Matrices",
                              "Closed form vs refined",
                              "Metrics",
                              "Residuals: pairs",
                              "Outliers (1)",
                              "Warnings (1)",
                              "Solver runs",
                              "Inputs",
                              "Images"}) {
    EXPECT_THAT(text, HasSubstr(section));
  }
  EXPECT_THAT(text, HasSubstr("p_in_robot = robot_from_camera * p_in_camera"));
  EXPECT_THAT(
      text,
      HasSubstr(" [-0.04944292,  0.99873755, -0.00887158, -0.13002717],"));
  EXPECT_THAT(text, HasSubstr("data/calibration.txt:4"));
  EXPECT_THAT(text, HasSubstr("CONVERGENCE"));
  EXPECT_THAT(text, HasSubstr("loss_scale : 2"));
  EXPECT_THAT(text, HasSubstr("OUTLIER"));
  // Plain ASCII only: every terminal shows it.
  for (char c : text)
    EXPECT_EQ(static_cast<unsigned char>(c) & 0x80, 0) << text;
}

TEST(ReportToText, ValuesTableShowsPlusMinusPerUnitPrecisionAndTruth) {
  const std::string text = ReportToText(FullReport());
  EXPECT_THAT(text, HasSubstr("12.3457 +- 0.2500"));  // deg: 4 decimals
  EXPECT_THAT(text, HasSubstr("12.3000 +- 0.0123"));
  EXPECT_THAT(text, HasSubstr("460.500 +- 0.700"));  // mm: 3 decimals
  EXPECT_THAT(text, HasSubstr("1.00001"));           // unitless: 6 significant
  EXPECT_THAT(text, HasSubstr("| truth"));
  EXPECT_THAT(text, HasSubstr("12.3001"));
  EXPECT_THAT(text, HasSubstr("rotation\n"));
  EXPECT_THAT(text, HasSubstr("translation\n"));

  Report no_truth = FullReport();
  no_truth.values[0].truth.reset();
  EXPECT_THAT(ReportToText(no_truth), Not(HasSubstr("truth")));
}

TEST(ReportToText, ValueColumnsAreAligned) {
  const std::string text = ReportToText(FullReport());
  // The header's separators and every row's separators sit in the same columns.
  const size_t header = text.find("quantity");
  ASSERT_NE(header, std::string::npos);
  const std::string header_line =
      text.substr(header, text.find('\n', header) - header);
  const size_t row = text.find("  rx ");
  ASSERT_NE(row, std::string::npos);
  const std::string row_line = text.substr(row, text.find('\n', row) - row);
  for (size_t i = 0; i < header_line.size(); ++i) {
    if (header_line[i] == '|') {
      EXPECT_EQ(row_line[i], '|') << header_line << "\n" << row_line;
    }
  }
}

TEST(ReportToText, LargeTableIsCappedButKeepsFlaggedRows) {
  Report report;
  report.tables.push_back(LargeTable(1000, 100));  // 10 flagged rows, far apart
  const std::string text = ReportToText(report, 20);
  EXPECT_EQ(CountOccurrences(text, "OUTLIER"), 10u);
  EXPECT_THAT(text,
              HasSubstr("\n... 980 more rows (see report.json, or "
                        "--max_rows)\n"));
  EXPECT_THAT(text, HasSubstr("left18.jpg:27"));  // row 999, flagged
  EXPECT_THAT(text, HasSubstr("median"));
  EXPECT_LT(text.size(), 5000u);

  // More flagged rows than fit: the first ones, up to the bound, and a line
  // saying how many flagged rows were left out.
  Report many_flagged;
  many_flagged.tables.push_back(LargeTable(100, 2));
  const std::string cut = ReportToText(many_flagged, 10);
  EXPECT_EQ(CountOccurrences(cut, "OUTLIER"), 10u);
  EXPECT_THAT(cut, HasSubstr("left0.jpg:1 "));   // row 1, the first flagged
  EXPECT_THAT(cut, HasSubstr("left0.jpg:19 "));  // row 19, the 10th
  EXPECT_THAT(cut, Not(HasSubstr("left0.jpg:21 ")));
  EXPECT_THAT(cut, Not(HasSubstr("left0.jpg:0 ")));  // unflagged: no room
  EXPECT_THAT(cut,
              HasSubstr("\n... 90 more rows, 40 of them flagged (see "
                        "report.json, or --max_rows)\n"));
}

TEST(ReportToText, DefaultBoundIs40RowsAndZeroMeansEveryRow) {
  Report report;
  report.tables.push_back(LargeTable(1000, 100));  // 10 flagged rows
  const std::string text = ReportToText(report);
  EXPECT_EQ(CountOccurrences(text, ".jpg:"), 40u);
  EXPECT_THAT(text, HasSubstr("... 960 more rows (see report.json"));
  const std::string all = ReportToText(report, 0);
  EXPECT_EQ(CountOccurrences(all, ".jpg:"), 1000u);
  EXPECT_THAT(all, Not(HasSubstr("more rows")));
}

TEST(ReportToText, AnOutlierThatIsATableRowIsListedOnce) {
  Report report = FullReport();
  report.outliers[0].table = "pairs";
  report.outliers[0].row = 3;
  const std::string text = ReportToText(report);
  // Shown as the flagged row, with its place (not its label "4") and reason;
  // not again under Outliers.
  EXPECT_EQ(CountOccurrences(text, report.outliers[0].reason), 1u);
  EXPECT_EQ(CountOccurrences(text, "data/calibration.txt:4"), 1u);
  EXPECT_THAT(text, HasSubstr("| flag    | where                  | reason"));
  // A place that is the row's label is not repeated in a "where" column.
  Report same = report;
  same.outliers[0].where = "4";
  EXPECT_THAT(ReportToText(same), Not(HasSubstr("where")));
  EXPECT_THAT(ReportToText(same), HasSubstr("| flag    | reason"));
  EXPECT_THAT(text, HasSubstr("Outliers (1)"));
  EXPECT_THAT(text, HasSubstr("1 is a flagged row of the residual tables"));
  // A row that is not in the table (or a table that does not exist): listed.
  report.outliers[0].row = 5;
  EXPECT_EQ(CountOccurrences(ReportToText(report), "data/calibration.txt:4"),
            1u);
  report.outliers[0].row = 3;
  report.outliers[0].table = "corners";
  EXPECT_EQ(CountOccurrences(ReportToText(report), "data/calibration.txt:4"),
            1u);
}

TEST(ReportToText, OutliersOutsideTablesAreCutAtTheBound) {
  Report report;
  for (int i = 0; i < 100; ++i) {
    report.outliers.push_back(
        {"view_" + std::to_string(i) + ".png", 3.0, "px", "blurred", "", 0});
  }
  const std::string text = ReportToText(report, 10);
  EXPECT_EQ(CountOccurrences(text, "blurred"), 10u);
  EXPECT_THAT(text,
              HasSubstr("\n... 90 more outliers (see report.json, or "
                        "--max_rows)\n"));
  EXPECT_EQ(CountOccurrences(ReportToText(report, 0), "blurred"), 100u);
}

TEST(ReportToText, TinySigmaIsNotPrintedAsZero) {
  Report report;
  ReportValue value;
  value.name = "rx";
  value.unit = "deg";
  value.refined = 1.0;
  value.refined_sigma = 0.00002;
  value.closed_form = -0.0;
  report.values.push_back(value);
  const std::string text = ReportToText(report);
  EXPECT_THAT(text, HasSubstr("1.0000 +- 2e-05"));
  EXPECT_THAT(text, Not(HasSubstr("-0.0000")));
}

TEST(ReportToText, ResidualColumnsShareTheirDecimals) {
  Report report;
  ReportTable table;
  table.name = "t";
  table.columns = {"weight"};
  table.labels = {"a", "b", "c"};
  table.values = {{0.99114}, {0.0493917}, {1.0}};
  table.flagged = {false, false, false};
  report.tables.push_back(table);
  const std::string text = ReportToText(report);
  // 6 significant digits of the largest value (1.00000), for every cell.
  EXPECT_THAT(text, HasSubstr("a      | 0.99114"));
  EXPECT_THAT(text, HasSubstr("b      | 0.04939"));
  EXPECT_THAT(text, HasSubstr("c      | 1.00000"));
}

TEST(ReportToText, EmptyReportDoesNotCrash) {
  const std::string text = ReportToText(Report());
  EXPECT_THAT(text, HasSubstr("calib report"));
}

// --- ReportToJson
// ------------------------------------------------------------------------

TEST(ReportToJson, RoundTripsEveryField) {
  const Report report = FullReport();
  const nlohmann::json json =
      nlohmann::json::parse(ReportToJson(report).dump(2));
  EXPECT_EQ(json.at("schema_version"), Report::kSchemaVersion);
  EXPECT_EQ(json.at("title"), report.title);
  EXPECT_EQ(json.at("command_line"), report.command_line);

  ASSERT_EQ(json.at("inputs").size(), report.inputs.size());
  for (size_t i = 0; i < report.inputs.size(); ++i) {
    EXPECT_EQ(json["inputs"][i].at("key"), report.inputs[i].first);
    EXPECT_EQ(json["inputs"][i].at("value"), report.inputs[i].second);
  }
  EXPECT_EQ(json.at("notes").get<std::vector<std::string>>(), report.notes);

  ASSERT_EQ(json.at("matrices").size(), 2u);
  const nlohmann::json& matrix = json["matrices"][0];
  EXPECT_EQ(matrix.at("name"), report.matrices[0].name);
  EXPECT_EQ(matrix.at("description"), report.matrices[0].description);
  EXPECT_EQ(matrix.at("rows"), 4);
  EXPECT_EQ(matrix.at("cols"), 4);
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      EXPECT_EQ(matrix.at("data")[r][c].get<double>(),
                report.matrices[0].value(r, c));
    }
  }

  ASSERT_EQ(json.at("values").size(), 3u);
  const nlohmann::json& rx = json["values"][0];
  EXPECT_EQ(rx.at("group"), "rotation");
  EXPECT_EQ(rx.at("name"), "rx");
  EXPECT_EQ(rx.at("unit"), "deg");
  EXPECT_EQ(rx.at("closed_form"), 12.345678);
  EXPECT_EQ(rx.at("closed_form_sigma"), 0.25);
  EXPECT_EQ(rx.at("refined"), 12.3);
  EXPECT_EQ(rx.at("refined_sigma"), 0.0123);
  EXPECT_EQ(rx.at("truth"), 12.3001);
  const nlohmann::json& tx = json["values"][1];
  EXPECT_TRUE(tx.at("closed_form_sigma").is_null());
  EXPECT_TRUE(tx.at("truth").is_null());
  EXPECT_EQ(tx.at("refined_sigma"), 0.7);

  ASSERT_EQ(json.at("metrics").size(), 2u);
  EXPECT_EQ(json["metrics"][0].at("name"), "rms_error_mm");
  EXPECT_EQ(json["metrics"][0].at("value"), 1.2345);
  EXPECT_EQ(json["metrics"][0].at("unit"), "mm");
  EXPECT_EQ(json["metrics"][0].at("description"),
            "RMS of the 3-D point distances");

  ASSERT_EQ(json.at("tables").size(), 1u);
  const nlohmann::json& table = json["tables"][0];
  EXPECT_EQ(table.at("name"), "pairs");
  EXPECT_EQ(table.at("caption"), report.tables[0].caption);
  EXPECT_EQ(table.at("label_column"), "line");
  EXPECT_EQ(table.at("columns").get<std::vector<std::string>>(),
            report.tables[0].columns);
  ASSERT_EQ(table.at("rows").size(), 5u);
  EXPECT_EQ(table.at("rows_left_out"), 0);
  for (size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(table["rows"][i].at("label"), report.tables[0].labels[i]);
    EXPECT_EQ(table["rows"][i].at("values").get<std::vector<double>>(),
              report.tables[0].values[i]);
    EXPECT_EQ(table["rows"][i].at("flagged").get<bool>(),
              report.tables[0].flagged[i]);
  }

  ASSERT_EQ(json.at("outliers").size(), 1u);
  EXPECT_EQ(json.at("outliers_left_out"), 0);
  EXPECT_EQ(json["outliers"][0].at("where"), "data/calibration.txt:4");
  EXPECT_EQ(json["outliers"][0].at("value"), 52.1);
  EXPECT_EQ(json["outliers"][0].at("unit"), "mm");
  EXPECT_EQ(json["outliers"][0].at("reason"), report.outliers[0].reason);

  ASSERT_EQ(json.at("solver_runs").size(), 1u);
  const nlohmann::json& run = json["solver_runs"][0];
  EXPECT_EQ(run.at("stage"), "refinement");
  EXPECT_EQ(run.at("brief_report"), report.solver_runs[0].brief_report);
  EXPECT_EQ(run.at("iterations"), 7);
  EXPECT_EQ(run.at("initial_cost"), 120.0);
  EXPECT_EQ(run.at("final_cost"), 0.34);
  EXPECT_EQ(run.at("termination"), "CONVERGENCE");
  EXPECT_EQ(run.at("usable"), true);
  EXPECT_EQ(run.at("time_s"), 0.012);

  EXPECT_EQ(json.at("warnings").get<std::vector<std::string>>(),
            report.warnings);
  ASSERT_EQ(json.at("images").size(), 1u);
  EXPECT_EQ(json["images"][0].at("path"), "residuals.png");
  EXPECT_EQ(json["images"][0].at("caption"), "residual per pair");
}

TEST(ReportToJson, TablesAndOutliersAreCutAtTheBoundFlaggedRowsFirst) {
  Report report;
  report.tables.push_back(LargeTable(1000, 100));  // rows 99, 199, ... flagged
  report.tables.push_back(LargeTable(100, 2));     // 50 flagged rows
  for (int i = 0; i < 30; ++i) {
    report.outliers.push_back(
        {"left0.jpg:" + std::to_string(i), 1.0, "px", "", "", 0});
  }
  const nlohmann::json json = ReportToJson(report, 25);
  const nlohmann::json& few = json["tables"][0];
  ASSERT_EQ(few.at("rows").size(), 25u);
  EXPECT_EQ(few.at("rows_left_out"), 975);
  // All 10 flagged rows, then the first 15 unflagged, in table order.
  int flagged = 0;
  for (const nlohmann::json& row : few["rows"])
    flagged += row.at("flagged").get<bool>() ? 1 : 0;
  EXPECT_EQ(flagged, 10);
  EXPECT_EQ(few["rows"][0].at("label"), "left0.jpg:0");
  EXPECT_EQ(few["rows"][14].at("label"), "left0.jpg:14");
  EXPECT_EQ(few["rows"][15].at("label"), "left1.jpg:45");   // row 99
  EXPECT_EQ(few["rows"][24].at("label"), "left18.jpg:27");  // row 999
  const nlohmann::json& many = json["tables"][1];
  ASSERT_EQ(many.at("rows").size(), 25u);
  EXPECT_EQ(many.at("rows_left_out"), 75);
  for (const nlohmann::json& row : many["rows"]) EXPECT_TRUE(row.at("flagged"));
  EXPECT_EQ(json.at("outliers").size(), 25u);
  EXPECT_EQ(json.at("outliers_left_out"), 5);
  EXPECT_EQ(json["outliers"][24].at("where"), "left0.jpg:24");

  // 0: no limit.
  const nlohmann::json all = ReportToJson(report, 0);
  EXPECT_EQ(all["tables"][0].at("rows").size(), 1000u);
  EXPECT_EQ(all["tables"][0].at("rows_left_out"), 0);
  EXPECT_EQ(all.at("outliers").size(), 30u);
  EXPECT_EQ(all.at("outliers_left_out"), 0);
}

TEST(ReportToJson, NonFiniteNumbersAreNull) {
  Report report;
  const double nan = std::nan("");
  const double inf = std::numeric_limits<double>::infinity();
  ReportValue value;
  value.name = "fx";
  value.refined = nan;
  value.refined_sigma = inf;
  report.values.push_back(value);
  report.metrics.push_back({"rms_error_px", nan, "px", ""});
  report.matrices.push_back({"m", "", Eigen::MatrixXd::Constant(1, 2, -inf)});
  ReportTable table;
  table.name = "t";
  table.columns = {"error_px"};
  table.labels = {"0"};
  table.values = {{nan}};
  table.flagged = {false};
  report.tables.push_back(table);

  const std::string text = ReportToJson(report).dump();
  EXPECT_THAT(text, Not(HasSubstr("NaN")));
  EXPECT_THAT(text, Not(HasSubstr("nan")));
  EXPECT_THAT(text, Not(HasSubstr("Infinity")));
  const nlohmann::json json = nlohmann::json::parse(text);
  EXPECT_TRUE(json["values"][0]["refined"].is_null());
  EXPECT_TRUE(json["values"][0]["refined_sigma"].is_null());
  EXPECT_TRUE(json["metrics"][0]["value"].is_null());
  EXPECT_TRUE(json["matrices"][0]["data"][0][1].is_null());
  EXPECT_TRUE(json["tables"][0]["rows"][0]["values"][0].is_null());
}

TEST(ReportToJson, InvalidUtf8IsReplacedSoDumpNeverThrows) {
  Report report;
  report.title = "image \xE9t\xE9.png";  // Latin-1 bytes, not UTF-8
  report.notes = {"ok \xC3\xA9"};        // valid UTF-8 stays as it is
  const nlohmann::json json = ReportToJson(report);
  std::string text;
  EXPECT_NO_THROW(text = json.dump());
  EXPECT_EQ(nlohmann::json::parse(text)["title"],
            "image \xEF\xBF\xBDt\xEF\xBF\xBD.png");
  EXPECT_EQ(nlohmann::json::parse(text)["notes"][0], "ok \xC3\xA9");
}

// --- ReportToHtml
// ------------------------------------------------------------------------

TEST(ReportToHtml, IsWellFormedAndEscaped) {
  Report report = FullReport();
  report.title = "<script>alert('x')</script> & \"more\"";
  report.tables[0].labels[0] = "<b>";
  const std::string html = ReportToHtml(report, ::testing::TempDir());
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_THAT(html, Not(HasSubstr("<script")));
  EXPECT_THAT(html, Not(HasSubstr("<b>")));
  EXPECT_THAT(html,
              HasSubstr("&lt;script&gt;alert(&#39;x&#39;)&lt;/script&gt; &amp; "
                        "&quot;more&quot;"));
  for (const char* tag : {"html",
                          "head",
                          "body",
                          "main",
                          "header",
                          "section",
                          "table",
                          "svg",
                          "tr",
                          "figure",
                          "ul",
                          "pre"}) {
    const std::string open = std::string("<") + tag;
    const std::string close = std::string("</") + tag + ">";
    // "<tr" also matches "<track"; none are written, so a plain count is exact
    // here.
    EXPECT_EQ(
        CountOccurrences(html, open + ">") + CountOccurrences(html, open + " "),
        CountOccurrences(html, close))
        << tag;
  }
  EXPECT_THAT(html, HasSubstr("<svg"));
  EXPECT_THAT(html, HasSubstr("class=\"bar flagged\""));
  EXPECT_THAT(html, HasSubstr("class=\"median\""));
  EXPECT_THAT(html, HasSubstr("error_mm"));
  // Self-contained: nothing is fetched from elsewhere.
  EXPECT_THAT(html, Not(HasSubstr("src=\"http")));
  EXPECT_THAT(html, Not(HasSubstr("href=\"http")));
  EXPECT_THAT(html, Not(HasSubstr("@import")));
  EXPECT_THAT(html, Not(HasSubstr("url(")));
}

TEST(ReportToHtml, ContainsEverySection) {
  const std::string html = ReportToHtml(FullReport(), ::testing::TempDir());
  for (const char* id : {"notes",
                         "matrices",
                         "values",
                         "metrics",
                         "residuals",
                         "images",
                         "outliers",
                         "warnings",
                         "solver",
                         "inputs"}) {
    EXPECT_THAT(html, HasSubstr(std::string("<section id=\"") + id + "\">"))
        << id;
  }
  EXPECT_THAT(html, HasSubstr("12.3457"));
  EXPECT_THAT(html, HasSubstr("&plusmn; 0.2500"));
  EXPECT_THAT(
      html,
      HasSubstr(" [-0.04944292,  0.99873755, -0.00887158, -0.13002717],"));
}

TEST(ReportToHtml, EmbedsImagesAsBase64AndNotesMissingOnes) {
  const std::string png = DecodeBase64(kTinyPngBase64);
  ASSERT_EQ(png.size(), 70u);
  ASSERT_EQ(png.substr(1, 3), "PNG");
  WriteTempFile("report_writers_test_tiny.png", png);

  Report report;
  report.images = {{"report_writers_test_tiny.png", "a red pixel", ""},
                   {"report_writers_test_missing.png", "not there", ""}};
  std::remove(
      (::testing::TempDir() + "/report_writers_test_missing.png").c_str());
  const std::string html = ReportToHtml(report, ::testing::TempDir());
  EXPECT_THAT(html,
              HasSubstr(std::string("<img src=\"data:image/png;base64,") +
                        kTinyPngBase64 + "\""));
  EXPECT_THAT(html, HasSubstr("Image not found"));
  EXPECT_THAT(html, HasSubstr("report_writers_test_missing.png"));
}

TEST(ReportToHtml, Base64PaddingForEveryLengthRoundTrips) {
  // 1, 2 and 3 byte images: '==' , '=' and no padding.
  for (const std::string& bytes : {std::string("\x89"),
                                   std::string("\x89P"),
                                   std::string("\x89PN"),
                                   std::string("\0\xFF\x10\x80", 4)}) {
    WriteTempFile("report_writers_test_bytes.png", bytes);
    Report report;
    report.images = {{"report_writers_test_bytes.png", "", ""}};
    const std::string html = ReportToHtml(report, ::testing::TempDir());
    const std::string prefix = "data:image/png;base64,";
    const size_t begin = html.find(prefix);
    ASSERT_NE(begin, std::string::npos);
    const size_t end = html.find('"', begin);
    const std::string encoded =
        html.substr(begin + prefix.size(), end - begin - prefix.size());
    EXPECT_EQ(encoded.size() % 4, 0u);
    EXPECT_EQ(DecodeBase64(encoded), bytes);
  }
}

TEST(ReportToHtml, LargeTableStaysSmallAndShowsAHistogram) {
  Report report = FullReport();
  report.tables.push_back(LargeTable(100000, 5000));  // 20 flagged rows
  const std::string html = ReportToHtml(report, ::testing::TempDir());
  EXPECT_LT(html.size(), 2u * 1024 * 1024);
  EXPECT_THAT(html, HasSubstr("histogram of error_px"));
  EXPECT_THAT(html, HasSubstr("Showing 500 of 100000 rows"));
  EXPECT_THAT(html, HasSubstr("99500 more in report.json"));
  // The 20 flagged rows all appear in the table, each with its badge, plus the
  // first table's 1.
  EXPECT_EQ(CountOccurrences(html, "<span class=\"badge bad\">outlier</span>"),
            21u);
}

TEST(ReportToHtml, ASmallerBoundCutsTablesAndOutliers) {
  Report report;
  report.tables.push_back(LargeTable(1000, 100));  // 10 flagged rows
  for (int i = 0; i < 30; ++i) {
    report.outliers.push_back(
        {"view" + std::to_string(i), 1.0, "px", "odd", "", 0});
  }
  const std::string html = ReportToHtml(report, "", 20);
  EXPECT_THAT(html, HasSubstr("Showing 20 of 1000 rows (flagged rows first)"));
  EXPECT_EQ(CountOccurrences(html, "<span class=\"badge bad\">outlier</span>"),
            10u);
  EXPECT_EQ(CountOccurrences(html, "<td>odd</td>"), 20u);
  EXPECT_THAT(html, HasSubstr("Showing 20 of 30 outliers"));
  // 0 = no bound of its own: the page's 500 rows.
  EXPECT_THAT(ReportToHtml(report, "", 0), HasSubstr("Showing 500 of 1000"));
}

TEST(ReportToHtml, AnOutlierThatIsATableRowIsShownThereOnce) {
  Report report = FullReport();
  report.outliers[0].table = "pairs";
  report.outliers[0].row = 3;
  const std::string html = ReportToHtml(report, ::testing::TempDir());
  EXPECT_EQ(CountOccurrences(html, "error 52.1 mm &gt; 3.1 mm (3-sigma rule)"),
            1u);
  EXPECT_THAT(html, HasSubstr("<th>where</th><th>reason</th>"));
  EXPECT_EQ(CountOccurrences(html, "data/calibration.txt:4"), 1u);
  EXPECT_THAT(html, HasSubstr("1 is a flagged row of the"));
}

TEST(ReportToHtml, MidSizeTableDrawsOneBarPerRow) {
  Report report;
  report.tables.push_back(LargeTable(1500, 100));
  const std::string html = ReportToHtml(report, "");
  EXPECT_THAT(html, HasSubstr("bar chart of error_px"));
  EXPECT_EQ(CountOccurrences(html, "<rect class=\"bar"), 1500u);
  EXPECT_EQ(CountOccurrences(html, "<rect class=\"bar flagged\""), 15u);
  EXPECT_LT(html.size(), 1024u * 1024);
}

TEST(ReportToHtml, BarsUpTo2000RowsHistogramAbove) {
  Report bars;
  bars.tables.push_back(LargeTable(2000, 1000));
  EXPECT_THAT(ReportToHtml(bars, ""), HasSubstr("bar chart of error_px"));
  Report histogram;
  histogram.tables.push_back(LargeTable(2001, 1000));
  const std::string html = ReportToHtml(histogram, "");
  EXPECT_THAT(html, HasSubstr("histogram of error_px"));
  EXPECT_THAT(html, Not(HasSubstr("bar chart of")));
}

TEST(ReportToHtml, EmptyReportAndRaggedTableDoNotCrash) {
  EXPECT_THAT(ReportToHtml(Report(), ""), HasSubstr("</html>"));
  Report report;
  ReportTable table;
  table.name = "ragged";
  table.columns = {"error_px", "weight"};
  table.labels = {"a", "b", "c"};
  table.values = {{1.0}, {2.0, 0.5}};
  table.flagged = {false, true};
  report.tables.push_back(table);
  EXPECT_THAT(ReportToHtml(report, ""), HasSubstr("</html>"));
  EXPECT_THAT(ReportToText(report), HasSubstr("ragged"));
  EXPECT_EQ(ReportToJson(report)["tables"][0]["rows"].size(), 3u);
}

}  // namespace
}  // namespace calib
