// svg_plot: tick placement over random ranges, and the document it writes.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "starcal/ground/io/svg_plot.hpp"

namespace {

using starcal::ground::nice_ticks;
using starcal::ground::SvgPlot;

TEST(SvgPlot, TicksAreEvenlySpacedRoundNumbersInsideTheRange) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> exponent(-6.0, 6.0), unit(-1.0, 1.0);
  for (int trial = 0; trial < 2000; ++trial) {
    const double scale = std::pow(10.0, exponent(rng));
    double lo = unit(rng) * scale, hi = unit(rng) * scale;
    if (lo > hi) std::swap(lo, hi);
    if (!(hi - lo > 1e-3 * scale)) continue;
    const auto t = nice_ticks(lo, hi, 6);
    ASSERT_GE(t.size(), 2u) << lo << " " << hi;
    ASSERT_LE(t.size(), 7u) << lo << " " << hi;
    const double step = t[1] - t[0];
    // 1, 2 or 5 times a power of ten.
    const double mantissa = step / std::pow(10.0, std::floor(std::log10(step) + 1e-9));
    EXPECT_TRUE(std::abs(mantissa - 1.0) < 1e-6 || std::abs(mantissa - 2.0) < 1e-6 || std::abs(mantissa - 5.0) < 1e-6)
        << "step " << step;
    EXPECT_GE(t.front(), lo - 1e-9 * step);
    EXPECT_LT(t.front() - lo, step * (1.0 + 1e-9));
    EXPECT_LE(t.back(), hi + 1e-9 * step);
    EXPECT_LT(hi - t.back(), step * (1.0 + 1e-9));
    for (std::size_t k = 1; k < t.size(); ++k) EXPECT_NEAR(t[k] - t[k - 1], step, 1e-9 * step);
  }
}

TEST(SvgPlot, EmptyOrReversedRangeHasNoTicks) {
  EXPECT_TRUE(nice_ticks(1.0, 1.0).empty());
  EXPECT_TRUE(nice_ticks(2.0, 1.0).empty());
  EXPECT_TRUE(nice_ticks(0.0, 1.0, 0).empty());
  EXPECT_TRUE(nice_ticks(0.0, std::nan("")).empty());
}

TEST(SvgPlot, DocumentIsOneSvgElementWithEscapedText) {
  SvgPlot p(400, 300, "residuals <x & y>");
  p.set_axes(0.0, 1024.0, 0.0, 1024.0, "x \"px\"", "y (px)", true);
  p.arrow(100.0, 200.0, 5.0, -3.0, "#c00");
  p.dot(512.0, 512.0, 2.0, "#00c");
  p.dot(600.0, 600.0, 2.0, "#0a0");  // a legend entry appears only for a colour that was drawn
  p.legend("zone & polynomial", "#0a0");
  p.note("a < b");
  const std::string s = p.str();
  ASSERT_FALSE(s.empty());
  EXPECT_EQ(s.rfind("<?xml", 0), 0u) << "an XML declaration first";
  EXPECT_EQ(s.find("<svg"), s.find('\n') + 1) << "then the svg element";
  EXPECT_EQ(s.rfind("</svg>\n"), s.size() - 7);
  EXPECT_NE(s.find("residuals &lt;x &amp; y&gt;"), std::string::npos);
  EXPECT_NE(s.find("x &quot;px&quot;"), std::string::npos);
  EXPECT_NE(s.find("zone &amp; polynomial"), std::string::npos);
  EXPECT_NE(s.find("a &lt; b"), std::string::npos);
  EXPECT_EQ(s.find("<x &"), std::string::npos) << "raw text must not reach the document";
  // Every element opened is closed (or self-closed): as many '<' as '>'.
  std::size_t open = 0, close = 0;
  for (char c : s) {
    open += c == '<';
    close += c == '>';
  }
  EXPECT_EQ(open, close);
}

}  // namespace
