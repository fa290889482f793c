# A slim-hole well ending in the study's section (models/scenarios/paper-benchmark.yaml): 71/61 mm
# pipe, the last 20 m horizontal in a 76 mm open hole. Vertical to 300 m, build at 6 deg/30 m to
# horizontal at 750 m, 4.5 in casing (4.0 in inside) to 750 m, the 76 mm hole from 750 to 770 m.
# Open-hole friction, mud and operating point as the study's (0.3621, water, 10 kN, 600 rpm).
well:
  name: slimhole-horizontal
  survey_md_inc_azi:
    - [0, 0, 0]
    - [300, 0, 0]
    - [750, 90, 0]
    - [770, 90, 0]
  hole_sections:
    - {bottom_md_m: 750, inner_diameter_m: 4.0 in, friction_coefficient: 0.20, cased: true}
    - {bottom_md_m: 770, inner_diameter_m: 0.076, friction_coefficient: 0.3621, cased: false}
  string_components:
    - {name: slim-hole pipe 71/61 mm, length_m: 770, outer_diameter_m: 0.071,
       inner_diameter_m: 0.061, material_density_kg_m3: 7850, youngs_modulus_Pa: 205.0e9}
  mud_density_kg_m3: 1000
operations:
  weight_on_bit_N: 10000
  bit_torque_Nm: 100
  trip_speed_m_s: 0.1
  rotary_speed_rpm: 600
