// The page in a real browser: headless Chromium opens it from disk with the network off,
// logs no console message, and its screenshot shows the plots drawn in the methods' colours.
// A page with a script error and a blank page are caught by the same checks.
#include "report/plot.h"
#include "report/report.h"
#include "tests/report/report_fixtures.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;

namespace idvo::report {
namespace {

using testing::PixelsOf;
using testing::TempDir;

std::string Chromium() {
  if (const char* env = std::getenv("IDVO_CHROMIUM")) return env;
  for (const char* path : {"/usr/bin/chromium", "/usr/bin/chromium-browser"}) {
    if (fs::exists(path)) return path;
  }
  return "";
}

#define IDVO_REQUIRE_CHROMIUM(binary)                                                          \
  const std::string binary = Chromium();                                                       \
  if (binary.empty()) {                                                                        \
    if (std::getenv("IDVO_REQUIRE_BROWSER")) FAIL() << "chromium is required but not found";   \
    GTEST_SKIP() << "chromium not installed (apt-get install chromium): browser test skipped"; \
  }

struct BrowserRun {
  int status = -1;
  std::vector<std::string> console;  // console messages the page logged
  cv::Mat screenshot;
};

// Opens `page` the way the issue prescribes and screenshots the top `height` pixels.
BrowserRun Open(const std::string& binary, const TempDir& dir, const std::string& page,
                int height) {
  const std::string profile = dir.File("profile-" + std::to_string(std::rand()));
  const std::string shot = dir.File("shot.png");
  const std::string log = dir.File("chromium.log");
  fs::remove(shot);
  const std::string command =
      binary +
      " --headless --no-sandbox --disable-gpu --disable-background-networking --no-first-run"
      " --disable-dev-shm-usage"  // CI containers often have a small /dev/shm
      " --user-data-dir=" +
      profile + " --enable-logging=stderr --log-level=0 --hide-scrollbars --window-size=1280," +
      std::to_string(height) + " --screenshot=" + shot + " file://" + page + " > " + log + " 2>&1";
  BrowserRun run;
  run.status = std::system(command.c_str());
  std::ifstream in(log);
  for (std::string line; std::getline(in, line);) {
    if (line.find(":CONSOLE") != std::string::npos) run.console.push_back(line);
  }
  run.screenshot = cv::imread(shot, cv::IMREAD_COLOR);
  return run;
}

double NonWhiteShare(const cv::Mat& bgr) {
  size_t n = 0;
  for (int y = 0; y < bgr.rows; ++y) {
    for (int x = 0; x < bgr.cols; ++x) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
      n += p[0] < 235 || p[1] < 235 || p[2] < 235;
    }
  }
  return static_cast<double>(n) / static_cast<double>(bgr.total());
}

TEST(Browser, TheReportOpensWithoutErrorsAndItsPlotsDraw) {
  IDVO_REQUIRE_CHROMIUM(chromium);
  TempDir dir;
  const auto gt = testing::CarTrajectory(800, 21);
  ReportOptions o;
  o.pose = {"exact=" + testing::WritePoseEvaluation(dir, "a", gt, gt, "07"),
            "saw-tooth=" +
                testing::WritePoseEvaluation(dir, "b", gt, testing::SawTooth(gt, 0.6, 5, 3), "07")};
  o.output = dir.File("report.html");
  std::ostringstream out;
  ASSERT_EQ(RunReport(o, out), 0);

  const BrowserRun run = Open(chromium, dir, o.output, 2400);
  ASSERT_EQ(run.status, 0);
  EXPECT_TRUE(run.console.empty()) << run.console.front();
  ASSERT_FALSE(run.screenshot.empty()) << "no screenshot";
  EXPECT_EQ(run.screenshot.cols, 1280);
  // Plots drew: a page of text alone is ~2 % ink; the trajectory and curves add far more,
  // in the methods' colours.
  EXPECT_GT(NonWhiteShare(run.screenshot), 0.04);
  EXPECT_GT(PixelsOf(run.screenshot, MethodColor(0)), 500u);
  EXPECT_GT(PixelsOf(run.screenshot, MethodColor(1)), 500u);
}

TEST(Browser, TheChecksCatchAScriptErrorAndABlankPage) {
  IDVO_REQUIRE_CHROMIUM(chromium);
  TempDir dir;
  const std::string broken = dir.Write(
      "broken.html",
      "<!DOCTYPE html><html><body><p>text</p><script>undefinedFunction();</script></body></html>");
  const BrowserRun bad = Open(chromium, dir, broken, 600);
  ASSERT_EQ(bad.console.size(), 1u);
  EXPECT_NE(bad.console[0].find("undefinedFunction is not defined"), std::string::npos);
  EXPECT_LT(NonWhiteShare(bad.screenshot), 0.01);
  EXPECT_EQ(PixelsOf(bad.screenshot, MethodColor(0)), 0u);
}

}  // namespace
}  // namespace idvo::report
