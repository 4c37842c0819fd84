#include "dsavoid/plot/validation_figure.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "dsavoid/plot/fit_figure.h"
#include "plot/cv_image.h"

namespace dsavoid {
namespace plot {
namespace {

cv::Scalar Bgr(const Rgb& c) { return cv::Scalar(c.b, c.g, c.r); }

const cv::Scalar kBlack(0, 0, 0);
const cv::Scalar kGrey(160, 160, 160);

double Percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double at = q * (v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(std::floor(at));
  if (i + 1 >= v.size()) return v.back();
  return v[i] + (at - i) * (v[i + 1] - v[i]);
}

void Text(cv::Mat* mat, const std::string& text, int x, int y, double scale,
          bool centred = false) {
  int baseline = 0;
  const cv::Size size =
      cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &baseline);
  if (centred) x -= size.width / 2;
  cv::putText(*mat, text, cv::Point(x, y), cv::FONT_HERSHEY_SIMPLEX, scale,
              kBlack, 1, cv::LINE_AA);
}

std::string Format(double v, const char* format) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), format, v);
  return buffer;
}

void BoxPanel(cv::Mat* mat, const std::vector<ValidationSeries>& series, int x0,
              int w, int h) {
  const int left = x0 + 70, right = x0 + w - 20, top = 50, bottom = h - 60;
  double lo = 1.0, hi = 1.0;
  for (const ValidationSeries& s : series) {
    for (double v : s.volume_ratios) {
      if (v > 0 && std::isfinite(v)) {
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
    }
  }
  const double llo = std::floor(std::log10(lo) * 4) / 4;
  const double lhi = std::ceil(std::log10(hi) * 4) / 4 + 1e-9;
  const auto Y = [&](double v) {
    return static_cast<int>(bottom - (std::log10(v) - llo) / (lhi - llo) *
                                         (bottom - top));
  };
  cv::rectangle(*mat, cv::Point(left, top), cv::Point(right, bottom), kBlack);
  for (double t : {0.5, 0.7, 1.0, 1.5, 2.0, 3.0, 5.0, 7.0, 10.0, 20.0, 50.0}) {
    const double lt = std::log10(t);
    if (lt < llo || lt > lhi) continue;
    const int y = Y(t);
    cv::line(*mat, cv::Point(left - 5, y), cv::Point(left, y), kBlack);
    Text(mat, Format(t, "%g"), left - 45, y + 5, 0.45);
    if (t == 1.0) {
      for (int x = left; x < right; x += 10) {
        cv::line(*mat, cv::Point(x, y), cv::Point(std::min(x + 5, right), y),
                 kGrey);
      }
    }
  }
  const int n = static_cast<int>(series.size());
  const double slot = static_cast<double>(right - left) / n;
  for (int i = 0; i < n; ++i) {
    std::vector<double> v;
    for (double r : series[i].volume_ratios) {
      if (r > 0 && std::isfinite(r)) v.push_back(r);
    }
    const int cx = static_cast<int>(left + slot * (i + 0.5));
    Text(mat, series[i].name, cx, bottom + 20, 0.42, true);
    if (v.empty()) continue;
    const int bw = static_cast<int>(slot * 0.3);
    const cv::Scalar colour = Bgr(ObjectColour(i));
    const int y05 = Y(Percentile(v, 0.05)), y95 = Y(Percentile(v, 0.95));
    const int y25 = Y(Percentile(v, 0.25)), y75 = Y(Percentile(v, 0.75));
    const int y50 = Y(Percentile(v, 0.5));
    cv::line(*mat, cv::Point(cx, y05), cv::Point(cx, y25), kBlack);
    cv::line(*mat, cv::Point(cx, y75), cv::Point(cx, y95), kBlack);
    cv::line(*mat, cv::Point(cx - bw / 2, y05), cv::Point(cx + bw / 2, y05),
             kBlack);
    cv::line(*mat, cv::Point(cx - bw / 2, y95), cv::Point(cx + bw / 2, y95),
             kBlack);
    cv::rectangle(*mat, cv::Point(cx - bw, y75), cv::Point(cx + bw, y25),
                  colour, cv::FILLED);
    cv::rectangle(*mat, cv::Point(cx - bw, y75), cv::Point(cx + bw, y25),
                  kBlack);
    cv::line(*mat, cv::Point(cx - bw, y50), cv::Point(cx + bw, y50), kBlack, 2);
    Text(mat, Format(Percentile(v, 0.5), "%.2f"), cx, bottom + 38, 0.38, true);
  }
  Text(mat,
       "volume / convex hull of the mesh (log; box 25-75 %, whiskers 5-95 %)",
       x0 + w / 2, top - 15, 0.45, true);
}

void HistogramPanel(cv::Mat* mat, const std::vector<ValidationSeries>& series,
                    int x0, int w, int h) {
  const int left = x0 + 60, right = x0 + w - 20, top = 50, bottom = h - 60;
  double lo = 0.9;
  for (const ValidationSeries& s : series) {
    for (double c : s.coverages) lo = std::min(lo, c);
  }
  lo = std::floor(lo * 10) / 10;
  constexpr int kBins = 20;
  std::vector<std::vector<int>> counts(series.size(),
                                       std::vector<int>(kBins, 0));
  int most = 1;
  for (std::size_t i = 0; i < series.size(); ++i) {
    for (double c : series[i].coverages) {
      const int b = std::clamp(static_cast<int>((c - lo) / (1.0 - lo) * kBins),
                               0, kBins - 1);
      most = std::max(most, ++counts[i][b]);
    }
  }
  cv::rectangle(*mat, cv::Point(left, top), cv::Point(right, bottom), kBlack);
  const double bin = static_cast<double>(right - left) / kBins;
  const double bar = bin / (series.size() + 1);
  for (std::size_t i = 0; i < series.size(); ++i) {
    for (int b = 0; b < kBins; ++b) {
      if (counts[i][b] == 0) continue;
      const int x = static_cast<int>(left + b * bin + (i + 0.5) * bar);
      const int y = bottom - counts[i][b] * (bottom - top - 10) / most;
      cv::rectangle(*mat, cv::Point(x, y),
                    cv::Point(static_cast<int>(x + bar), bottom),
                    Bgr(ObjectColour(static_cast<int>(i))), cv::FILLED);
    }
    const int ly = top + 18 + 18 * static_cast<int>(i);
    cv::rectangle(*mat, cv::Point(left + 10, ly - 10), cv::Point(left + 22, ly),
                  Bgr(ObjectColour(static_cast<int>(i))), cv::FILLED);
    Text(mat, series[i].name, left + 28, ly, 0.42);
  }
  for (int k = 0; k <= 4; ++k) {
    const double v = lo + (1.0 - lo) * k / 4;
    const int x = static_cast<int>(left + (right - left) * k / 4.0);
    cv::line(*mat, cv::Point(x, bottom), cv::Point(x, bottom + 5), kBlack);
    Text(mat, Format(v, "%.3g"), x, bottom + 20, 0.42, true);
  }
  Text(mat, Format(most, "%.0f"), left - 40, top + 15, 0.42);
  Text(mat, "0", left - 20, bottom, 0.42);
  Text(mat, "coverage of the mesh's surface samples (rows per bin)", x0 + w / 2,
       top - 15, 0.45, true);
}

}  // namespace

Image RenderValidationFigure(const std::vector<ValidationSeries>& series,
                             const std::string& title, int panel_width,
                             int panel_height) {
  if (panel_width < 200 || panel_width > 4000 || panel_height < 200 ||
      panel_height > 4000) {
    throw std::invalid_argument(
        "RenderValidationFigure: panel size out of range [200, 4000]");
  }
  if (series.empty()) {
    throw std::invalid_argument("RenderValidationFigure: no series");
  }
  cv::Mat mat(panel_height + 30, 2 * panel_width, CV_8UC3,
              cv::Scalar(255, 255, 255));
  Text(&mat, title, panel_width, 22, 0.55, true);
  cv::Mat body = mat(cv::Rect(0, 30, 2 * panel_width, panel_height));
  BoxPanel(&body, series, 0, panel_width, panel_height);
  HistogramPanel(&body, series, panel_width, panel_width, panel_height);
  return ImageFromBgr(mat);
}

}  // namespace plot
}  // namespace dsavoid
