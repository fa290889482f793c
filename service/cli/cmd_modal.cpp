// `annulus modal SCENARIO.yaml [--json] [--out DIR]`: natural frequencies and mode kinds, dry
// and with fluid (internal fluid, confined-annulus added mass C_m, effective tension from feed
// force and pump pressure, wellbore springs), and a Campbell diagram SVG with --out.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "annulus/geometry/derived.hpp"
#include "annulus/io/svg_plot.hpp"
#include "annulus/run/physics_from_scenario.hpp"
#include "annulus/scenario/scenario.hpp"
#include "annulus/structure/modal.hpp"
#include "cli/command.hpp"

namespace annulus::cli {
namespace {

using namespace annulus::structure;

std::vector<Mode> modesOf(const Scenario& s, bool wet) {
  Scenario c = s;
  if (!wet) c.fluid.reset();
  const DerivedQuantities d = derive(c);
  ModalOptions o;
  o.modes = s.modal.modes;
  o.includeAddedMass = wet;
  o.supportStiffness_N_m2 = s.modal.supportStiffness_N_m2;
  o.supportAngle_deg = s.modal.supportAngle_deg;
  return computeModes(structureModelFromScenario(c, d), o);
}

struct Excitation {
  std::string name;
  double order;  // frequency = order * rpm / 60
};

// One modal analysis: the scenario, its dry and (with fluid) wet modes, and the excitations.
struct ModalAnalysis {
  Scenario s;
  DerivedQuantities d;
  bool wet = false;
  std::vector<Mode> dry, wetModes;
  std::vector<Excitation> excitations;
  double rpm = 0.0;
  const std::vector<Mode>& ref() const { return wet ? wetModes : dry; }
};

ModalAnalysis analyse(Scenario s) {
  ModalAnalysis a;
  a.d = derive(s);
  a.wet = s.fluid.has_value();
  a.dry = modesOf(s, false);
  if (a.wet) a.wetModes = modesOf(s, true);
  a.rpm = s.operation.rotarySpeed_rpm;
  // Excitations (docs/physics.md sec. 7): 1x unbalance, 2x, 3x roller cone, 5x a five-blade PDC
  // bit, backward whirl at omega D_pipe / (D_hole - D_pipe).
  const double whirlOrder =
      s.string.outerDiameter_m / (s.well.holeDiameter_m - s.string.outerDiameter_m);
  a.excitations = {{"1x", 1},
                   {"2x", 2},
                   {"3x (roller cone)", 3},
                   {"5x (5-blade PDC)", 5},
                   {"backward whirl", whirlOrder}};
  a.s = std::move(s);
  return a;
}

// The excitations within 15 % of a frequency.
nlohmann::json risks(const ModalAnalysis& a, double fHz) {
  nlohmann::json r = nlohmann::json::array();
  for (const Excitation& e : a.excitations) {
    const double fe = e.order * a.rpm / 60.0;
    if (fHz > 0 && fe > 0 && std::abs(fe - fHz) < 0.15 * fHz) r.push_back(e.name);
  }
  return r;
}

nlohmann::json modeRows(const ModalAnalysis& a) {
  const std::vector<Mode>& dry = a.dry;
  const std::vector<Mode>& wetModes = a.wetModes;
  nlohmann::json rows = nlohmann::json::array();
  for (std::size_t i = 0; i < std::max(dry.size(), wetModes.size()); ++i) {
    nlohmann::json row = {{"mode", i + 1}};
    if (i < dry.size()) {
      row["dry_Hz"] = dry[i].frequency_Hz;
      row["dry_kind"] = toString(dry[i].kind);
    }
    if (i < wetModes.size()) {
      row["wet_Hz"] = wetModes[i].frequency_Hz;
      row["wet_kind"] = toString(wetModes[i].kind);
      if (i < dry.size() && dry[i].frequency_Hz != 0)
        row["wet_change_percent"] = 100.0 * (wetModes[i].frequency_Hz / dry[i].frequency_Hz - 1.0);
    }
    if (i < a.ref().size())
      row["excitations_within_15_percent"] = risks(a, a.ref()[i].frequency_Hz);
    rows.push_back(row);
  }
  return rows;
}

bool buckled(const ModalAnalysis& a) {
  bool b = false;
  for (const Mode& m : a.ref()) b = b || m.eigenvalue_rad2_s2 < 0;
  return b;
}

nlohmann::json modalJson(const ModalAnalysis& a) {
  const Scenario& s = a.s;
  nlohmann::json j;
  j["scenario"] = s.name;
  j["rotary_speed_rpm"] = a.rpm;
  j["fluid"] = a.wet;
  j["model"] = {
      {"added_mass", "internal fluid rho_f A_i + confined annulus C_m rho_f A_o (lateral)"},
      {"effective_tension_N", pipeSectionFromScenario(s, a.d).axialForce_N},
      {"euler_buckling_load_N", a.d.eulerBucklingLoad_N},
      {"support_stiffness_N_m2", s.modal.supportStiffness_N_m2},
      {"support_angle_deg", s.modal.supportAngle_deg},
      {"gyroscopic", "not included (frequencies independent of rpm in this model)"}};
  j["modes"] = modeRows(a);
  j["buckled"] = buckled(a);
  return j;
}

// campbell.svg and modal.json into dir.
void writeCampbell(const ModalAnalysis& a, const nlohmann::json& j,
                   const std::filesystem::path& dir) {
  const std::vector<Mode>& ref = a.ref();
  std::filesystem::create_directories(dir);
  io::SvgPlot plot("Campbell diagram (" + a.s.name + (a.wet ? ", wet" : ", dry") + ")",
                   "rotary speed (rpm)", "frequency (Hz)");
  const double rpmMax = std::max(1000.0, 1.25 * a.rpm);
  double fMax = 0;
  for (const Mode& m : ref) fMax = std::max(fMax, m.frequency_Hz);
  for (std::size_t i = 0; i < ref.size(); ++i) {
    if (ref[i].frequency_Hz <= 0) continue;
    plot.addLine("mode " + std::to_string(i + 1) + " (" + toString(ref[i].kind) + ")",
                 {0.0, rpmMax}, {ref[i].frequency_Hz, ref[i].frequency_Hz});
  }
  for (const Excitation& e : a.excitations)
    plot.addLine(e.name, {0.0, rpmMax}, {0.0, e.order * rpmMax / 60.0});
  plot.addLine("operating speed", {a.rpm, a.rpm}, {0.0, 1.1 * std::max(fMax, 1.0)});
  plot.setXRange(0, rpmMax).setYRange(0, 1.1 * std::max(fMax, 1.0)).setSize(900, 560);
  plot.save((dir / "campbell.svg").string());
  std::ofstream((dir / "modal.json").string()) << j.dump(2) << "\n";
}

void printTable(const ModalAnalysis& a, const nlohmann::json& j) {
  const Scenario& s = a.s;
  std::printf("modal analysis of '%s' (%d elements, %s), operating speed %.0f rpm\n",
              s.name.c_str(), s.string.elements, a.wet ? "dry and wet" : "dry", a.rpm);
  std::printf(
      "effective tension %.1f N (Euler load %.1f N), wellbore springs %.3g N/m2 over %.0f deg\n",
      pipeSectionFromScenario(s, a.d).axialForce_N, a.d.eulerBucklingLoad_N,
      s.modal.supportStiffness_N_m2, s.modal.supportAngle_deg);
  std::printf("%5s %12s %-10s %12s %-10s %8s  %s\n", "mode", "dry (Hz)", "kind", "wet (Hz)", "kind",
              "change", "excitations within 15%");
  for (const auto& row : j["modes"]) {
    const auto get = [&row](const char* k) {
      return row.contains(k) ? row[k].get<double>() : std::nan("");
    };
    const auto kind = [&row](const char* k) {
      return row.contains(k) ? row[k].get<std::string>() : std::string("-");
    };
    std::string ex;
    if (row.contains("excitations_within_15_percent"))
      for (const auto& e : row["excitations_within_15_percent"])
        ex += (ex.empty() ? "" : ", ") + e.get<std::string>();
    std::printf("%5d %12.4f %-10s %12.4f %-10s %7.2f%%  %s\n", row["mode"].get<int>(),
                get("dry_Hz"), kind("dry_kind").c_str(), get("wet_Hz"), kind("wet_kind").c_str(),
                get("wet_change_percent"), ex.c_str());
  }
  if (j["buckled"].get<bool>())
    std::printf(
        "negative frequencies: negative eigenvalues, the string is buckled (effective compression "
        "above "
        "the critical load of its supports)\n");
}

int run(const Args& args) {
  const std::string path = args.positional(0, "SCENARIO.yaml");
  const ModalAnalysis a = analyse(applyScenarioOverrides(loadScenarioFile(path), args, path));
  const nlohmann::json j = modalJson(a);
  if (auto out = args.value("out")) writeCampbell(a, j, *out);
  if (args.has("json"))
    std::cout << j.dump(2) << "\n";
  else
    printTable(a, j);
  return kExitOk;
}

const Registrar reg(
    {"modal",
     "annulus modal SCENARIO.yaml [--json] [--out DIR] [--set KEY=VALUE ...] [--dry]",
     "Natural frequencies and mode kinds (lateral, torsional, axial), dry and with fluid; "
     "with --out DIR a Campbell diagram (campbell.svg) and modal.json.",
     {"out", "set"},
     {"json", "dry"},
     run});

}  // namespace
}  // namespace annulus::cli
