# Calibration of the shipped model models/slimhole-76mm/model.json (reproduce with deploy/calibrate-shipped-model.sh).
# Backend "structure": real runs of the drill-string solver, fluid as buoyancy + added mass; see
# models/slimhole-76mm/README.md for what that means for the fluid inputs.
name: slimhole-76mm
version: 1.0.0
description: "Slim-hole 76 mm: 71/61 mm steel string, 20 m horizontal. Runs: drill-string dynamics (recursive implicit, Hertz contact, friction) with the fluid as buoyancy + C_m added mass (structure backend, standard preset: 100 elements, 1.5 s simulated); the two-way MPS backend is too costly for 64+ runs in this build"
scenario: ../scenarios/paper-benchmark.yaml
backend: structure:standard
resolution_preset: standard
design:
  method: maximin_lhs
  initial_runs: 64
  adaptive_runs: 16
  adaptive_batch: 4
  seed: 20250612
  candidates: 4096
inputs:
  rotary_speed_rpm: [100, 800]
  feed_force_N: [0, 15000]
  flow_rate_L_min: [30, 70]
  kinematic_viscosity_m2_s: {range: [1.0e-6, 9.0e-5], spacing: log}
  density_kg_m3: [1000, 1400]
  friction_coefficient: [0.07, 0.5]
  formation_modulus_Pa: [1.0e9, 60.0e9]
  pump_pressure_Pa: [0.5e6, 8.0e6]
surrogate: {kernel: matern52, restarts: 6, max_iterations: 300, cv_folds: 5}
resonance: {bit_blade_count: 5, separation: 0.15, rpm_range: [0, 800], modes: 10}
modal_rom: {elements: 80, basis_modes_per_group: 12}
