# The study's kinematic-viscosity sweep (docs/physics.md sec. 8; paper Fig. 26-30).
# Schema and outputs: README.md "Sweeps". Run: annulus sweep THIS.yaml --out DIR [--jobs N]
name: viscosity
base: ../paper-benchmark.yaml                     # the scenario it varies, relative to this file
key: kinematic_viscosity_m2_s                     # an operating-point key, as `simulate --set`
values: [1.0e-6, 1.0e-5, 2.5e-5, 5.0e-5, 9.0e-5]  # in m2/s
mode: simulate                                    # simulate (a full run per point) | modal (`annulus modal` per point)
# what the study reports (optional):
study: "friction torque down by up to 58.31 %; TREE minimum about 262 J near 2.5e-5, rising above; deviation 10.7 deg right at 1e-6, switching near 2.5e-5, 56.99 deg left at 9e-5"
