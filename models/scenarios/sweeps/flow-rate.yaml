# The study's flow-rate sweep (docs/physics.md sec. 8; paper Fig. 23-25).
# Schema and outputs: README.md "Sweeps". Run: annulus sweep THIS.yaml --out DIR [--jobs N]
name: flow-rate
base: ../paper-benchmark.yaml                     # the scenario it varies, relative to this file
key: flow_rate_L_min                              # an operating-point key, as `simulate --set`
values: [30, 40, 50, 60, 70]                      # in L/min
mode: simulate                                    # simulate (a full run per point) | modal (`annulus modal` per point)
# what the study reports (optional):
study: "friction torque down by up to 35.55 % with flow rate; SFED / TREE against no fluid -16.43 % / -21.56 % at 30 L/min, -24.28 % / -27.41 % at 50 (benchmark), -32.79 % / -34.6 % at 70"
