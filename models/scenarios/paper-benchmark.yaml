# The study's 20 m horizontal benchmark case (Gao et al. 2025; docs/physics.md sec. 1).
name: paper-benchmark
well:
  hole_diameter_m: 0.076
  inclination_deg: 90.0     # 90 = horizontal
  formation: {youngs_modulus_Pa: 52.0e9, poisson_ratio: 0.26, density_kg_m3: 2600}
string:
  length_m: 20.0
  outer_diameter_m: 0.071
  inner_diameter_m: 0.061
  material: {youngs_modulus_Pa: 205.0e9, poisson_ratio: 0.29, density_kg_m3: 7850}
  elements: 200
fluid:
  density_kg_m3: 1000
  rheology: {model: newtonian, kinematic_viscosity_m2_s: 1.0e-6}
  flow_rate_L_min: 50
  particle_spacing_m: 0.0003
  strips: 10
operation:
  rotary_speed_rpm: 600
  feed_force_N: 10000
  pump_pressure_Pa: 0.5e6
contact:
  friction_coefficient: 0.3621
  bit_friction_coefficient: 0.3529
boundary:
  top_lateral: centred      # the study: fixed at the wellhead
  bit_lateral: centred      # the study: radial motion restricted
simulation:
  end_time_s: 3.0
  output_interval_s: 0.01
