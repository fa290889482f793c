# The two-way calibration's initial design alone (64 maximin-LHS runs, the same seed, ranges and
# runs as calibration-two-way.yaml, sharing its run cache two-way-runs/): fits the surrogate on
# the 64 runs while the 16 adaptive runs of calibration-two-way.yaml are still to come.
#   annulus calibrate models/slimhole-76mm/calibration-two-way-initial.yaml --out MODEL.json
# runs nothing that calibration-two-way.yaml has already run.
name: slimhole-76mm
version: 2.0.0-initial64
description: "Slim-hole 76 mm: 71/61 mm steel string, 20 m horizontal. Runs: two-way coupled drill string + MPS annulus strip (coupled backend, calibration preset: 40 elements, 1 strip at 0.6 mm, 0.4 s simulated)"
scenario: ../scenarios/paper-benchmark.yaml
backend: coupled:calibration
resolution_preset: calibration
cache_dir: two-way-runs
design:
  method: maximin_lhs
  initial_runs: 64
  adaptive_runs: 0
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
