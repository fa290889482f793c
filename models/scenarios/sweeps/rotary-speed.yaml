# The study's rotary-speed sweep (docs/physics.md sec. 8; paper Fig. 14, 18).
# Schema and outputs: README.md "Sweeps". Run: annulus sweep THIS.yaml --out DIR [--jobs N]
name: rotary-speed
base: ../paper-benchmark.yaml                     # the scenario it varies, relative to this file
key: rotary_speed_rpm                             # an operating-point key, as `simulate --set`
values: [0, 200, 400, 600, 800]                   # in rpm
mode: simulate                                    # simulate (a full run per point) | modal (`annulus modal` per point)
study: "contact force +9.65 % at 800 vs 0 rpm"   # what the study reports (optional)
