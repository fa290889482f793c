# Two-level (multi-fidelity) calibration of the shipped model (docs/multi-fidelity.md): the coarse
# level is calibration-two-way.yaml's design and runs unchanged (same scenario hashes, so its 80
# committed runs in two-way-runs/ and the adaptive-round records are reused as they are); the fine
# level repeats a maximin subset of 20 of those 80 points at the calibration_fine preset (the
# calibration preset at 0.3 mm spacing, 8 particles across the 2.5 mm gap), cached in
# two-way-runs-fine/ with the design record design.json. All 20 are committed, so
# `annulus calibrate THIS --out model.json` fits version 3.1.0 in seconds; `--status` lists them.
name: slimhole-76mm
version: 3.1.0
description: "Slim-hole 76 mm: 71/61 mm steel string, 20 m horizontal. Two levels: 80 two-way coupled runs at the calibration preset (40 elements, 1 strip at 0.6 mm, 0.4 s simulated) and 20 of them again at 0.3 mm (calibration_fine); serves the fine level (co-kriging)"
scenario: ../scenarios/paper-benchmark.yaml
levels:
  - {name: coarse, backend: coupled:calibration, preset: calibration}
  - {name: fine, backend: coupled:calibration_fine, preset: calibration_fine, design: nested, runs: 20,
     cache_dir: two-way-runs-fine}
cache_dir: two-way-runs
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
