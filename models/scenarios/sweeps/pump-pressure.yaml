# The study's pump-pressure sweep of the modal analysis (docs/physics.md sec. 8).
# Schema and outputs: README.md "Sweeps". Run: annulus sweep THIS.yaml --out DIR [--jobs N]
name: pump-pressure
base: ../paper-benchmark.yaml                     # the scenario it varies, relative to this file
key: pump_pressure_Pa                             # an operating-point key, as `simulate --set`
values: [0.5e6, 1.0e6, 2.0e6, 4.0e6, 6.0e6, 8.0e6]  # in Pa
mode: modal                                       # simulate (a full run per point) | modal (`annulus modal` per point)
# what the study reports (optional):
study: "mode 2 -46.5 % and modes 9-10 about -0.2 % from 0.5 to 8 MPa; modes 1-8 coupled lateral, mode 9 torsional"
