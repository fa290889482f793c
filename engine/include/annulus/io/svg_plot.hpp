#pragma once
// A small dependency-free SVG plot writer: axes with ticks, labels, legend, several line and
// scatter series. Generic, for any module's plots:
//   SvgPlot plot("Torque", "time (s)", "torque (N m)");
//   plot.addLine("friction", t, T); plot.addScatter("samples", x, y); plot.save("torque.svg");
#include <cstddef>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

namespace annulus::io {

class SvgPlot {
 public:
  SvgPlot(std::string title, std::string xLabel, std::string yLabel);
  SvgPlot& addLine(std::string name, std::vector<double> xs, std::vector<double> ys);
  SvgPlot& addScatter(std::string name, std::vector<double> xs, std::vector<double> ys);
  // Vertical segments from lo[i] to hi[i] at xs[i] (intervals), one legend entry.
  SvgPlot& addErrorBars(std::string name, std::vector<double> xs, std::vector<double> lo,
                        std::vector<double> hi);
  SvgPlot& setXRange(double lo, double hi);
  SvgPlot& setYRange(double lo, double hi);
  SvgPlot& setEqualAspect(bool on);  // same scale on both axes (orbits)
  SvgPlot& setSize(int width_px, int height_px);
  std::string render() const;
  void save(const std::string& path) const;  // throws std::runtime_error when it cannot write

 private:
  struct Series {
    std::string name;
    std::vector<double> xs, ys;
    bool scatter = false;
    std::vector<double> hi;  // error bars: ys is the lower end
    bool bars = false;
  };
  struct Frame;
  Frame frame() const;
  void writeAxes(std::ostream& o, const Frame& f) const;
  void writeSeries(std::ostream& o, const Frame& f, std::size_t k) const;
  std::string title_, xLabel_, yLabel_;
  std::vector<Series> series_;
  std::optional<std::pair<double, double>> xRange_, yRange_;
  bool equalAspect_ = false;
  int width_ = 800, height_ = 500;
};

}  // namespace annulus::io
