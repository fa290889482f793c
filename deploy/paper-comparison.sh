#!/usr/bin/env bash
# Our results beside the study's (PHYSICS.md sec. 8), exactly as measured: runs the engine on the
# paper benchmark for each of the study's sweeps and writes models/reports/paper-comparison.md
# (and .json). Never tuned to the paper's numbers.
#   deploy/paper-comparison.sh [BUILD_DIR] [FIDELITY] [FLUID_MODEL]   (build/release standard added-mass)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build/release}
export ANNULUS_BIN=$build/service/annulus ANNULUS_ROOT=$root ANNULUS_FIDELITY=${2:-standard} ANNULUS_FLUID=${3:-added-mass}
[[ -x "$ANNULUS_BIN" ]] || { echo "paper-comparison.sh: $ANNULUS_BIN not built (cmake --build --preset release)" >&2; exit 2; }
exec /usr/bin/python3 - <<'EOF'
import json, os, subprocess, tempfile, time
bin_, root = os.environ["ANNULUS_BIN"], os.environ["ANNULUS_ROOT"]
fid, fluid = os.environ["ANNULUS_FIDELITY"], os.environ["ANNULUS_FLUID"]
scenario = f"{root}/models/scenarios/paper-benchmark.yaml"
work = tempfile.mkdtemp(prefix="annulus-paper-")
cache, t0 = {}, time.time()

def run(*sets, dry=False):
    key = (sets, dry)
    if key in cache: return cache[key]
    out = f"{work}/run{len(cache)}"
    cmd = [bin_, "simulate", scenario, "--out", out, "--fidelity", fid, "--fluid-model", fluid]
    for s in sets: cmd += ["--set", s]
    if dry: cmd.append("--dry")
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        cache[key] = {"error": r.stderr.strip().splitlines()[-1] if r.stderr.strip() else f"exit {r.returncode}"}
    else:
        cache[key] = json.load(open(f"{out}/summary.json"))
    print(f"[{time.time()-t0:6.1f} s] {' '.join(sets) or 'benchmark'}{' dry' if dry else ''}", flush=True)
    return cache[key]

def modal(*sets):
    cmd = [bin_, "modal", scenario, "--json"]
    for s in sets: cmd += ["--set", s]
    return json.loads(subprocess.run(cmd, capture_output=True, text=True, check=True).stdout)

def mean(j, k): return j[k]["mean"] if "error" not in j else float("nan")
def val(j, k): return j[k] if "error" not in j else float("nan")
def pct(a, b): return 100.0 * (b - a) / a if a else float("nan")
rows = []
def row(what, ours, paper, note=""):
    rows.append({"quantity": what, "ours": ours, "paper": paper, "note": note})

# Natural frequencies.
base, p8 = modal(), modal("pump_pressure_Pa=8e6")
m = base["modes"]
drops = [abs(x["wet_change_percent"]) for x in m[:8] if x["dry_Hz"] > 0 and x["wet_Hz"] > 0]
row("natural frequencies, drop with fluid (modes 1-8 with a positive dry frequency)",
    f"{min(drops):.1f} .. {max(drops):.1f} %" if drops else "all lateral modes buckled at 10 kN feed", "20-25 %")
def f(modes, i): return modes["modes"][i]["wet_Hz"]
row("mode 2, pump pressure 0.5 -> 8 MPa", f"{pct(f(base,1), f(p8,1)):+.2f} %", "-46.5 %")
row("modes 9-10, pump pressure 0.5 -> 8 MPa", f"{pct(f(base,8), f(p8,8)):+.2f} % / {pct(f(base,9), f(p8,9)):+.2f} %", "about -0.2 %")
row("mode kinds 1-10", ", ".join(x["wet_kind"][0] for x in m[:10]) + " (l lateral, t torsional, a axial)",
    "1-8 coupled lateral, 9 torsional")

# Contact force.
c0, c800 = run("rotary_speed_rpm=0"), run("rotary_speed_rpm=800")
row("contact force, 800 rpm vs 0 rpm", f"{pct(mean(c0,'contact_force_N'), mean(c800,'contact_force_N')):+.2f} %", "+9.65 %")
f0, f15 = run("feed_force_N=0"), run("feed_force_N=15000")
row("contact force, 15 kN feed vs 0", f"{pct(mean(f0,'contact_force_N'), mean(f15,'contact_force_N')):+.2f} %", "+8.4 %")

# Friction torque.
bench, dry = run(), run(dry=True)
q30, q70 = run("flow_rate_L_min=30"), run("flow_rate_L_min=70")
row("friction torque, flow 30 -> 70 L/min", f"{pct(mean(q30,'friction_torque_Nm'), mean(q70,'friction_torque_Nm')):+.2f} %", "up to -35.55 %")
v1, v9 = run("kinematic_viscosity_m2_s=1e-6"), run("kinematic_viscosity_m2_s=9e-5")
row("friction torque, viscosity 1e-6 -> 9e-5 m2/s", f"{pct(mean(v1,'friction_torque_Nm'), mean(v9,'friction_torque_Nm')):+.2f} %", "up to -58.31 %")
d1, d14 = run("density_kg_m3=1000"), run("density_kg_m3=1400")
row("friction torque, density 1000 -> 1400 kg/m3", f"{mean(d1,'friction_torque_Nm'):.2f} -> {mean(d14,'friction_torque_Nm'):.2f} N m", "10.64 -> 8.14 N m")
row("friction torque without fluid", f"{mean(dry,'friction_torque_Nm'):.2f} N m", "about 15 N m")

# SFED / TREE.
row("SFED / TREE without fluid", f"{val(dry,'sfed_J_per_m'):.3f} J/m / {val(dry,'tree_J'):.2f} J", "46.965 J/m / 514.64 J",
    "our averaging window is the preset's, not the paper's")
for q, j, paper in [(30, q30, "-16.43 % / -21.56 %"), (70, q70, "-32.79 % / -34.6 %"), (50, bench, "-24.28 % / -27.41 % (benchmark)")]:
    row(f"SFED / TREE at {q} L/min vs without fluid",
        f"{pct(val(dry,'sfed_J_per_m'), val(j,'sfed_J_per_m')):+.2f} % / {pct(val(dry,'tree_J'), val(j,'tree_J')):+.2f} %", paper)
nus = [1e-6, 1e-5, 2.5e-5, 5e-5, 9e-5]
trees = [(nu, val(run(f"kinematic_viscosity_m2_s={nu:g}"), "tree_J")) for nu in nus]
best = min(trees, key=lambda t: t[1])
row("TREE over viscosity 1e-6 .. 9e-5", ", ".join(f"{nu:g}: {t:.1f} J" for nu, t in trees) + f" (minimum at {best[0]:g})",
    "minimum ~262 J near 2.5e-5, rising above")

# Deviation angle (positive = to the right looking downhole).
def dev(j): return mean(j, "deviation_angle_deg")
def side(a): return f"{abs(a):.2f} deg {'right' if a > 0 else 'left'}"
row("deviation, viscosity 1e-6 / 2.5e-5 / 9e-5", " / ".join(side(dev(run(f"kinematic_viscosity_m2_s={nu:g}"))) for nu in [1e-6, 2.5e-5, 9e-5]),
    "10.7 deg right / switch / 56.99 deg left")
row("deviation, friction 0.07 / 0.15 / 0.5", " / ".join(side(dev(run(f"friction_coefficient={mu}"))) for mu in [0.07, 0.15, 0.5]),
    "5.66 left / 0.58 left / 20.83 right")

# Kinetic energy.
ke = [(E, run(f"formation_modulus_Pa={E:g}")) for E in [1e9, 10e9, 52e9]]
row("kinetic energy (max in window) over formation modulus 1 / 10 / 52 GPa",
    " / ".join(f"{(j['kinetic_energy_J']['max'] if 'error' not in j else float('nan')):.2f} J" for _, j in ke), "rising, up to 1384.69 J")

errors = {" ".join(k[0]) + (" dry" if k[1] else ""): v["error"] for k, v in cache.items() if "error" in v}
solver = bench.get("solver", {}) if "error" not in bench else {}
md = [f"# Our results beside the study's (PHYSICS.md sec. 8)",
      "",
      f"Generated by `deploy/paper-comparison.sh` on the benchmark `models/scenarios/paper-benchmark.yaml`, "
      f"fidelity preset `{fid}`, fluid model `{fluid}` ({solver.get('fluid_model', '?')}), engine "
      f"{solver.get('version', '?')} ({solver.get('git_commit', '?')}); {len(cache)} runs in {time.time()-t0:.0f} s. "
      "Numbers exactly as computed; nothing is tuned to the paper.",
      "",
      "| quantity | ours | paper | note |", "|---|---|---|---|"]
md += [f"| {r['quantity']} | {r['ours']} | {r['paper']} | {r['note']} |" for r in rows]
md += ["", "## Why they differ (physics, not tuning)", "",
       "- With `added-mass` the fluid enters as buoyancy and potential-flow added mass (C_m) only: no film "
       "pressure, no viscous torque, no axial-flow drag. Flow rate and viscosity therefore cannot change "
       "friction torque, SFED, TREE or deviation in these runs (the 0 % rows), while the study's two-way "
       "model gets its -35 % / -58 % from the hydrodynamic film lifting and shearing the string. Density "
       "acts through buoyancy (lower normal force, lower torque) as in the study.",
       "- The two-way MPS solver (`--fluid-model two-way`, `deploy/paper-comparison.sh build/release "
       "calibration two-way`) is the model that can show those effects; on this horizontal case it does not "
       "yet run through (issue 'Coupled solver' note: at the calibration preset the run stops near "
       "t = 0.087 s with a structure Newton failure: the pipe lies on the wall while its strips are held "
       "two particle spacings off it (eccentricity 0.52), the contact force chatters and the pipe lifts off; "
       "a 4 m horizontal string that does not touch the wall runs through).",
       "- Natural frequencies: our wet model adds the internal fluid and the confined-annulus potential-flow "
       "added mass C_m rho_f A_o with C_m = (R0^2 + R2^2) / (R0^2 - R2^2) = 14.7 for the 2.5 mm gap (PHYSICS.md "
       "sec. 2): 58 kg/m against 11 kg/m of pipe and internal fluid, so sqrt(11/69) ~ 0.4, a drop of ~60 % and "
       "more for modes near buckling. The study's 20-25 % implies a much smaller added mass (an unconfined "
       "C_m ~ 1 gives ~20 %). The 20 m string under 10 kN feed is also close to its Euler load in our beam "
       "model, so the lowest lateral frequencies are small or buckled (negative) and percentage changes of "
       "them (pump pressure, which enters as effective tension only) are large and not meaningful.",
       "- TREE: ours integrates the drive torque (wall friction plus the bit torque of mu_bit = 0.3529 at "
       "10 kN, about 90 N m) over the preset's averaging window; the study's 514.64 J matches a friction-only "
       "torque of ~10-15 N m over about a second, so only the SFED row (wall friction only) is like for like.",
       "- Contact force and deviation follow the soft-string mechanics (Hertz contact, regularised Coulomb "
       "friction; the string climbs to about atan(mu)); the study's left/right switch with viscosity is a "
       "fluid-film effect absent here.",
       ]
if errors:
    md += ["", "## Runs that failed (as reported by the engine)", ""] + [f"- `{k}`: {v}" for k, v in errors.items()]
os.makedirs(f"{root}/models/reports", exist_ok=True)
open(f"{root}/models/reports/paper-comparison.md", "w").write("\n".join(md) + "\n")
json.dump({"fidelity": fid, "fluid_model": fluid, "rows": rows, "errors": errors},
          open(f"{root}/models/reports/paper-comparison.json", "w"), indent=2)
print(f"wrote {root}/models/reports/paper-comparison.md ({len(cache)} runs, {time.time()-t0:.0f} s)")
EOF
