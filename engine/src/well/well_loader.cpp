// Well file loader and validation (docs/interfaces.md "Well file"; docs/torque-drag.md).
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "annulus/core/constants.hpp"
#include "annulus/well/well.hpp"
#include "core/yaml_reader.hpp"

namespace annulus::well {
namespace {

using yamlio::MapReader;
constexpr double kDegToRad = kPi / 180.0;
// Two MDs closer than this are the same point (hole-section joints, string length vs bit depth).
constexpr double kMdTolerance_m = 1e-3;

std::string indexed(const std::string& path, std::size_t i) {
  return path + "[" + std::to_string(i) + "]";
}

// Each entry of a list of mappings, read by read(MapReader&, index); an entry that is not a
// mapping is a problem named by its index.
template <class Read>
void forEachMapping(const YAML::Node& list, const std::string& path, Well& w, ProblemList& pr,
                    Read&& read) {
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string p = indexed(path, i);
    if (!list[i].IsMap()) {
      pr.add(p, "expected a mapping of keys, got " + yamlio::describeNode(list[i]));
      continue;
    }
    MapReader r(list[i], p, pr, w.appliedDefaults);
    read(r, i);
  }
}

void readSurvey(const YAML::Node& list, const std::string& path, Well& w, ProblemList& pr) {
  using Q = units::Quantity;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string p = indexed(path, i);
    const YAML::Node row = list[i];
    if (!row.IsSequence() || row.size() != 3) {
      pr.add(p, "expected [MD m, inclination deg, azimuth deg], got " + yamlio::describeNode(row));
      continue;
    }
    const auto md = yamlio::scalarInUnit(row[0], p + ".md_m", yamlio::KeyUnit{Q::Length, "m"}, pr);
    const auto inc = yamlio::scalarInUnit(row[1], p + ".inclination_deg",
                                          yamlio::KeyUnit{Q::PlaneAngle, "deg"}, pr);
    const auto azi =
        yamlio::scalarInUnit(row[2], p + ".azimuth_deg", yamlio::KeyUnit{Q::PlaneAngle, "deg"}, pr);
    if (!md || !inc || !azi) continue;
    bool ok = pr.requireRange(p + ".md_m", *md, 0.0, 20000.0, "m");
    ok = pr.requireRange(p + ".inclination_deg", *inc, 0.0, 180.0, "deg") && ok;
    ok = pr.requireRange(p + ".azimuth_deg", *azi, 0.0, 360.0, "deg") && ok;
    if (!ok) continue;
    if (!w.survey.empty() && !(*md > w.survey.back().md_m))
      pr.add(p + ".md_m", "MD " + formatNumber(*md) + " m is not greater than the previous " +
                              "station's " + formatNumber(w.survey.back().md_m) +
                              " m; survey MD must increase");
    w.survey.push_back({*md, *inc * kDegToRad, *azi * kDegToRad});
  }
  if (list.size() < 2) pr.add(path, "a survey needs at least 2 stations");
  if (!w.survey.empty() && w.survey.front().md_m > 0.0) {
    // Tie-in at the surface: vertical above the first station.
    w.survey.insert(w.survey.begin(), SurveyStation{0.0, 0.0, 0.0});
    w.appliedDefaults.push_back(path + ": vertical tie-in station added at MD 0");
  }
}

void readHoleSections(const YAML::Node& list, const std::string& path, Well& w, ProblemList& pr) {
  double previousBottom_m = 0.0;
  forEachMapping(list, path, w, pr, [&](MapReader& r, std::size_t) {
    HoleSection h;
    h.topMd_m = r.number("top_md_m", 0.0, 20000.0, "m", previousBottom_m);
    h.bottomMd_m = r.number("bottom_md_m", 0.0, 20000.0, "m", std::nullopt, true);
    h.innerDiameter_m = r.number("inner_diameter_m", 0.0, 2.0, "m", std::nullopt, true);
    h.frictionCoefficient = r.number("friction_coefficient", 0.0, 2.0, "", std::nullopt);
    h.cased = r.boolean("cased", false);
    r.finish();
    if (std::isfinite(h.topMd_m) && std::abs(h.topMd_m - previousBottom_m) > kMdTolerance_m)
      pr.add(r.keyPath("top_md_m"),
             std::string(h.topMd_m > previousBottom_m ? "gap" : "overlap") + ": top " +
                 formatNumber(h.topMd_m) + " m must equal the bottom of the section above, " +
                 formatNumber(previousBottom_m) + " m (sections run contiguously from MD 0)");
    if (std::isfinite(h.bottomMd_m) && !(h.bottomMd_m > previousBottom_m))
      pr.add(r.keyPath("bottom_md_m"), "overlap: bottom " + formatNumber(h.bottomMd_m) +
                                           " m must be below the section above's bottom, " +
                                           formatNumber(previousBottom_m) + " m");
    h.topMd_m = previousBottom_m;
    if (std::isfinite(h.bottomMd_m)) previousBottom_m = std::max(previousBottom_m, h.bottomMd_m);
    w.holeSections.push_back(h);
  });
}

void readComponents(const YAML::Node& list, const std::string& path, Well& w, ProblemList& pr) {
  forEachMapping(list, path, w, pr, [&](MapReader& r, std::size_t i) {
    StringComponent c;
    c.name = r.text("name", "component " + std::to_string(i));
    c.length_m = r.number("length_m", 0.0, 20000.0, "m", std::nullopt, true);
    c.outerDiameter_m = r.number("outer_diameter_m", 0.0, 2.0, "m", std::nullopt, true);
    c.innerDiameter_m = r.number("inner_diameter_m", 0.0, 2.0, "m", 0.0);
    c.materialDensity_kg_m3 = r.number("material_density_kg_m3", 1000.0, 30000.0, "kg/m3", 7850.0);
    c.youngsModulus_Pa = r.number("youngs_modulus_Pa", 1e9, 1e13, "Pa", 2.07e11);
    if (r.present("linear_mass_kg_m"))
      c.linearMass_kg_m = r.number("linear_mass_kg_m", 0.0, 10000.0, "kg/m", std::nullopt, true);
    if (r.present("torque_radius_m"))
      c.torqueRadius_m = r.number("torque_radius_m", 0.0, 1.0, "m", std::nullopt, true);
    r.finish();
    if (std::isfinite(c.innerDiameter_m) && std::isfinite(c.outerDiameter_m) &&
        !(c.innerDiameter_m < c.outerDiameter_m))
      pr.add(r.keyPath("inner_diameter_m"), "value " + formatNumber(c.innerDiameter_m) +
                                                " must be smaller than outer_diameter_m = " +
                                                formatNumber(c.outerDiameter_m) + " m");
    w.stringComponents.push_back(c);
  });
}

void crossChecks(Well& w, bool bitDepthGiven, ProblemList& pr) {
  const double hole_m = w.holeBottom_m();
  const double surveyEnd_m = w.survey.back().md_m;
  if (hole_m > surveyEnd_m + kMdTolerance_m)
    pr.add("well.hole_sections[" + std::to_string(w.holeSections.size() - 1) + "].bottom_md_m",
           "hole bottom " + formatNumber(hole_m) + " m is below the last survey station, " +
               formatNumber(surveyEnd_m) + " m; allowed up to the survey's end");
  const double length_m = w.stringLength_m();
  if (length_m > hole_m + kMdTolerance_m)
    pr.add("well.string_components", "string longer than the hole: components add up to " +
                                         formatNumber(length_m) + " m, the hole ends at " +
                                         formatNumber(hole_m) + " m");
  if (!bitDepthGiven) w.bitDepth_m = length_m;
  if (bitDepthGiven && std::abs(w.bitDepth_m - length_m) > kMdTolerance_m)
    pr.add("well.bit_depth_m", "value " + formatNumber(w.bitDepth_m) +
                                   " m differs from the string length (components add up to " +
                                   formatNumber(length_m) + " m)");
  if (!pr.empty()) return;
  // Every component must fit the hole it hangs in.
  double bottom_m = w.bitDepth_m;
  for (std::size_t i = 0; i < w.stringComponents.size(); ++i) {
    const StringComponent& c = w.stringComponents[i];
    const double top_m = bottom_m - c.length_m;
    for (const HoleSection& h : w.holeSections) {
      if (h.bottomMd_m <= top_m || h.topMd_m >= bottom_m) continue;
      if (!(c.outerDiameter_m < h.innerDiameter_m))
        pr.add("well.string_components[" + std::to_string(i) + "].outer_diameter_m",
               "value " + formatNumber(c.outerDiameter_m) + " m does not fit the hole section " +
                   "of inner diameter " + formatNumber(h.innerDiameter_m) + " m at MD " +
                   formatNumber(std::max(top_m, h.topMd_m)) + " m");
    }
    bottom_m = top_m;
  }
}

Well parse(const YAML::Node& root, ProblemList& pr) {
  Well w;
  MapReader top(root, "", pr, w.appliedDefaults);
  bool bitDepthGiven = false;
  if (auto wr = top.child("well", true)) {
    w.name = wr->text("name", std::string("unnamed"));
    if (auto s = wr->list("survey_md_inc_azi", true))
      readSurvey(*s, wr->keyPath("survey_md_inc_azi"), w, pr);
    if (auto h = wr->list("hole_sections", true))
      readHoleSections(*h, wr->keyPath("hole_sections"), w, pr);
    if (auto c = wr->list("string_components", true))
      readComponents(*c, wr->keyPath("string_components"), w, pr);
    w.mudDensity_kg_m3 = wr->number("mud_density_kg_m3", 0.0, 3000.0, "kg/m3", 1000.0);
    bitDepthGiven = wr->present("bit_depth_m");
    if (bitDepthGiven) w.bitDepth_m = wr->number("bit_depth_m", 0.0, 20000.0, "m", std::nullopt);
    wr->finish();
  }
  if (auto op = top.child("operations", false)) {
    WellOperations& o = w.operations;
    o.weightOnBit_N = op->number("weight_on_bit_N", 0.0, 5e6, "N", 0.0);
    o.bitTorque_Nm = op->number("bit_torque_Nm", 0.0, 1e6, "N.m", 0.0);
    o.tripSpeed_m_s = op->number("trip_speed_m_s", -10.0, 10.0, "m/s", 0.0);
    o.rotarySpeed_rpm = op->number("rotary_speed_rpm", 0.0, 1000.0, "rpm", 0.0);
    op->finish();
  }
  top.finish();
  if (pr.empty()) crossChecks(w, bitDepthGiven, pr);
  for (const StringComponent& c : w.stringComponents)
    if (pr.empty() && !(c.materialDensity_kg_m3 > w.mudDensity_kg_m3))
      pr.add("well.mud_density_kg_m3", "value " + formatNumber(w.mudDensity_kg_m3) +
                                           " kg/m3 must be below the density of '" + c.name +
                                           "', " + formatNumber(c.materialDensity_kg_m3) +
                                           " kg/m3 (the string would float)");
  return w;
}

}  // namespace

Well loadWellText(const std::string& yamlText, const std::string& sourceName) {
  YAML::Node root;
  try {
    root = YAML::Load(yamlText);
  } catch (const YAML::Exception& e) {
    throw InputError(sourceName, std::string("not valid YAML: ") + e.what());
  }
  if (!root.IsMap()) throw InputError(sourceName, "a well file must be a YAML mapping of blocks");
  ProblemList problems;
  Well w = parse(root, problems);
  problems.throwIfAny();
  return w;
}

Well loadWellFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open well file");
  std::stringstream ss;
  ss << in.rdbuf();
  return loadWellText(ss.str(), path);
}

}  // namespace annulus::well
