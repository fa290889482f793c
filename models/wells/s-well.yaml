# An S-well: vertical to 500 m, build at 2 deg/30 m to 30 deg (950 m), a 30 deg tangent to
# 2000 m, drop at 1.5 deg/30 m back to vertical (2600 m), vertical to 3200 m MD.
# 9 5/8 in casing to 1200 m; 8.5 in open hole below.
well:
  name: s-well
  survey_md_inc_azi:
    - [0, 0, 0]
    - [500, 0, 0]
    - [950, 30, 120]
    - [2000, 30, 120]
    - [2600, 0, 120]
    - [3200, 0, 120]
  hole_sections:
    - {bottom_md_m: 1200, inner_diameter_m: 8.681 in, friction_coefficient: 0.20, cased: true}
    - {bottom_md_m: 3200, inner_diameter_m: 8.5 in, friction_coefficient: 0.30, cased: false}
  string_components:          # from the bit up
    - {name: drill collars 6.5 in, length_m: 180, outer_diameter_m: 6.5 in,
       inner_diameter_m: 2.8125 in, linear_mass_kg_m: 91 lb/ft}
    - {name: heavy-weight drill pipe 5 in, length_m: 280, outer_diameter_m: 5 in,
       inner_diameter_m: 3 in, linear_mass_kg_m: 49.3 lb/ft, torque_radius_m: 3.25 in}
    - {name: drill pipe 5 in 19.5 lb/ft, length_m: 2740, outer_diameter_m: 5 in,
       inner_diameter_m: 4.276 in, linear_mass_kg_m: 22.6 lb/ft, torque_radius_m: 3.3125 in}
  mud_density_kg_m3: 11 ppg
operations:
  weight_on_bit_N: 25 klbf
  bit_torque_Nm: 4 kft.lbf
  trip_speed_m_s: 0.3
  rotary_speed_rpm: 90
