# The study's drilling-fluid density sweep (docs/physics.md sec. 8; paper Fig. 31-34).
# Schema and outputs: README.md "Sweeps". Run: annulus sweep THIS.yaml --out DIR [--jobs N]
name: density
base: ../paper-benchmark.yaml                     # the scenario it varies, relative to this file
key: density_kg_m3                                # an operating-point key, as `simulate --set`
values: [1000, 1200, 1400]                        # in kg/m3
mode: simulate                                    # simulate (a full run per point) | modal (`annulus modal` per point)
# what the study reports (optional):
study: "friction torque 10.64 -> 8.14 N m from 1000 to 1400 kg/m3, against about 15 N m without fluid"
