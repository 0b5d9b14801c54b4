// The SVG plotting model: ticks, polyline simplification and what an SVG holds.
#include "report/plot.h"

#include <gtest/gtest.h>

#include <cmath>
#include <regex>

namespace idvo::report {
namespace {

size_t Count(const std::string& text, const std::string& part) {
  size_t n = 0;
  for (size_t at = text.find(part); at != std::string::npos; at = text.find(part, at + 1)) ++n;
  return n;
}

TEST(NiceTicks, StepsOfOneTwoOrFiveTimesAPowerOfTen) {
  EXPECT_EQ(NiceTicks(0, 10, 5), (std::vector<double>{0, 2, 4, 6, 8, 10}));
  EXPECT_EQ(NiceTicks(-0.3, 0.3, 3), (std::vector<double>{-0.2, 0, 0.2}));
  EXPECT_EQ(NiceTicks(1.9, 10.2, 4), (std::vector<double>{2, 4, 6, 8, 10}));
  const std::vector<double> big = NiceTicks(-460, 480, 10);
  EXPECT_EQ(big.front(), -400);
  EXPECT_EQ(big.back(), 400);
  EXPECT_EQ(big[1] - big[0], 100);
  EXPECT_TRUE(NiceTicks(1, 1, 5).empty());
  EXPECT_TRUE(NiceTicks(0, NAN, 5).empty());
}

TEST(SimplifyPolyline, DropsCollinearPointsAndKeepsCorners) {
  std::vector<double> x, y;
  for (int i = 0; i <= 100; ++i) {
    x.push_back(i);
    y.push_back(i <= 50 ? 0.0 : i - 50.0);  // a corner at 50
  }
  EXPECT_EQ(SimplifyPolyline(x, y, 0.3), (std::vector<size_t>{0, 50, 100}));
  // A one-point spike above the tolerance survives; one below does not.
  y.assign(101, 0.0);
  y[20] = 0.5;
  y[70] = 0.1;
  EXPECT_EQ(SimplifyPolyline(x, y, 0.3), (std::vector<size_t>{0, 19, 20, 21, 100}));
}

TEST(RenderSvg, HoldsTitleAxesLegendAndOneLinePerRun) {
  Plot p;
  p.title = "Speed <test> & more";
  p.x_label = "time (s)";
  p.y_label = "speed (m/s)";
  Series gt;
  gt.label = "ground truth";
  gt.x = {0, 1, 2, 3, 4, 5};
  gt.y = {1, 2, NAN, 4, 5, 7};  // NaN breaks the line in two
  Series est;
  est.label = "method A";
  est.color = MethodColor(0);
  est.x = {0, 5};
  est.y = {0, 8};
  p.series = {gt, est};
  p.vertical_lines.push_back({2.5, "a_typ"});
  const std::string svg = RenderSvg(p);
  EXPECT_EQ(svg.rfind("<svg xmlns=\"http://www.w3.org/2000/svg\"", 0), 0u);
  EXPECT_NE(svg.find("Speed &lt;test&gt; &amp; more"), std::string::npos);
  EXPECT_NE(svg.find(">time (s)</text>"), std::string::npos);
  EXPECT_NE(svg.find(">speed (m/s)</text>"), std::string::npos);
  EXPECT_NE(svg.find(">ground truth</text>"), std::string::npos);
  EXPECT_NE(svg.find(">method A</text>"), std::string::npos);
  EXPECT_NE(svg.find(">a_typ</text>"), std::string::npos);
  EXPECT_EQ(Count(svg, "<polyline"), 3u);  // two runs of the ground truth, one estimate
  EXPECT_EQ(Count(svg, "stroke=\"" + MethodColor(0) + "\""), 2u);  // legend + line
  // Ticks cover the data: 0..8 on y.
  EXPECT_NE(svg.find(">8</text>"), std::string::npos);
  EXPECT_NE(svg.find(">0</text>"), std::string::npos);
  // No external reference (the only URL is the SVG namespace).
  EXPECT_EQ(Count(svg, "http"), 1u);
  EXPECT_EQ(svg.find("href"), std::string::npos);
}

TEST(RenderSvg, EqualAspectGivesOneScaleToBothAxes) {
  Plot p;
  p.width = 800;
  p.height = 400;
  p.equal_aspect = true;
  Series s;
  s.x = {0, 100};
  s.y = {0, 10};
  p.series = {s};
  const std::string svg = RenderSvg(p);
  // The polyline's two points: 100 m in x and 10 m in y must be 10:1 in pixels.
  const std::regex points("points=\"([0-9.]+),([0-9.]+) ([0-9.]+),([0-9.]+) \"");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(svg, m, points)) << svg;
  const double dx = std::stod(m[3]) - std::stod(m[1]);
  const double dy = std::stod(m[2]) - std::stod(m[4]);
  EXPECT_NEAR(dx / dy, 10.0, 0.05);
}

TEST(RenderSvg, BoxPlotDrawsOneBoxPerMethodAndCategory) {
  Plot p;
  p.categories = {"09", "10"};
  for (size_t c = 0; c < 2; ++c) {
    for (size_t m = 0; m < 3; ++m) {
      p.boxes.push_back(
          {c, "m" + std::to_string(m), MethodColor(m), 0.1, 0.2, 0.3, 0.4, 0.5, 0.31, 10});
    }
  }
  const std::string svg = RenderSvg(p);
  EXPECT_EQ(Count(svg, "fill-opacity=\"0.18\""), 6u);
  EXPECT_NE(svg.find(">09</text>"), std::string::npos);
  EXPECT_NE(svg.find(">10</text>"), std::string::npos);
  EXPECT_NE(svg.find(">m2</text>"), std::string::npos);
}

TEST(EscapeXml, EscapesMarkup) { EXPECT_EQ(EscapeXml("a<b>&\"'"), "a&lt;b&gt;&amp;&quot;&#39;"); }

}  // namespace
}  // namespace idvo::report
