# Calibration of the shipped model on the study's benchmark geometry (docs/physics.md sec. 1), over the
# paper's operating ranges (sec. 1 and 8). Needs the coupled solver as a run backend
# (`backend: coupled`), which the integrator registers in rom::makeRunBackend; until then this
# config is refused with "unknown run backend". Roughly 10 runs per varying input to start
# (docs/design.md), then adaptive points where the GP is least sure.
#   annulus calibrate models/calibration/paper-benchmark.yaml --out models/paper-benchmark.json --jobs N
name: paper-benchmark
version: 1.0.0
description: "Benchmark string (71/61 mm steel in 76 mm hole, 20 m horizontal), coupled structure + MPS runs"
scenario: ../scenarios/paper-benchmark.yaml
backend: coupled
resolution_preset: coupled-default
design:
  method: maximin_lhs
  initial_runs: 70
  adaptive_runs: 20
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
