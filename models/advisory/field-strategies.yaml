# The study's field strategies as data (Gao et al., Appl. Sci. 2025, 15, 6743, sec. 3.3 end,
# restated in docs/physics.md sec. 8). Loaded and validated at start-up by annulus::advisory::RuleSet.
#
# Each rule fires when ALL its conditions hold. A condition reads one variable:
#   operating point: rotary_speed_rpm, feed_force_N, flow_rate_L_min, kinematic_viscosity_m2_s,
#                    density_kg_m3, friction_coefficient, formation_modulus_Pa, pump_pressure_Pa
#   trend (telemetry streams only): pump_pressure_rate_Pa_s
#   prediction: friction_torque_Nm, deviation_angle_deg, resonance_score
# with op one of  <  <=  >  >=  (value: X)  or  inside / outside  (range: [lo, hi]).
# `targets` are setpoint windows the rule asks for; the optimiser honours them as preferences.
schema_version: 1
rules:
  - id: low-order-mode-watch
    title: Watch the low-order lateral modes while pump pressure rises
    severity: warning
    when:
      - {var: pump_pressure_rate_Pa_s, op: ">", value: 1.0e4}
      - {var: pump_pressure_Pa, op: inside, range: [0.5e6, 8.0e6]}
    action: >-
      Monitor the first two lateral modes in real time (downhole vibration, surface torque
      fluctuation) and be ready to change rotary speed if a mode approaches an excitation.
    rationale: >-
      Internal pressure lowers the effective tension and so the low-order natural frequencies:
      in the study, mode 2 fell 46.5% as pump pressure went from 0.5 to 8 MPa, while modes 9-10
      moved ~0.2%. A rpm that was safe at low pressure can become resonant.
    source: "Gao et al. 2025, sec. 3.3, strategy (1); docs/physics.md sec. 8"

  - id: viscosity-window
    title: Keep kinematic viscosity within 1-2.5e-5 m2/s
    severity: advise
    when:
      - {var: kinematic_viscosity_m2_s, op: outside, range: [1.0e-5, 2.5e-5]}
    targets: {kinematic_viscosity_m2_s: [1.0e-5, 2.5e-5]}
    action: Adjust mud viscosity into 1-2.5e-5 m2/s (10-25 cSt).
    rationale: >-
      Friction torque and SFED fall as viscosity rises (up to -58% in the study), but TREE has a
      minimum near 2.5e-5 m2/s and rises above it; the deviation angle switches from right to
      left near the same value.
    source: "Gao et al. 2025, sec. 3.3, strategy (2); docs/physics.md sec. 8"

  - id: flow-rate-window
    title: Raise the flow rate to 55-60 L/min
    severity: advise
    when:
      - {var: flow_rate_L_min, op: outside, range: [55.0, 60.0]}
    targets: {flow_rate_L_min: [55.0, 60.0]}
    action: Set the pump flow rate within 55-60 L/min.
    rationale: >-
      Higher flow reduced friction torque by up to 35.55% and SFED/TREE by ~33-35% at 70 L/min
      in the study; 55-60 L/min balances that gain against pump pressure and ECD.
    source: "Gao et al. 2025, sec. 3.3, strategy (2); docs/physics.md sec. 8"

  - id: low-friction-lower-viscosity
    title: Low wall friction (< 0.15) - lower the viscosity
    severity: advise
    when:
      - {var: friction_coefficient, op: "<", value: 0.15}
    action: Reduce mud kinematic viscosity to limit the leftward deflection of the string.
    rationale: >-
      Below the critical friction coefficient of 0.15 the string deflects left (5.66 deg at
      mu 0.07 in the study); viscosity pushes it further left, so less viscosity centres it.
    source: "Gao et al. 2025, sec. 3.3, strategy (3) and sec. 4; docs/physics.md sec. 8"

  - id: high-friction-drag-reducer
    title: High wall friction (> 0.15) - drag reducer plus moderately higher viscosity
    severity: advise
    when:
      - {var: friction_coefficient, op: ">", value: 0.15}
    targets: {kinematic_viscosity_m2_s: [1.0e-5, 2.5e-5]}
    action: >-
      Inject a drag reducer (lubricant) and raise kinematic viscosity moderately, within
      1-2.5e-5 m2/s, to centre the string.
    rationale: >-
      Above mu = 0.15 the string climbs to the right (20.83 deg at mu 0.5 in the study); the
      fluid film's sideways (journal-bearing) force from higher viscosity pushes it back left,
      and a drag reducer lowers mu itself.
    source: "Gao et al. 2025, sec. 3.3, strategy (3) and sec. 4; docs/physics.md sec. 8"

  - id: hard-formation
    title: Hard formation (E > 20 GPa) - dampers, 60 L/min, stepwise rpm, viscosity <= 2.5e-5
    severity: warning
    when:
      - {var: formation_modulus_Pa, op: ">", value: 20.0e9}
    targets: {flow_rate_L_min: [58.0, 62.0], kinematic_viscosity_m2_s: [1.0e-6, 2.5e-5]}
    action: >-
      Deploy distributed dampers about every 30 m, raise the flow rate modestly to about
      60 L/min, increase rotary speed stepwise, and keep viscosity at or below 2.5e-5 m2/s while
      watching ECD.
    rationale: >-
      Stiff formations raise the contact stiffness and so the impact forces and the string's
      kinetic energy (up to 1384.69 J in the study), amplifying lateral resonance risk.
    source: "Gao et al. 2025, sec. 3.3, strategy (4); docs/physics.md sec. 8"

  - id: high-density-annular-pressure
    title: High mud density - monitor annular pressure
    severity: info
    when:
      - {var: density_kg_m3, op: ">", value: 1200.0}
    action: Intensify annular pressure monitoring; raise density judiciously with lubricant.
    rationale: >-
      Density lowered friction torque (10.64 -> 8.14 N m from 1000 to 1400 kg/m3 in the study)
      but created local high-pressure zones in the narrow right-hand gap, a leakage risk, and
      raises circulating pump pressure.
    source: "Gao et al. 2025, sec. 3.2 (density); docs/physics.md sec. 8"
