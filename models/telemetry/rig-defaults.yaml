# annulus telemetry conditioning: the compiled-in defaults (engine/src/telemetry/config.cpp holds
# the same text; a test keeps the two equal). Copy this file, change what your rig needs and pass
# it as `annulus replay --map FILE` or StreamConfig.telemetry_yaml. docs/rig-data.md explains
# every key. Keys carry their unit in the name; ranges give theirs beside the numbers.
null_values: [-999.25, -9999]     # also always null: empty samples, NaN, a curve's nullValue
hold_last_good_s: 30              # a rejected or missing value holds the last good one this long
hold_last_good_frames: 30         # the same limit for frames without time (depth logs)
max_issues_per_advisory: 20       # then a count of the rest
aliases:                          # vendor mnemonic -> canonical (WITS record 01 / WITSML)
  GS_TQA: TQA
  GS_RPM: RPMA
  GS_SWOB: WOBA
  GS_HKLD: HKLA
  GS_TFLO: MFIA
  GS_SPPA: SPPA
  GS_CDIA: MDIA
  GS_BPOS: BPOS
  GS_DBTM: DBTM
  GS_DMEA: DMEA
  GS_ROP: ROPA
ranges:                           # plausible values; below min by <= deadband reads as min
  RPMA: {min: 0, max: 1000, unit: rpm, deadband: 1}
  TQA: {min: 0, max: 150, unit: kN.m, deadband: 0.5}
  WOBA: {min: 0, max: 1000, unit: kN, deadband: 5}
  HKLA: {min: 0, max: 10000, unit: kN, deadband: 5}
  MFIA: {min: 0, max: 10000, unit: L/min, deadband: 20}
  SPPA: {min: 0, max: 70000, unit: kPa, deadband: 200}
  MDIA: {min: 500, max: 2700, unit: kg/m3}
  PV: {min: 0.5, max: 500, unit: cP}
  YP: {min: 0, max: 100, unit: Pa}
  DBTM: {min: 0, max: 15000, unit: m}
  DMEA: {min: 0, max: 15000, unit: m}
  BPOS: {min: -5, max: 60, unit: m}
  ROPA: {min: 0, max: 500, unit: m/h}
rig_state:
  on_bottom_tolerance_m: 0.3      # hole depth - bit depth within this, and WOB above the next
  on_bottom_wob_N: 5000
  rotating_rpm: 5
  circulating_flow_L_min: 20
  tripping_speed_m_s: 0.05        # bit speed along the hole (from DBTM, else block position)
  in_slips_hookload_N: 150000     # the block weight plus a margin
friction:                         # back-calculation only on steady windows while rotating
  window_frames: 10
  max_rpm_variation: 0.05         # (max - min) / mean over the window
  max_torque_variation: 0.10
