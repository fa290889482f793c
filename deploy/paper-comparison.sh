#!/usr/bin/env bash
# Our results beside the study's (docs/physics.md sec. 8), exactly as measured: runs the engine on the
# paper benchmark for each of the study's sweeps, keeps each fluid model's results at each preset in
# models/reports/paper-comparison-<FLUID_MODEL>-<FIDELITY>.json, and writes
# models/reports/paper-comparison.md with one column per such run so far. Never tuned to the
# paper's numbers.
#   deploy/paper-comparison.sh [BUILD_DIR] [FIDELITY] [FLUID_MODEL] [JOBS] [SECTIONS] [REPEATS]
#   defaults: build/release, standard, added-mass, 2, all, 1
#   REPEATS (1-5): each point is run that many times, the k-th with the k-th variant below the
#   solver tolerances (none; coupling tolerance 9e-4; 1.1e-3; coupling step 1.4e-4 s; 1.6e-4 s).
#   Runs that differ only there are equally valid; a window mean of a chaotic contact scatters
#   between them (~6 % on friction torque at the calibration preset), so with REPEATS > 1 every
#   figure is the mean over the repeats +- its standard error, and a difference between two
#   points carries both errors.
#   SECTIONS: comma list of modal, contact, torque (friction torque, SFED and TREE against flow
#   rate, viscosity end points and density), viscosity (TREE and deviation over five viscosities),
#   deviation (over friction), kinetic (over formation modulus). A two-way run of the study's
#   film-dependent figures:  deploy/paper-comparison.sh build/release calibration two-way 2 torque
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build/release}
export ANNULUS_BIN=$build/service/annulus ANNULUS_ROOT=$root ANNULUS_FIDELITY=${2:-standard} ANNULUS_FLUID=${3:-added-mass}
export ANNULUS_JOBS=${4:-2} ANNULUS_SECTIONS=${5:-all} ANNULUS_REPEATS=${6:-1}
[[ -x "$ANNULUS_BIN" ]] || { echo "paper-comparison.sh: $ANNULUS_BIN not built (cmake --build --preset release)" >&2; exit 2; }
[[ "$ANNULUS_JOBS" =~ ^[1-9][0-9]*$ ]] || { echo "paper-comparison.sh: JOBS must be a positive integer, got '$ANNULUS_JOBS'" >&2; exit 2; }
[[ "$ANNULUS_REPEATS" =~ ^[1-5]$ ]] || { echo "paper-comparison.sh: REPEATS must be 1 to 5, got '$ANNULUS_REPEATS'" >&2; exit 2; }
exec /usr/bin/python3 - <<'PYEOF'
import concurrent.futures, json, os, subprocess, tempfile, time
bin_, root = os.environ["ANNULUS_BIN"], os.environ["ANNULUS_ROOT"]
fid, fluid = os.environ["ANNULUS_FIDELITY"], os.environ["ANNULUS_FLUID"]
jobs, repeats = int(os.environ["ANNULUS_JOBS"]), int(os.environ["ANNULUS_REPEATS"])
# The repeats' variants: settings below the solver tolerances (the first is the plain run).
variants = [[], ["--coupling-tolerance", "9e-4"], ["--coupling-tolerance", "1.1e-3"],
            ["--coupling-step", "1.4e-4"], ["--coupling-step", "1.6e-4"]]
known = ["modal", "contact", "torque", "viscosity", "deviation", "kinetic"]
report_only = os.environ["ANNULUS_SECTIONS"] == "report"
sections = known if os.environ["ANNULUS_SECTIONS"] == "all" else [] if report_only else os.environ["ANNULUS_SECTIONS"].split(",")
for s in sections:
    if s not in known: raise SystemExit(f"paper-comparison.sh: unknown section '{s}'; known: {', '.join(known)}")
scenario = f"{root}/models/scenarios/paper-benchmark.yaml"
work = tempfile.mkdtemp(prefix="annulus-paper-")
# The benchmark's own values: a --set equal to one of them is the benchmark run itself.
base = {"rotary_speed_rpm": 600, "feed_force_N": 10000, "flow_rate_L_min": 50, "kinematic_viscosity_m2_s": 1e-6,
        "density_kg_m3": 1000, "friction_coefficient": 0.3621, "formation_modulus_Pa": 52e9}
def canon(sets):
    keep = []
    for s in sets:
        k, v = s.split("=")
        if k in base and abs(float(v) - base[k]) <= 1e-12 * abs(base[k]): continue
        keep.append(f"{k}={float(v):.12g}")  # one spelling per value: 9e-5 and 9e-05 are one run
    return tuple(sorted(keep))

cache, t0, planning = {}, time.time(), True
class Ensemble:
    """The repeats of one point: results[k] is the run with variants[k]."""
    def __init__(self, results): self.results = results
def run(*sets, dry=False):
    keys = [(canon(sets), dry, k) for k in range(repeats)]
    if planning:
        for key in keys: cache.setdefault(key, None)
        return Ensemble([{"error": "planned"}])
    return Ensemble([cache[key] for key in keys])

# Each finished run is kept in a cache keyed by the engine build, fidelity, fluid model and the
# run's settings, so an interrupted sweep resumes where it stopped (ANNULUS_PAPER_CACHE, default
# build/paper-comparison-cache). A run that failed is not kept: the rerun tries it again.
import hashlib
engine_id = subprocess.run([bin_, "--version"], capture_output=True, text=True).stdout.strip()
cache_dir = os.environ.get("ANNULUS_PAPER_CACHE") or f"{root}/build/paper-comparison-cache"
def cache_path(key):
    # The plain run (variant 0) keeps the identity it had before repeats existed.
    ident = json.dumps([engine_id, fid, fluid, list(key[0]), key[1]] + ([variants[key[2]]] if key[2] else []))
    return f"{cache_dir}/{hashlib.sha256(ident.encode()).hexdigest()[:16]}.json"

def execute(key):
    sets, dry, variant = key
    kept = cache_path(key)
    if os.path.exists(kept):
        res = json.load(open(kept))
        res["_cached"] = True
        return res
    out = f"{work}/run-{abs(hash(key))}"
    cmd = [bin_, "simulate", scenario, "--out", out, "--fidelity", fid, "--fluid-model", fluid]
    for s in sets: cmd += ["--set", s]
    if dry: cmd.append("--dry")
    cmd += variants[variant]
    start = time.time()
    env = dict(os.environ, OMP_NUM_THREADS="1")
    r = subprocess.run(cmd, capture_output=True, text=True, env=env)
    wall = time.time() - start
    if r.returncode != 0:
        lines = r.stderr.strip().splitlines()
        res = {"error": lines[-1] if lines else f"exit {r.returncode}"}
    else:
        res = json.load(open(f"{out}/summary.json"))
    res["_wall_s"] = wall
    if "error" not in res:
        os.makedirs(cache_dir, exist_ok=True)
        json.dump(res, open(kept + ".tmp", "w"))
        os.replace(kept + ".tmp", kept)
    return res

def modal(*sets):
    cmd = [bin_, "modal", scenario, "--json"]
    for s in sets: cmd += ["--set", s]
    return json.loads(subprocess.run(cmd, capture_output=True, text=True, check=True).stdout)

import math
class Est:
    """Mean over the repeats that ran and its standard error (nan for a single run)."""
    def __init__(self, values):
        v = [x for x in values if x == x]
        self.n = len(v)
        self.v = sum(v) / self.n if v else float("nan")
        self.se = math.sqrt(sum((x - self.v) ** 2 for x in v) / (self.n - 1) / self.n) if self.n > 1 else float("nan")
    def __format__(self, spec):
        out = format(self.v, spec)
        return out + (f" +- {format(self.se, spec)}" if self.n > 1 else "")
def mean(e, k): return Est([j[k]["mean"] if "error" not in j else float("nan") for j in e.results])
def val(e, k): return Est([j[k] if "error" not in j else float("nan") for j in e.results])
def peak(e, k): return Est([j[k]["max"] if "error" not in j else float("nan") for j in e.results])
class Pct:
    """100 (b - a) / a, its standard error from both (independent) estimates."""
    def __init__(self, a, b):
        a, b = (x if isinstance(x, Est) else Est([x]) for x in (a, b))
        self.v = 100.0 * (b.v - a.v) / a.v if a.v else float("nan")
        n = min(a.n, b.n)
        self.n = n
        self.se = 100.0 * abs(b.v / a.v) * math.hypot(a.se / a.v, b.se / b.v) if n > 1 and a.v and b.v else float("nan")
    def __format__(self, spec):
        out = format(self.v, spec) + " %"
        return out + (f" +- {format(self.se, spec.lstrip('+'))} %" if self.n > 1 else "")
def pct(a, b): return Pct(a, b)

def build_rows():
    rows = []
    def row(what, ours, paper, note=""):
        rows.append({"quantity": what, "ours": ours, "paper": paper, "note": note})
    if "modal" in sections and not planning:
        b, p8 = modal(), modal("pump_pressure_Pa=8e6")
        m = b["modes"]
        drops = [abs(x["wet_change_percent"]) for x in m[:8] if x["dry_Hz"] > 0 and x["wet_Hz"] > 0]
        row("natural frequencies, drop with fluid (modes 1-8 with a positive dry frequency)",
            f"{min(drops):.1f} .. {max(drops):.1f} %" if drops else "all lateral modes buckled at 10 kN feed", "20-25 %")
        def f(modes, i): return modes["modes"][i]["wet_Hz"]
        row("mode 2, pump pressure 0.5 -> 8 MPa", f"{pct(f(b,1), f(p8,1)):+.2f}", "-46.5 %")
        row("modes 9-10, pump pressure 0.5 -> 8 MPa", f"{pct(f(b,8), f(p8,8)):+.2f} / {pct(f(b,9), f(p8,9)):+.2f}", "about -0.2 %")
        row("mode kinds 1-10", ", ".join(x["wet_kind"][0] for x in m[:10]) + " (l lateral, t torsional, a axial)",
            "1-8 coupled lateral, 9 torsional")
    if "contact" in sections:
        c0, c800 = run("rotary_speed_rpm=0"), run("rotary_speed_rpm=800")
        row("contact force, 800 rpm vs 0 rpm", f"{pct(mean(c0,'contact_force_N'), mean(c800,'contact_force_N')):+.2f}", "+9.65 %")
        f0, f15 = run("feed_force_N=0"), run("feed_force_N=15000")
        row("contact force, 15 kN feed vs 0", f"{pct(mean(f0,'contact_force_N'), mean(f15,'contact_force_N')):+.2f}", "+8.4 %")
    if "torque" in sections:
        bench, dry = run(), run(dry=True)
        q30, q70 = run("flow_rate_L_min=30"), run("flow_rate_L_min=70")
        row("friction torque, flow 30 -> 70 L/min", f"{pct(mean(q30,'friction_torque_Nm'), mean(q70,'friction_torque_Nm')):+.2f}", "up to -35.55 %")
        v9 = run("kinematic_viscosity_m2_s=9e-5")
        row("friction torque, viscosity 1e-6 -> 9e-5 m2/s", f"{pct(mean(bench,'friction_torque_Nm'), mean(v9,'friction_torque_Nm')):+.2f}", "up to -58.31 %")
        d14 = run("density_kg_m3=1400")
        row("friction torque, density 1000 -> 1400 kg/m3", f"{mean(bench,'friction_torque_Nm'):.2f} -> {mean(d14,'friction_torque_Nm'):.2f} N m", "10.64 -> 8.14 N m")
        row("friction torque without fluid", f"{mean(dry,'friction_torque_Nm'):.2f} N m", "about 15 N m")
        row("friction torque, benchmark (50 L/min)", f"{mean(bench,'friction_torque_Nm'):.2f} N m", "-")
        row("SFED / TREE without fluid", f"{val(dry,'sfed_J_per_m'):.3f} J/m / {val(dry,'tree_J'):.2f} J", "46.965 J/m / 514.64 J",
            "our averaging window is the preset's, not the paper's")
        for q, j, paper in [(30, q30, "-16.43 % / -21.56 %"), (70, q70, "-32.79 % / -34.6 %"), (50, bench, "-24.28 % / -27.41 % (benchmark)")]:
            row(f"SFED / TREE at {q} L/min vs without fluid",
                f"{pct(val(dry,'sfed_J_per_m'), val(j,'sfed_J_per_m')):+.2f} / {pct(val(dry,'tree_J'), val(j,'tree_J')):+.2f}", paper)
    def dev(j): return mean(j, "deviation_angle_deg")
    def side(a):
        if a.v != a.v: return "failed"
        return f"{abs(a.v):.2f}" + (f" +- {a.se:.2f}" if a.n > 1 else "") + f" deg {'right' if a.v > 0 else 'left'}"
    if "viscosity" in sections:
        nus = [1e-6, 1e-5, 2.5e-5, 5e-5, 9e-5]
        trees = [(nu, val(run(f"kinematic_viscosity_m2_s={nu:g}"), "tree_J")) for nu in nus]
        best = min(trees, key=lambda t: t[1].v if t[1].v == t[1].v else float("inf"))
        row("TREE over viscosity 1e-6 .. 9e-5", ", ".join(f"{nu:g}: {t:.1f} J" for nu, t in trees) + f" (minimum at {best[0]:g})",
            "minimum ~262 J near 2.5e-5, rising above")
        row("deviation, viscosity 1e-6 / 2.5e-5 / 9e-5", " / ".join(side(dev(run(f"kinematic_viscosity_m2_s={nu:g}"))) for nu in [1e-6, 2.5e-5, 9e-5]),
            "10.7 deg right / switch / 56.99 deg left")
    if "deviation" in sections:
        row("deviation, friction 0.07 / 0.15 / 0.5", " / ".join(side(dev(run(f"friction_coefficient={mu}"))) for mu in [0.07, 0.15, 0.5]),
            "5.66 left / 0.58 left / 20.83 right")
    if "kinetic" in sections:
        ke = [(E, run(f"formation_modulus_Pa={E:g}")) for E in [1e9, 10e9, 52e9]]
        row("kinetic energy (max in window) over formation modulus 1 / 10 / 52 GPa",
            " / ".join(f"{peak(j, 'kinetic_energy_J'):.2f} J" for _, j in ke), "rising, up to 1384.69 J")
    return rows

if not report_only:
    build_rows()
    planning = False
    keys = list(cache)
    print(f"paper-comparison: {len(keys)} runs, fidelity {fid}, fluid model {fluid}, {jobs} at a time", flush=True)
    with concurrent.futures.ThreadPoolExecutor(max_workers=jobs) as pool:
        futures = {pool.submit(execute, k): k for k in keys}
        done = 0
        for fu in concurrent.futures.as_completed(futures):
            k = futures[fu]
            cache[k] = fu.result()
            done += 1
            el = time.time() - t0
            eta = el / done * (len(keys) - done)
            name = (" ".join(k[0]) or "benchmark") + (f" [variant {' '.join(variants[k[2]])}]" if k[2] else "")
            status = "FAILED: " + cache[k]["error"] if "error" in cache[k] else "ok"
            print(f"[{el:7.1f} s, {done}/{len(keys)}, ETA {eta:6.0f} s] {name}{' dry' if k[1] else ''}: "
                  f"{cache[k]['_wall_s']:.1f} s{' (cached)' if cache[k].get('_cached') else ''}, {status}", flush=True)
    rows = build_rows()
    errors = {(" ".join(k[0]) + (" dry" if k[1] else "") or "benchmark") + (f" [{' '.join(variants[k[2]])}]" if k[2] else ""): v["error"]
              for k, v in cache.items() if "error" in v}
    bench = cache.get(((), False, 0), {})
    solver = bench.get("solver", {}) if bench and "error" not in bench else {}
    regime = bench.get("regime", {}) if bench and "error" not in bench else {}
    runs = [{"sets": list(k[0]), "dry": k[1], "variant": variants[k[2]], "wall_s": v["_wall_s"], "error": v.get("error"),
             "coupling": v.get("coupling") if "error" not in v else None} for k, v in cache.items()]
    result = {"fidelity": fid, "fluid_model": fluid, "fluid_model_name": solver.get("fluid_model", fluid),
              "engine": f"{solver.get('version', '?')} ({solver.get('git_commit', '?')})", "sections": sections,
              "total_wall_s": time.time() - t0, "jobs": jobs, "repeats": repeats, "variants": variants[:repeats],
              "runs_from_cache": sum(1 for v in cache.values() if v.get("_cached")),
              "sum_run_wall_s": sum(v["_wall_s"] for v in cache.values()), "rows": rows, "errors": errors, "runs": runs,
              "benchmark_regime": regime, "benchmark_solver": solver}
    os.makedirs(f"{root}/models/reports", exist_ok=True)
    json.dump(result, open(f"{root}/models/reports/paper-comparison-{fluid}-{fid}.json", "w"), indent=2)


# The report: one column per fluid model that has been run.
import glob
order = {"added-mass": 0, "two-way": 1}
found = []
for p in glob.glob(f"{root}/models/reports/paper-comparison-*.json"):
    m = json.load(open(p))
    if os.path.basename(p) == f"paper-comparison-{m.get('fluid_model')}-{m.get('fidelity')}.json": found.append(m)
models = sorted(found, key=lambda m: (order.get(m["fluid_model"], 9), m["fluid_model"], m["fidelity"]))
quantities, paper, notes = [], {}, {}
for m in models:
    for r in m["rows"]:
        if r["quantity"] not in paper: quantities.append(r["quantity"])
        paper[r["quantity"]], notes[r["quantity"]] = r["paper"], r["note"] or notes.get(r["quantity"], "")
head = " | ".join(f"ours: {m['fluid_model']}, {m['fidelity']}" for m in models)
md = ["# Our results beside the study's (docs/physics.md sec. 8)", "",
      "Generated by `deploy/paper-comparison.sh` on the benchmark `models/scenarios/paper-benchmark.yaml`. "
      "Numbers exactly as computed; nothing is tuned to the paper. One column per fluid model:", ""]
for m in models:
    nruns = len(m["runs"])
    md.append(f"- `{m['fluid_model']}` ({m['fluid_model_name']}), fidelity preset `{m['fidelity']}`, engine {m['engine']}: "
              f"{nruns} runs, {m['total_wall_s']:.0f} s wall with {m['jobs']} at a time"
              + (f" ({m['runs_from_cache']} runs taken from the run cache of an earlier invocation; the runs' own wall times add up to {m['sum_run_wall_s']:.0f} s)" if m.get("runs_from_cache") else "")
              + f"; sections {', '.join(m['sections'])}."
              + (f" Each point run {m['repeats']} times, with settings below the solver tolerances "
                 f"({'; '.join(' '.join(v) or 'as is' for v in m['variants'])}): figures are the mean over them "
                 f"+- its standard error, differences carry both." if m.get("repeats", 1) > 1 else ""))
    if m["benchmark_regime"]:
        g = m["benchmark_regime"]
        md.append(f"  Benchmark regime: Couette Re {g.get('couette_reynolds', float('nan')):.0f}, Taylor {g.get('taylor_number', float('nan')):.3g}, "
                  f"axial Re {g.get('axial_reynolds', float('nan')):.0f}, Sommerfeld {g.get('sommerfeld_number', float('nan')):.3g}; "
                  + "; ".join(g.get("approximations", [])))
md += ["", f"| quantity | {head} | paper | note |", "|---|" + "---|" * len(models) + "---|---|"]
for q in quantities:
    cells = []
    for m in models:
        hit = [r["ours"] for r in m["rows"] if r["quantity"] == q]
        cells.append(hit[0] if hit else "not run")
    md.append(f"| {q} | {' | '.join(cells)} | {paper[q]} | {notes[q]} |")
notes_path = f"{root}/models/reports/paper-comparison-notes.md"
if os.path.exists(notes_path):
    md += [""] + open(notes_path).read().rstrip().splitlines()
for m in models:
    if m["errors"]:
        md += ["", f"## Runs that failed ({m['fluid_model']}, {m['fidelity']}; as reported by the engine)", ""] + \
              [f"- `{k}`: {v}" for k, v in m["errors"].items()]
open(f"{root}/models/reports/paper-comparison.md", "w").write("\n".join(md) + "\n")
print(f"wrote {root}/models/reports/paper-comparison.md" + ("" if report_only else f" and paper-comparison-{fluid}-{fid}.json ({len(keys)} runs, {time.time()-t0:.0f} s)"))
PYEOF
