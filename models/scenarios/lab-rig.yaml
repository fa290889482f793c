# The study's 5.65 m laboratory rig: ABS pipe 32/26 mm in a 35 mm acrylic tube (docs/physics.md sec. 1).
# Seal (no-load) torque of the rig: 0.46 N m measured at 256 rpm.
name: lab-rig
well:
  hole_diameter_m: 0.035
  inclination_deg: 90.0
  formation: {youngs_modulus_Pa: 2.6e9, poisson_ratio: 0.35, density_kg_m3: 1180}   # acrylic
string:
  length_m: 5.65
  outer_diameter_m: 0.032
  inner_diameter_m: 0.026
  material: {youngs_modulus_Pa: 2.25e9, poisson_ratio: 0.394, density_kg_m3: 1100}  # ABS
  elements: 60
fluid:
  density_kg_m3: 1000
  rheology: {model: newtonian, kinematic_viscosity_m2_s: 1.0e-6}
  flow_rate_L_min: 50
  particle_spacing_m: 0.0003
  strips: 6
operation:
  rotary_speed_rpm: 256
  feed_force_N: 500
  pump_pressure_Pa: 0.2e6
  seal_torque_Nm: 0.46
contact:
  friction_coefficient: 0.3621
  bit_friction_coefficient: 0.3529
boundary:
  top_lateral: centred
  bit_lateral: centred
simulation:
  end_time_s: 3.0
  output_interval_s: 0.01
