// The operations of a torque & drag analysis and the whole-well report.
#include "annulus/well/torque_drag.hpp"

namespace annulus::well {

const char* toString(OperationKind k) {
  switch (k) {
    case OperationKind::PickUp:
      return "pick_up";
    case OperationKind::SlackOff:
      return "slack_off";
    case OperationKind::RotatingOffBottom:
      return "rotating_off_bottom";
    case OperationKind::Drilling:
      return "drilling";
    case OperationKind::Sliding:
      return "sliding";
    case OperationKind::TrippingRotating:
      return "tripping_rotating";
  }
  return "?";
}

const std::vector<OperationKind>& allOperations() {
  static const std::vector<OperationKind> all = {
      OperationKind::PickUp,   OperationKind::SlackOff, OperationKind::RotatingOffBottom,
      OperationKind::Drilling, OperationKind::Sliding,  OperationKind::TrippingRotating};
  return all;
}

Operation operationFor(OperationKind kind, const WellOperations& p) {
  Operation op;
  op.kind = kind;
  if (kind == OperationKind::Drilling || kind == OperationKind::Sliding)
    op.weightOnBit_N = p.weightOnBit_N;
  if (kind == OperationKind::Drilling) op.bitTorque_Nm = p.bitTorque_Nm;
  if (kind == OperationKind::TrippingRotating) {
    op.tripSpeed_m_s = p.tripSpeed_m_s;
    op.rotarySpeed_rpm = p.rotarySpeed_rpm;
  }
  return op;
}

TorqueDragReport analyse(const Well& w, const TorqueDragOptions& o) {
  const Trajectory path(w.survey);
  const StringGrid g = buildGrid(w, path, w.bitDepth_m, o);
  TorqueDragReport rep;
  rep.bitDepth_m = w.bitDepth_m;
  const bool combined = w.operations.tripSpeed_m_s != 0.0 && w.operations.rotarySpeed_rpm > 0.0;
  for (OperationKind k : allOperations()) {
    if (k == OperationKind::TrippingRotating && !combined) continue;
    rep.operations.push_back(solve(g, operationFor(k, w.operations)));
  }
  return rep;
}

}  // namespace annulus::well
