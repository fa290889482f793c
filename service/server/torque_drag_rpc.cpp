#include "server/torque_drag_rpc.hpp"

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "annulus/advisory/advisor.hpp"
#include "annulus/core/error.hpp"
#include "annulus/rom/model.hpp"
#include "annulus/well/section.hpp"
#include "annulus/well/torque_drag.hpp"
#include "server/validation.hpp"

namespace annulus::server {
namespace {

using namespace annulus::well;

// Profiles keep a station every kProfileStep_m (and the bit), as the CLI's --json does.
constexpr double kProfileStep_m = 10.0;

bool isOperation(const std::string& name) {
  for (OperationKind k : allOperations())
    if (name == toString(k)) return true;
  return false;
}

// `only` empty: every operation.
bool wanted(const std::string& only, OperationKind k) {
  return only.empty() || only == toString(k);
}

InputError inWellYaml(const InputError& e) { return server::inWellYaml(e, "well_yaml"); }

void checkRequest(const v1::TorqueDragRequest& req, ProblemList& problems) {
  if (req.well_yaml().empty()) problems.add("well_yaml", "is required (the well file's YAML)");
  if (req.well_yaml().size() > kMaxWellYaml_bytes)
    problems.add("well_yaml", "is " + std::to_string(req.well_yaml().size()) + " bytes; at most " +
                                  std::to_string(kMaxWellYaml_bytes));
  if (!req.operation().empty() && !isOperation(req.operation())) {
    std::string message = "'";
    message.append(shorten(req.operation(), 64));
    message.append(
        "' is not an operation; one of pick_up, slack_off, rotating_off_bottom, drilling, "
        "sliding, tripping_rotating, or empty for all");
    problems.add("operation", message);
  }
  if (problems.requireFinite("bit_depth_m", req.bit_depth_m()) && req.bit_depth_m() < 0.0)
    problems.add("bit_depth_m", "value " + formatNumber(req.bit_depth_m()) +
                                    " m is out of range; allowed (0, hole bottom], 0 = the "
                                    "well file's bit depth");
}

void toProto(const SectionTorque& s, const WellTorque& t, v1::TorqueDragSection* out) {
  out->set_top_md_m(s.interval.topMd_m);
  out->set_bottom_md_m(s.interval.bottomMd_m);
  out->set_model_name(s.modelName);
  out->set_model_version(s.modelVersion);
  out->mutable_friction_torque_nm()->set_mean(s.frictionTorque_Nm.mean);
  out->mutable_friction_torque_nm()->set_std(s.frictionTorque_Nm.std);
  out->mutable_contact_force_n()->set_mean(s.contactForce_N.mean);
  out->mutable_contact_force_n()->set_std(s.contactForce_N.std);
  out->set_soft_string_torque_nm(t.softStringTorque_Nm);
  out->set_bit_torque_nm(t.bitTorque_Nm);
  out->set_surface_torque_sigma_nm(t.surfaceTorqueSigma_Nm);
}

// False when a figure is not finite (never sent as a number).
bool toProto(const OperationResult& r, bool profiles, v1::TorqueDragOperation* out) {
  out->set_operation(toString(r.kind));
  out->set_hookload_n(r.hookload_N);
  out->set_surface_torque_nm(r.surfaceTorque_Nm);
  bool finite = std::isfinite(r.hookload_N) && std::isfinite(r.surfaceTorque_Nm);
  for (const BuckledInterval& b : r.buckled) {
    v1::TorqueDragBuckledInterval* o = out->add_buckled();
    o->set_top_md_m(b.topMd_m);
    o->set_bottom_md_m(b.bottomMd_m);
    o->set_state(toString(b.worst));
  }
  if (!profiles) return finite;
  double next_m = -1.0;
  for (std::size_t i = 0; i < r.stations.size(); ++i) {
    const StationResult& s = r.stations[i];
    if (s.md_m < next_m && i + 1 < r.stations.size()) continue;
    next_m = s.md_m + kProfileStep_m - 1e-9;
    v1::TorqueDragStation* o = out->add_profile();
    o->set_md_m(s.md_m);
    o->set_tension_n(s.tension_N);
    o->set_torque_nm(s.torque_Nm);
    o->set_side_force_n_per_m(s.sideForce_N_m);
    o->set_buckling(toString(s.buckling));
    finite = finite && std::isfinite(s.tension_N) && std::isfinite(s.torque_Nm) &&
             std::isfinite(s.sideForce_N_m);
  }
  return finite;
}

// Rotating off bottom and drilling take the section's torque from the model where it matches.
std::string applySection(const Well& w, const Advisor& advisor, const std::string& only,
                         TorqueDragReport& rep, std::vector<std::optional<WellTorque>>& sections) {
  std::string note;
  const OperatingPoint conditions = sectionConditions(advisor);
  for (std::size_t i = 0; i < rep.operations.size(); ++i) {
    OperationResult& r = rep.operations[i];
    if (r.kind != OperationKind::RotatingOffBottom && r.kind != OperationKind::Drilling) continue;
    if (!wanted(only, r.kind)) continue;
    WellTorque t = torqueWithSection(w, advisor, r.kind, conditions);
    note = t.section.note;
    r = t.operation;
    if (t.section.fromSurrogate) sections[i] = std::move(t);
  }
  return note;
}

}  // namespace

InputError inWellYaml(const InputError& e, const std::string& field) {
  std::vector<InputProblem> out;
  for (const InputProblem& p : e.problems())
    out.push_back({p.path == field ? p.path : field + "." + p.path, p.message});
  return InputError(out);
}

Well wellFromYaml(const std::string& text, const std::string& field) {
  if (text.size() > kMaxWellYaml_bytes)
    throw InputError(field, "is " + std::to_string(text.size()) + " bytes; at most " +
                                std::to_string(kMaxWellYaml_bytes));
  try {
    return loadWellText(text, field);
  } catch (const InputError& e) {
    throw inWellYaml(e, field);
  }
}

grpc::Status torqueDrag(const v1::TorqueDragRequest& req, const LoadedModel* model,
                        v1::TorqueDragResponse* resp) {
  ProblemList problems;
  checkRequest(req, problems);
  if (!problems.empty()) return invalidArgument(InputError(problems.problems()));
  const std::string& only = req.operation();
  try {
    Well w;
    try {
      w = loadWellText(req.well_yaml(), "well_yaml");
    } catch (const InputError& e) {
      return invalidArgument(inWellYaml(e));
    }
    if (req.bit_depth_m() > 0.0) {
      problems.requireRange("bit_depth_m", req.bit_depth_m(), 0.0, w.holeBottom_m(), "m", true);
      if (!problems.empty()) return invalidArgument(InputError(problems.problems()));
      w.bitDepth_m = req.bit_depth_m();
    }
    TorqueDragReport rep = analyse(w);
    std::vector<std::optional<WellTorque>> sections(rep.operations.size());
    std::string note = "no model is loaded: the whole string is soft-string";
    if (model != nullptr) {
      try {
        note = applySection(w, *model->advisor, only, rep, sections);
      } catch (const InputError& e) {
        return invalidArgument(inWellYaml(e));
      }
    }
    resp->set_well_name(w.name);
    resp->set_bit_depth_m(rep.bitDepth_m);
    resp->set_section_note(note);
    for (const std::string& d : w.appliedDefaults) resp->add_applied_defaults(d);
    bool found = false;
    for (std::size_t i = 0; i < rep.operations.size(); ++i) {
      if (!wanted(only, rep.operations[i].kind)) continue;
      found = true;
      v1::TorqueDragOperation* op = resp->add_operations();
      if (!toProto(rep.operations[i], req.include_profiles(), op))
        return {grpc::StatusCode::INTERNAL, std::string("the torque & drag of ") +
                                                toString(rep.operations[i].kind) +
                                                " is not finite; no answer is sent"};
      if (sections[i]) toProto(sections[i]->section, *sections[i], op->mutable_section());
    }
    if (!found)
      return invalidArgument(
          InputError("operation",
                     "tripping_rotating needs a trip speed and a rotary speed in the well "
                     "file's operations block"));
  } catch (const InputError& e) {
    return invalidArgument(inWellYaml(e));
  } catch (const std::exception& e) {
    return {grpc::StatusCode::INTERNAL, std::string("torque & drag failed: ") + e.what()};
  }
  return grpc::Status::OK;
}

}  // namespace annulus::server
