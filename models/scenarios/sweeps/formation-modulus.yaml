# The study's formation (wellbore wall) Young's modulus sweep, soft to hard (docs/physics.md sec. 1, 8; paper Fig. 36-37).
# Schema and outputs: README.md "Sweeps". Run: annulus sweep THIS.yaml --out DIR [--jobs N]
name: formation-modulus
base: ../paper-benchmark.yaml                     # the scenario it varies, relative to this file
key: formation_modulus_Pa                         # an operating-point key, as `simulate --set`
values: [1.0e9, 10.0e9, 20.0e9, 52.0e9, 60.0e9]   # in Pa (Young's modulus of the wall)
mode: simulate                                    # simulate (a full run per point) | modal (`annulus modal` per point)
# what the study reports (optional):
study: "kinetic energy of the string rises with formation modulus, up to 1384.69 J"
