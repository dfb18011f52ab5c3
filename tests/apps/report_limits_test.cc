// The apps' report bounds (--max_rows, --max_report_rows): a calib_handeye run
// on 20,000 point pairs prints a bounded report that lists each flagged pair
// once, and report.json keeps the rows up to its bound and says how many it
// left out. Every app that writes a report has both flags.
#include "tests/testing/run_app.h"
#include "tests/testing/temp_dir.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <stdlib.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace calib {
namespace {

namespace fs = std::filesystem;
using calib::testing::ReadAll;
using calib::testing::RunApp;
using calib::testing::RunResult;
using calib::testing::ShellQuote;
using ::testing::HasSubstr;
using ::testing::Not;

constexpr int kNumPairs = 20000;

class ReportLimits : public calib::testing::TempDirTest {
 protected:
  // calib_synth's 20,000 pairs (10 % gross outliers), written once for all the
  // tests and copied into each test's folder_.
  static void SetUpTestSuite() {
    std::string pattern =
        (fs::temp_directory_path() / "calib_report_limits_XXXXXX").string();
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    *pairs_folder_ = pattern;
    const RunResult synth = RunApp({CALIB_SYNTH_BIN,
                                    "--kind=point_pairs",
                                    "--num_pairs=" + std::to_string(kNumPairs),
                                    "--out_dir=" + pattern});
    ASSERT_EQ(synth.status, 0) << synth.err;
  }
  static void TearDownTestSuite() { fs::remove_all(*pairs_folder_); }

  void SetUp() override {
    TempDirTest::SetUp();
    fs::copy_file(*pairs_folder_ / "calibration.txt",
                  folder_ / "calibration.txt");
  }

  // calib_handeye --mode=points on them, writing into folder_/out, with
  // `flags` (shell text) added.
  RunResult Handeye(const std::string& flags) {
    return RunApp(ShellQuote(CALIB_HANDEYE_BIN) + " --mode=points --input=" +
                  ShellQuote((folder_ / "calibration.txt").string()) +
                  " --out_dir=" + ShellQuote((folder_ / "out").string()) + " " +
                  flags);
  }

  nlohmann::json ReportJson() {
    return nlohmann::json::parse(ReadAll(folder_ / "out" / "report.json"));
  }

  static inline fs::path* const pairs_folder_ = new fs::path;
};

size_t CountLines(const std::string& text) {
  return static_cast<size_t>(std::count(text.begin(), text.end(), '\n'));
}

// The input line numbers of report.json's outliers ("...calibration.txt:17").
std::vector<std::string> OutlierLines(const nlohmann::json& report) {
  std::vector<std::string> lines;
  for (const nlohmann::json& outlier : report.at("outliers")) {
    const std::string where = outlier.at("where");
    lines.push_back(where.substr(where.rfind(':') + 1));
  }
  return lines;
}

// How many lines of the terminal report name input line `line`: as the label
// of a table row ("17     | ...") or as an outlier's place ("...txt:17 ").
int TimesListed(const std::string& text, const std::string& line) {
  int count = 0;
  std::istringstream in(text);
  for (std::string row; std::getline(in, row);) {
    const bool label =
        row.rfind(line + " ", 0) == 0 && row.find('|') != std::string::npos;
    const bool place =
        row.find("calibration.txt:" + line + " ") != std::string::npos;
    count += (label || place) ? 1 : 0;
  }
  return count;
}

TEST_F(ReportLimits, TerminalReportIsBoundedAndListsEachFlaggedPairOnce) {
  const RunResult r = Handeye("");
  ASSERT_EQ(r.status, 0) << r.err;
  // About 6,000 lines before the bound; the report around the table is ~100.
  EXPECT_LT(CountLines(r.out), 250u) << r.out;
  const nlohmann::json json = ReportJson();
  const std::vector<std::string> flagged = OutlierLines(json);
  ASSERT_GT(flagged.size(), 40u);  // more flagged pairs than rows shown
  int shown = 0;
  for (const std::string& line : flagged) {
    const int times = TimesListed(r.out, line);
    EXPECT_LE(times, 1) << "line " << line << " is listed " << times
                        << " times";
    shown += times;
  }
  EXPECT_EQ(shown, 40);  // --max_rows' default, all of them flagged rows
  const size_t flagged_left_out = flagged.size() - 40;
  EXPECT_THAT(r.out,
              HasSubstr("\n... " + std::to_string(kNumPairs - 40) +
                        " more rows, " + std::to_string(flagged_left_out) +
                        " of them flagged (see report.json, or "
                        "--max_rows)\n"));
}

TEST_F(ReportLimits, MaxRowsSetsTheTerminalBoundAndZeroListsEveryRow) {
  const RunResult five = Handeye("--max_rows=5");
  ASSERT_EQ(five.status, 0) << five.err;
  size_t outlier_rows = 0;
  for (size_t at = five.out.find("| OUTLIER |"); at != std::string::npos;
       at = five.out.find("| OUTLIER |", at + 1)) {
    ++outlier_rows;
  }
  EXPECT_EQ(outlier_rows, 5u);

  const RunResult all = Handeye("--max_rows=0");
  ASSERT_EQ(all.status, 0) << all.err;
  EXPECT_GT(CountLines(all.out), static_cast<size_t>(kNumPairs));
  EXPECT_THAT(all.out, Not(HasSubstr("more rows")));
  for (const std::string& line : OutlierLines(ReportJson())) {
    ASSERT_EQ(TimesListed(all.out, line), 1) << "line " << line;
  }
}

TEST_F(ReportLimits, ReportJsonKeepsRowsUpToItsBoundAndCountsTheRest) {
  // The default bound (100,000) keeps all 20,000 rows.
  ASSERT_EQ(Handeye("").status, 0);
  const nlohmann::json full = ReportJson();
  ASSERT_EQ(full.at("tables").size(), 1u);
  EXPECT_EQ(full["tables"][0].at("rows").size(),
            static_cast<size_t>(kNumPairs));
  EXPECT_EQ(full["tables"][0].at("rows_left_out"), 0);
  EXPECT_EQ(full.at("outliers_left_out"), 0);
  const size_t num_flagged = full.at("outliers").size();
  ASSERT_GT(num_flagged, 500u);

  const RunResult r = Handeye("--max_report_rows=500");
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json cut = ReportJson();
  const nlohmann::json& table = cut["tables"][0];
  ASSERT_EQ(table.at("rows").size(), 500u);
  EXPECT_EQ(table.at("rows_left_out"), kNumPairs - 500);
  // Flagged rows first: there are more than 500, so every row kept is one.
  for (const nlohmann::json& row : table.at("rows")) {
    ASSERT_TRUE(row.at("flagged").get<bool>()) << row.dump();
  }
  EXPECT_EQ(cut.at("outliers").size(), 500u);
  EXPECT_EQ(cut.at("outliers_left_out"), num_flagged - 500);
  const std::string html = ReadAll(folder_ / "out" / "report.html");
  EXPECT_THAT(html,
              HasSubstr("Showing 500 of 20000 rows (flagged rows first)"));

  ASSERT_EQ(Handeye("--max_report_rows=100").status, 0);
  EXPECT_THAT(ReadAll(folder_ / "out" / "report.html"),
              HasSubstr("Showing 100 of 20000 rows"));

  ASSERT_EQ(Handeye("--max_report_rows=0").status, 0);
  EXPECT_EQ(ReportJson()["tables"][0].at("rows").size(),
            static_cast<size_t>(kNumPairs));
}

TEST_F(ReportLimits, NegativeBoundsAreUsageErrors) {
  for (const char* flag : {"--max_rows=-1", "--max_report_rows=-5"}) {
    const RunResult r = Handeye(flag);
    EXPECT_EQ(r.status, 2) << flag << "\n" << r.err;
    EXPECT_THAT(r.err, HasSubstr(std::string(flag).substr(0, 10))) << flag;
  }
}

TEST(ReportLimitFlags, EveryAppThatWritesAReportHasThemInItsHelp) {
  for (const char* app : {CALIB_HANDEYE_BIN,
                          CALIB_REGISTER_BIN,
                          CALIB_CAMERA_BIN,
                          CALIB_THERMAL_BIN}) {
    const RunResult r = RunApp({app, "--help"});
    EXPECT_EQ(r.status, 0) << app;
    EXPECT_THAT(r.out, HasSubstr("--max_rows (uint32) [40]")) << app;
    EXPECT_THAT(r.out, HasSubstr("--max_report_rows (uint32) [100000]")) << app;
  }
  // calib_synth writes no report.
  const RunResult synth = RunApp({CALIB_SYNTH_BIN, "--help"});
  EXPECT_THAT(synth.out, Not(HasSubstr("--max_rows")));
}

}  // namespace
}  // namespace calib
