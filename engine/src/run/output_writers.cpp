#include "run/output_writers.hpp"

#include <algorithm>
#include <cmath>

#include "annulus/io/svg_plot.hpp"
#include "annulus/structure/contact.hpp"

namespace annulus::run {

using namespace annulus::structure;

namespace {
const std::vector<std::string>& timeseriesHeader() {
  static const std::vector<std::string> h{"time_s",
                                          "top_drive_speed_rad_s",
                                          "bit_speed_rad_s",
                                          "drive_torque_Nm",
                                          "friction_torque_Nm",
                                          "bit_torque_Nm",
                                          "fluid_torque_Nm",
                                          "contact_force_N",
                                          "contact_nodes",
                                          "mid_x_m",
                                          "mid_y_m",
                                          "mid_lateral_displacement_m",
                                          "deviation_angle_deg",
                                          "kinetic_energy_J",
                                          "fluid_force_x_N",
                                          "fluid_force_y_N",
                                          "coupling_iterations",
                                          "drive_work_J",
                                          "wall_friction_work_J",
                                          "wall_normal_work_J",
                                          "bit_work_J",
                                          "fluid_work_J"};
  return h;
}
}  // namespace

TimeseriesWriter::TimeseriesWriter(const std::filesystem::path& path, std::uint64_t resumeAt_bytes)
    : path_(path) {
  if (resumeAt_bytes > 0) {
    std::filesystem::resize_file(path, resumeAt_bytes);
    csv_ = std::make_unique<io::CsvWriter>(
        io::CsvWriter::appendTo(path.string(), timeseriesHeader().size()));
  } else {
    csv_ = std::make_unique<io::CsvWriter>(path.string(), timeseriesHeader());
  }
}

void TimeseriesWriter::row(const Sample& x, long long iterationsInInterval, const EnergyAudit& ea) {
  // Works done on the string since the start (energy audit): where the kinetic energy comes from.
  csv_->row({x.t_s,
             x.topSpeed_rad_s,
             x.bitSpeed_rad_s,
             x.driveTorque_Nm,
             x.frictionTorque_Nm,
             x.bitTorque_Nm,
             x.fluidTorque_Nm,
             x.contactForce_N,
             static_cast<double>(x.contactNodes),
             x.midX_m,
             x.midY_m,
             x.lateral_m,
             x.deviation_deg,
             x.kinetic_J,
             x.fluidForce_N.x(),
             x.fluidForce_N.y(),
             static_cast<double>(iterationsInInterval),
             ea.drive_J,
             ea.wallFriction_J,
             ea.wallNormal_J,
             ea.bit_J,
             ea.externalLoads_J});
}

std::uint64_t TimeseriesWriter::flushedBytes() {
  csv_->flush();
  return static_cast<std::uint64_t>(std::filesystem::file_size(path_));
}

std::vector<double> stripProfileSums(const fluid::MpsSolver& strip) {
  constexpr int kBins = kStripProfileBins;
  std::vector<double> sums(3 * kBins, 0.0);
  double* ut = sums.data();
  double* p = ut + kBins;
  double* n = p + kBins;
  const auto& ps = strip.particles();
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (ps.kind[i] != fluid::ParticleKind::Fluid) continue;
    const auto& x = ps.position_m[i];
    const double a = std::atan2(-x.x(), -x.y());  // 0 at the bottom, + to the right (-x)
    const double r = std::hypot(x.x(), x.y());
    if (r <= 0) continue;
    // Tangential velocity, positive in the direction of positive spin (+z rotation).
    const double uT = (-x.y() * ps.velocity_m_s[i].x() + x.x() * ps.velocity_m_s[i].y()) / r;
    int b = static_cast<int>(std::floor((a + kPi) / (2 * kPi) * kBins));
    b = std::clamp(b, 0, kBins - 1);
    ut[b] += uT;
    p[b] += ps.pressure_Pa[i];
    n[b] += 1;
  }
  return sums;
}

namespace {

void writeStripProfile(const std::vector<double>& sums, const std::filesystem::path& dir,
                       const std::string& tag) {
  constexpr int kBins = kStripProfileBins;
  std::vector<double> ang(kBins);
  const double* ut = sums.data();
  const double* p = ut + kBins;
  const double* n = p + kBins;
  std::vector<double> xs, us, pres;
  io::CsvWriter csv((dir / ("strip_profile_" + tag + ".csv")).string(),
                    {"angle_deg", "tangential_velocity_m_s", "pressure_Pa", "particles"});
  for (int b = 0; b < kBins; ++b) {
    ang[b] = (-180.0 + (b + 0.5) * 360.0 / kBins);
    if (n[b] == 0) continue;
    xs.push_back(ang[b]);
    us.push_back(ut[b] / n[b]);
    pres.push_back(p[b] / n[b]);
    csv.row({ang[b], us.back(), pres.back(), n[b]});
  }
  csv.flush();
  io::SvgPlot vel("Annular tangential velocity around the circumference (strip " + tag + ")",
                  "angle from low side, + right looking downhole (deg)", "velocity (m/s)");
  vel.addLine("mean tangential velocity", xs, us);
  vel.save((dir / ("strip_velocity_" + tag + ".svg")).string());
  io::SvgPlot pr("Annular pressure around the circumference (strip " + tag + ")",
                 "angle from low side, + right looking downhole (deg)", "pressure (Pa, zero mean)");
  pr.addLine("mean pressure", xs, pres);
  pr.save((dir / ("strip_pressure_" + tag + ".svg")).string());
}

void writeContactProfile(const FinalFiles& f, const std::filesystem::path& dir) {
  const StructureSolver& solver = f.solver;
  const WindowStatistics& w = f.window;
  io::CsvWriter prof(
      (dir / "contact_profile.csv").string(),
      {"node", "position_m", "mean_contact_force_N", "contact_fraction", "mean_contact_angle_deg"});
  for (int i = 0; i < solver.model().nodes; ++i) {
    const double n = static_cast<double>(std::max<long long>(w.samples, 1));
    const double force = w.profileForce_N.empty() ? 0.0 : w.profileForce_N[i];
    const int count = w.profileCount.empty() ? 0 : w.profileCount[i];
    prof.row({static_cast<double>(i), solver.nodePosition_m(i)(2) - solver.positions()(6 * i + kZ),
              force / n, count / n, count ? w.profileAngle_deg[i] / count : std::nan("")});
  }
}

void writePlots(const FinalFiles& f, const std::filesystem::path& dir) {
  const History& h = f.history;
  io::SvgPlot torque("Torques (" + f.scenario.name + ")", "time (s)", "torque (N m)");
  torque.addLine("drive", h.t_s, h.drive_Nm)
      .addLine("wall friction", h.t_s, h.friction_Nm)
      .addLine("bit", h.t_s, h.bit_Nm);
  if (f.twoWay) torque.addLine("fluid (viscous)", h.t_s, h.fluid_Nm);
  torque.save((dir / "torques.svg").string());
  io::SvgPlot orbit("Centroid orbit at mid-string, looking downhole", "right (mm)", "up (mm)");
  std::vector<double> cx, cy;
  const double clearance_m = f.solver.model().contact.clearance_m;
  for (int i = 0; i <= 120; ++i) {
    const double a = 2 * kPi * i / 120.0;
    cx.push_back(clearance_m * 1e3 * std::cos(a));
    cy.push_back(clearance_m * 1e3 * std::sin(a));
  }
  orbit.addLine("clearance circle", cx, cy)
      .addLine("centre", h.orbitX_mm, h.orbitY_mm)
      .setEqualAspect(true);
  orbit.save((dir / "orbit.svg").string());
  io::SvgPlot contact("Wall contact force (sum over nodes)", "time (s)", "contact force (N)");
  contact.addLine("total normal force", h.t_s, h.contact_N);
  contact.save((dir / "contact_force.svg").string());
  io::SvgPlot devPlot("Deviation angle at mid-string (+ right looking downhole)", "time (s)",
                      "angle (deg)");
  devPlot.addLine("deviation angle", h.t_s, h.deviation_deg);
  devPlot.save((dir / "deviation_angle.svg").string());
}

}  // namespace

void writeFinalFiles(const FinalFiles& f, const std::filesystem::path& dir) {
  writeContactProfile(f, dir);
  writePlots(f, dir);
  if (f.twoWay && f.midStripProfile) writeStripProfile(*f.midStripProfile, dir, "mid");
}

}  // namespace annulus::run
