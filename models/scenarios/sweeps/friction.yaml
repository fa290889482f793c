# The study's string-wall friction-coefficient sweep (docs/physics.md sec. 8; paper sec. 3.3).
# Schema and outputs: README.md "Sweeps". Run: annulus sweep THIS.yaml --out DIR [--jobs N]
name: friction
base: ../paper-benchmark.yaml                     # the scenario it varies, relative to this file
key: friction_coefficient                         # an operating-point key, as `simulate --set`
values: [0.07, 0.15, 0.3621, 0.5]                 # dimensionless (string-wall Coulomb)
mode: simulate                                    # simulate (a full run per point) | modal (`annulus modal` per point)
# what the study reports (optional):
study: "deviation 5.66 deg left at 0.07, 0.58 deg left at 0.15, 20.83 deg right at 0.5"
