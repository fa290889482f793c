# The study's feed (weight-on-bit) sweep (docs/physics.md sec. 8; paper Fig. 15, 19).
# Schema and outputs: README.md "Sweeps". Run: annulus sweep THIS.yaml --out DIR [--jobs N]
name: feed
base: ../paper-benchmark.yaml                     # the scenario it varies, relative to this file
key: feed_force_N                                 # an operating-point key, as `simulate --set`
values: [0, 5000, 10000, 13000, 15000]            # in N
mode: simulate                                    # simulate (a full run per point) | modal (`annulus modal` per point)
study: "contact force +8.4 % at 15 kN vs 0"   # what the study reports (optional)
