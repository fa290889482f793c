# A J-well: vertical to 1000 m, build at 3 deg/30 m to 60 deg, a 60 deg tangent to 3000 m MD.
# Casing to 1500 m; 8.5 in open hole below. 5 in drill pipe on heavy-weight and collars.
well:
  name: j-well
  survey_md_inc_azi:
    - [0, 0, 0]
    - [1000, 0, 0]
    - [1600, 60, 45]
    - [3000, 60, 45]
  hole_sections:
    - {bottom_md_m: 1500, inner_diameter_m: 8.681 in, friction_coefficient: 0.20, cased: true}
    - {bottom_md_m: 3000, inner_diameter_m: 8.5 in, friction_coefficient: 0.30, cased: false}
  string_components:          # from the bit up
    - {name: drill collars 6.5 in, length_m: 150, outer_diameter_m: 6.5 in,
       inner_diameter_m: 2.8125 in, linear_mass_kg_m: 91 lb/ft}
    - {name: heavy-weight drill pipe 5 in, length_m: 250, outer_diameter_m: 5 in,
       inner_diameter_m: 3 in, linear_mass_kg_m: 49.3 lb/ft, torque_radius_m: 3.25 in}
    - {name: drill pipe 5 in 19.5 lb/ft, length_m: 2600, outer_diameter_m: 5 in,
       inner_diameter_m: 4.276 in, linear_mass_kg_m: 22.6 lb/ft, torque_radius_m: 3.3125 in}
  mud_density_kg_m3: 10 ppg
  bit_depth_m: 3000
operations:
  weight_on_bit_N: 20 klbf
  bit_torque_Nm: 3 kft.lbf
  trip_speed_m_s: 0.3
  rotary_speed_rpm: 80
