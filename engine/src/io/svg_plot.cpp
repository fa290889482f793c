#include "annulus/io/svg_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace annulus::io {
namespace {

const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd",
                          "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};

std::string escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&':
        o += "&amp;";
        break;
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '"':
        o += "&quot;";
        break;
      default:
        o += c;
    }
  }
  return o;
}

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", v);
  return b;
}

std::string tickLabel(double v, double step) {
  char b[32];
  if (std::abs(v) < 1e-12 * std::max(1.0, step)) v = 0;
  if ((std::abs(v) >= 1e5 || (std::abs(v) < 1e-3 && v != 0)))
    std::snprintf(b, sizeof b, "%.3g", v);
  else {
    const int decimals = std::max(0, static_cast<int>(std::ceil(-std::log10(step) + 1e-9)));
    std::snprintf(b, sizeof b, "%.*f", std::min(decimals, 6), v);
  }
  return b;
}

double niceStep(double span, int targetTicks) {
  const double raw = span / std::max(targetTicks, 1);
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / p;
  return (f < 1.5 ? 1 : f < 3 ? 2 : f < 7 ? 5 : 10) * p;
}

void padRange(double& lo, double& hi) {
  if (!(hi > lo)) {
    const double c = std::isfinite(lo) ? lo : 0.0;
    const double d = std::max(std::abs(c) * 0.05, 1e-9);
    lo = c - d;
    hi = c + d;
  }
}

}  // namespace

SvgPlot::SvgPlot(std::string title, std::string xLabel, std::string yLabel)
    : title_(std::move(title)), xLabel_(std::move(xLabel)), yLabel_(std::move(yLabel)) {}

SvgPlot& SvgPlot::addLine(std::string name, std::vector<double> xs, std::vector<double> ys) {
  series_.push_back({std::move(name), std::move(xs), std::move(ys), false, {}, false});
  return *this;
}
SvgPlot& SvgPlot::addErrorBars(std::string name, std::vector<double> xs, std::vector<double> lo,
                               std::vector<double> hi) {
  series_.push_back({std::move(name), std::move(xs), std::move(lo), false, std::move(hi), true});
  return *this;
}

SvgPlot& SvgPlot::addScatter(std::string name, std::vector<double> xs, std::vector<double> ys) {
  series_.push_back({std::move(name), std::move(xs), std::move(ys), true, {}, false});
  return *this;
}
SvgPlot& SvgPlot::setXRange(double lo, double hi) {
  xRange_ = {lo, hi};
  return *this;
}
SvgPlot& SvgPlot::setYRange(double lo, double hi) {
  yRange_ = {lo, hi};
  return *this;
}
SvgPlot& SvgPlot::setEqualAspect(bool on) {
  equalAspect_ = on;
  return *this;
}
SvgPlot& SvgPlot::setSize(int w, int h) {
  width_ = w;
  height_ = h;
  return *this;
}

// The plot area in pixels and the data range it shows.
struct SvgPlot::Frame {
  double x0, x1, y0, y1;
  double left = 80, right = 170, top = 40, bottom = 60;
  double pw = 0, ph = 0;
  double px(double x) const { return left + (x - x0) / (x1 - x0) * pw; }
  double py(double y) const { return top + ph - (y - y0) / (y1 - y0) * ph; }
};

SvgPlot::Frame SvgPlot::frame() const {
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const Series& s : series_)
    for (std::size_t i = 0; i < std::min(s.xs.size(), s.ys.size()); ++i) {
      if (!std::isfinite(s.xs[i]) || !std::isfinite(s.ys[i])) continue;
      x0 = std::min(x0, s.xs[i]);
      x1 = std::max(x1, s.xs[i]);
      y0 = std::min(y0, s.ys[i]);
      y1 = std::max(y1, s.ys[i]);
    }
  if (xRange_) {
    x0 = xRange_->first;
    x1 = xRange_->second;
  }
  if (yRange_) {
    y0 = yRange_->first;
    y1 = yRange_->second;
  }
  if (!std::isfinite(x0)) {
    x0 = 0;
    x1 = 1;
  }
  if (!std::isfinite(y0)) {
    y0 = 0;
    y1 = 1;
  }
  padRange(x0, x1);
  padRange(y0, y1);
  Frame f{x0, x1, y0, y1};
  f.pw = width_ - f.left - f.right;
  f.ph = height_ - f.top - f.bottom;
  if (equalAspect_) {
    // Same metres per pixel on both axes: widen the tighter range about its centre.
    const double sx = (x1 - x0) / f.pw, sy = (y1 - y0) / f.ph, s = std::max(sx, sy);
    const double cx = 0.5 * (x0 + x1), cy = 0.5 * (y0 + y1);
    f.x0 = cx - 0.5 * s * f.pw;
    f.x1 = cx + 0.5 * s * f.pw;
    f.y0 = cy - 0.5 * s * f.ph;
    f.y1 = cy + 0.5 * s * f.ph;
  }
  return f;
}

void SvgPlot::writeAxes(std::ostream& o, const Frame& f) const {
  const double left = f.left, top = f.top, pw = f.pw, ph = f.ph;
  o << "<text x=\"" << num(left + pw / 2) << "\" y=\"24\" text-anchor=\"middle\" font-size=\"15\">"
    << escape(title_) << "</text>\n";
  // Grid and ticks.
  const double xs = niceStep(f.x1 - f.x0, 8), ys = niceStep(f.y1 - f.y0, 6);
  for (double t = std::ceil(f.x0 / xs) * xs; t <= f.x1 + 1e-9 * xs; t += xs) {
    o << "<line x1=\"" << num(f.px(t)) << "\" y1=\"" << num(top) << "\" x2=\"" << num(f.px(t))
      << "\" y2=\"" << num(top + ph) << "\" stroke=\"#e0e0e0\"/>\n";
    o << "<text x=\"" << num(f.px(t)) << "\" y=\"" << num(top + ph + 16)
      << "\" text-anchor=\"middle\">" << tickLabel(t, xs) << "</text>\n";
  }
  for (double t = std::ceil(f.y0 / ys) * ys; t <= f.y1 + 1e-9 * ys; t += ys) {
    o << "<line x1=\"" << num(left) << "\" y1=\"" << num(f.py(t)) << "\" x2=\"" << num(left + pw)
      << "\" y2=\"" << num(f.py(t)) << "\" stroke=\"#e0e0e0\"/>\n";
    o << "<text x=\"" << num(left - 6) << "\" y=\"" << num(f.py(t) + 4) << "\" text-anchor=\"end\">"
      << tickLabel(t, ys) << "</text>\n";
  }
  o << "<rect x=\"" << num(left) << "\" y=\"" << num(top) << "\" width=\"" << num(pw)
    << "\" height=\"" << num(ph) << "\" fill=\"none\" stroke=\"black\"/>\n";
  o << "<text x=\"" << num(left + pw / 2) << "\" y=\"" << num(height_ - 15.0)
    << "\" text-anchor=\"middle\">" << escape(xLabel_) << "</text>\n";
  o << "<text transform=\"translate(18," << num(top + ph / 2)
    << ") rotate(-90)\" text-anchor=\"middle\">" << escape(yLabel_) << "</text>\n";
  o << "<clipPath id=\"plotArea\"><rect x=\"" << num(left) << "\" y=\"" << num(top) << "\" width=\""
    << num(pw) << "\" height=\"" << num(ph) << "\"/></clipPath>\n";
}

void SvgPlot::writeSeries(std::ostream& o, const Frame& f, std::size_t k) const {
  const Series& s = series_[k];
  const char* colour = kColours[k % 10];
  const std::size_t n = std::min(s.xs.size(), s.ys.size());
  if (s.bars) {
    o << "<g stroke=\"" << colour << "\" stroke-width=\"1\" clip-path=\"url(#plotArea)\">\n";
    for (std::size_t i = 0; i < std::min(n, s.hi.size()); ++i)
      if (std::isfinite(s.xs[i]) && std::isfinite(s.ys[i]) && std::isfinite(s.hi[i]))
        o << "<line x1=\"" << num(f.px(s.xs[i])) << "\" y1=\"" << num(f.py(s.ys[i])) << "\" x2=\""
          << num(f.px(s.xs[i])) << "\" y2=\"" << num(f.py(s.hi[i])) << "\"/>\n";
    o << "</g>\n";
  } else if (s.scatter) {
    o << "<g fill=\"" << colour << "\" clip-path=\"url(#plotArea)\">\n";
    for (std::size_t i = 0; i < n; ++i)
      if (std::isfinite(s.xs[i]) && std::isfinite(s.ys[i]))
        o << "<circle cx=\"" << num(f.px(s.xs[i])) << "\" cy=\"" << num(f.py(s.ys[i]))
          << "\" r=\"2.5\"/>\n";
    o << "</g>\n";
  } else {
    o << "<polyline fill=\"none\" stroke=\"" << colour
      << "\" stroke-width=\"1.5\" clip-path=\"url(#plotArea)\" points=\"";
    for (std::size_t i = 0; i < n; ++i)
      if (std::isfinite(s.xs[i]) && std::isfinite(s.ys[i]))
        o << num(f.px(s.xs[i])) << "," << num(f.py(s.ys[i])) << " ";
    o << "\"/>\n";
  }
  // The legend entry.
  const double ly = f.top + 14 + 18.0 * static_cast<double>(k), lx = f.left + f.pw + 12;
  if (s.scatter)
    o << "<circle cx=\"" << num(lx + 10) << "\" cy=\"" << num(ly - 4) << "\" r=\"3\" fill=\""
      << colour << "\"/>\n";
  else
    o << "<line x1=\"" << num(lx) << "\" y1=\"" << num(ly - 4) << "\" x2=\"" << num(lx + 20)
      << "\" y2=\"" << num(ly - 4) << "\" stroke=\"" << colour << "\" stroke-width=\"2\"/>\n";
  o << "<text x=\"" << num(lx + 26) << "\" y=\"" << num(ly) << "\">" << escape(s.name)
    << "</text>\n";
}

std::string SvgPlot::render() const {
  const Frame f = frame();
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width_ << "\" height=\"" << height_
    << "\" viewBox=\"0 0 " << width_ << " " << height_
    << "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  o << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  writeAxes(o, f);
  for (std::size_t k = 0; k < series_.size(); ++k) writeSeries(o, f, k);
  o << "</svg>\n";
  return o.str();
}

void SvgPlot::save(const std::string& path) const {
  std::ofstream f(path);
  if (!f) throw std::runtime_error("cannot write " + path);
  f << render();
  if (!f) throw std::runtime_error("cannot write " + path);
}

}  // namespace annulus::io
