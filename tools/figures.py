#!/usr/bin/env python3
"""The documents' measured figures, re-made from the built binary (make figures).

Every figure a document quotes from `phstudio` sits between two marker comments,

    <!-- figures:NAME -->
    ...generated text...
    <!-- /figures:NAME -->

(or on one line, `<!-- figures:NAME -->21<!-- /figures:NAME -->`, for a number inside a sentence).
This script runs `phstudio` and rewrites the text between the markers in docs/*.md; it touches only
the blocks whose markers a document holds, and runs only the generators those blocks need. With
--check it writes nothing and exits 1 (printing a diff) when a document's block differs from what it
would write now, so that a figure cannot be copied by hand or left behind by a change (ctest's
docs_figures_current). The figures are deterministic: no timings.

    python3 tools/figures.py [--phstudio build/phstudio] [--check] [--print NAME] [DOC.md ...]

Standard library only. The blocks and what they hold: BLOCKS below (and --list).
"""
import argparse
import concurrent.futures
import difflib
import glob
import json
import math
import os
import re
import subprocess
import sys
import tempfile
import textwrap

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MARKER = re.compile(r"<!-- figures:([a-z0-9][a-z0-9-]*) -->(.*?)<!-- /figures:\1 -->", re.S)
OPENING = re.compile(r"<!-- /?figures:([^ ]*) -->")


class Failure(Exception):
    pass


class Phstudio:
    """Runs the binary (in the repository root, so that relative preset paths resolve) and caches
    each distinct call: several blocks share runs."""

    def __init__(self, exe):
        self.exe = os.path.abspath(exe)
        if not os.access(self.exe, os.X_OK):
            raise Failure(f"{exe}: no such executable (build it first: make build, or give --phstudio)")
        self.cache = {}

    def run(self, args, stdin=None):
        key = (tuple(args), None if stdin is None else json.dumps(stdin, sort_keys=True))
        if key not in self.cache:
            r = subprocess.run([self.exe] + list(args), input=None if stdin is None else json.dumps(stdin),
                               capture_output=True, text=True, cwd=ROOT)
            if r.returncode != 0:
                raise Failure(f"phstudio {' '.join(args)} exited {r.returncode}: {r.stderr.strip()[:400]}")
            self.cache[key] = json.loads(r.stdout)
        return self.cache[key]


# ---- formatting ------------------------------------------------------------------------------------


def fixed(x, digits):
    """x to `digits` decimals, never "-0"."""
    s = f"{x:.{digits}f}"
    return s[1:] if re.fullmatch(r"-0\.?0*", s) else s


def sig(x, n=3):
    """x to n significant digits, as a plain decimal (no exponent)."""
    if x == 0 or not math.isfinite(x):
        return fixed(x, 0)
    digits = max(0, n - 1 - int(math.floor(math.log10(abs(x)))))
    return fixed(x, digits)


def bar(p):
    """A pressure in bar, as short as it is exact to 3 digits: 3, 2.5, 1.5."""
    return f"{p / 1e5:.3g}"


def span(values, fmt):
    """"a–b" of the formatted extremes, or "a" when they print the same."""
    lo, hi = fmt(min(values)), fmt(max(values))
    return lo if lo == hi else f"{lo}–{hi}"


# ---- mechanics (docs/mechanics.md) -----------------------------------------------------------------


def actuator(name):
    with open(os.path.join(ROOT, "assets", "actuators", name + ".json")) as f:
        return json.load(f)


def actuator_path(name):
    return os.path.join(ROOT, "assets", "actuators", name + ".json")


def total_length(preset):
    return sum(s["length"] for s in preset["segments"])


def forward_curvatures(ph, preset, pressures):
    """eb-forward of the preset with every segment's chambers at the given pressures (no loads):
    each segment's mean body curvature (its norm about d2, d3: 1/m)."""
    j = json.loads(json.dumps(preset))
    for seg, p in zip(j["segments"], pressures):
        if "chambers" in seg:
            seg["pressures"] = list(p)
        else:
            seg["pressure"] = p
    out = ph.run(["eb-forward"], j)
    return [math.hypot(k[1], k[2]) for k in out["segment_curvature"]]


def single_chamber_model(ph, preset):
    """Psi / I and E of the preset's first segment from two forward runs: with one chamber and no load
    kappa = Psi p / ((E + p) I), so p / kappa = (I / Psi)(p + E), a line in p."""
    seg = dict(preset["segments"][0])
    lo, hi = seg["pressure_range"]
    p1, p2 = lo + (hi - lo) / 3, hi
    one = {"segments": [seg]}
    k1, = forward_curvatures(ph, one, [p1])
    k2, = forward_curvatures(ph, one, [p2])
    slope = (p2 / k2 - p1 / k1) / (p2 - p1)
    return 1.0 / slope, (p2 / k2) / slope - p2


def arc_inverse(ph, segment, kappa):
    """eb-inverse of one segment along the IKM curve to an arc's tip pose (its equivalent curvature is
    the arc's, exactly): the output of eb-inverse."""
    L = segment["length"]
    th = kappa * L
    ikm = ph.run(["ikm"], {"base": {"point": [0, 0, 0], "direction": [1, 0, 0]},
                           "tip": {"point": [math.sin(th) / kappa, (1 - math.cos(th)) / kappa, 0],
                                   "direction": [math.cos(th), math.sin(th), 0]},
                           "length": L})
    return ph.run(["eb-inverse"], {"control_points": ikm["control_points"], "segments": [segment]})


def along_ellipse(A, B, L):
    """The contour (A sin phi, B (1 - cos phi)) touching the base with tangent +x: the point and unit
    tangent at arc length L (Simpson and bisection, as tests/test_mechanics_cases.cpp)."""
    def speed(phi):
        return math.hypot(A * math.cos(phi), B * math.sin(phi))

    def arc(phi, n=2000):
        s = sum((1 if k in (0, n) else 4 if k % 2 else 2) * speed(phi * k / n) for k in range(n + 1))
        return s * phi / (3 * n)

    lo, hi = 0.0, 6.28
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if arc(mid) < L else (lo, mid)
    phi = 0.5 * (lo + hi)
    t = (A * math.cos(phi), B * math.sin(phi))
    n = math.hypot(*t)
    return [A * math.sin(phi), B * (1 - math.cos(phi)), 0.0], [t[0] / n, t[1] / n, 0.0]


def bezier(P, t):
    pts = [list(p) for p in P]
    while len(pts) > 1:
        pts = [[(1 - t) * a + t * b for a, b in zip(p, q)] for p, q in zip(pts, pts[1:])]
    return pts[0]


def distance_to_ellipse(p, A, B):
    """Distance from p to the ellipse centred at (0, B): a scan, then golden section around its best."""
    def d(phi):
        return math.hypot(p[0] - A * math.sin(phi), p[1] - B * (1 - math.cos(phi)))
    n = 720
    k = min(range(n), key=lambda i: d(2 * math.pi * i / n))
    a, b = 2 * math.pi * (k - 1) / n, 2 * math.pi * (k + 1) / n
    g = (math.sqrt(5) - 1) / 2
    for _ in range(60):
        x1, x2 = b - g * (b - a), a + g * (b - a)
        a, b = (a, x2) if d(x1) < d(x2) else (x1, b)
    return d(0.5 * (a + b))


CASES = [("ball 90 mm, one input, 87 mm", "agilus_finger_1", 0.045, 0.045),
         ("ball 90 mm, two phalanges, 120 mm", "agilus_finger_2", 0.045, 0.045),
         ("mango (ellipse 70 × 100 mm), one input", "agilus_finger_1", 0.035, 0.05),
         ("mango, two phalanges", "agilus_finger_2", 0.035, 0.05)]


def contour_case(ph, name, A, B):
    preset = actuator(name)
    L = total_length(preset)
    point, direction = along_ellipse(A, B, L)
    ikm = ph.run(["ikm"], {"base": {"point": [0, 0, 0], "direction": [1, 0, 0]},
                           "tip": {"point": point, "direction": direction}, "length": L})
    P = ikm["control_points"]
    if max(abs(p[2]) for p in P) > 1e-12 * L:
        raise Failure(f"{name}: the IKM's interpolant of the contour is not planar")
    inv = ph.run(["eb-inverse"], {"control_points": P, "segments": actuator_path(name)})
    conformity = max(distance_to_ellipse(bezier(P, k / 400), A, B) for k in range(401))
    return L, conformity, inv


def block_mechanics_cases(ph):
    rows = ["| case | desired vs contour (max) | rod vs desired: mean | max | tip |", "|---|---|---|---|---|"]
    relative = {}
    for title, name, A, B in CASES:
        L, conformity, inv = contour_case(ph, name, A, B)
        if not inv["achievable"]:
            raise Failure(f"{title}: eb-inverse says unachievable: {inv['messages']}")
        e = inv["predicted"]
        mean = f"{fixed(1e3 * e['mean_error'], 2)} mm"
        if e["mean_error"] > 0.01 * L:
            mean += f" ({fixed(100 * e['mean_error'] / L, 1)} % L)"
        relative[title] = 100 * e["mean_error"] / L
        rows.append(f"| {title} | {fixed(1e3 * conformity, 2)} mm | {mean} | {fixed(1e3 * e['max_error'], 2)} mm | "
                    f"{fixed(1e3 * e['tip_error'], 2)} mm |")
    one, two = relative[CASES[2][0]], relative[CASES[3][0]]
    return "\n".join(rows) + (f"\n\nOn the mango, two phalanges bring the mean error from {fixed(one, 1)} % to {fixed(two, 1)} % of the "
                              f"finger's length ({fixed(one / two, 1)} times less).")


CBHA_TIP = {"base": {"point": [0, 0, 0], "direction": [1, 0, 0]},
            "tip": {"point": [0.30, 0.09, 0.07], "direction": [0.6, 0.6, 0.5]}, "length": 0.33}
CBHA_CASES = [("no load (the piecewise-constant curvature alone)", {}),
              ("own weight, load ignored", {"gravity": [-9.81, 0, 0]}),
              ("own weight, compensated", {"gravity": [-9.81, 0, 0], "compensate_load": True}),
              ("+ 200 g tip mass, load ignored", {"gravity": [-9.81, 0, 0], "tip_force": [-0.2 * 9.81, 0, 0]}),
              ("+ 200 g tip mass, compensated", {"gravity": [-9.81, 0, 0], "tip_force": [-0.2 * 9.81, 0, 0], "compensate_load": True})]


def cbha_inverse(ph, extra):
    P = ph.run(["ikm"], CBHA_TIP)["control_points"]
    inp = {"control_points": P, "segments": actuator_path("cbha")}
    inp.update(extra)
    inv = ph.run(["eb-inverse"], inp)
    if not inv["achievable"]:
        raise Failure(f"cbha {extra}: eb-inverse says unachievable: {inv['messages']}")
    return inv


def block_mechanics_cbha(ph):
    L = CBHA_TIP["length"]
    rows = ["| case | SME | MTE |", "|---|---|---|"]
    for title, extra in CBHA_CASES:
        e = cbha_inverse(ph, extra)["predicted"]
        rows.append(f"| {title} | {fixed(1e3 * e['mean_error'], 2)} mm ({sig(100 * e['mean_error'] / L, 3)} %) | "
                    f"{fixed(1e3 * e['tip_error'], 2)} mm ({sig(100 * e['tip_error'] / L, 3)} %) |")
    return "\n".join(rows)


def block_cbha_forward_solves(ph):
    """The forward solves of the CBHA's compensation (own weight and 200 g): a number in a sentence."""
    inv = cbha_inverse(ph, CBHA_CASES[4][1])
    if inv.get("load_compensation") != "converged":
        raise Failure(f"cbha + 200 g: the compensation did not converge: {inv['messages']}")
    return str(inv["load_iterations"])


def block_mechanics_derived(ph):
    agilus = actuator("agilus_finger_1")
    a_psi_i, _ = single_chamber_model(ph, agilus)
    a_max = agilus["segments"][0]["pressure_range"][1]
    a_kmax, = forward_curvatures(ph, agilus, [a_max])
    ball = contour_case(ph, "agilus_finger_1", 0.045, 0.045)[2]
    ball_k, ball_p = ball["equivalent_curvature"][0], ball["pressures"][0][0]

    cbha = actuator("cbha")
    c_max = cbha["segments"][0]["pressure_range"][1]
    c_k = forward_curvatures(ph, cbha, [[c_max, 0, 0], [0, 0, 0]])[0]
    c_turn = math.degrees(c_k * cbha["segments"][0]["length"])
    c_mass = cbha["line_density"] * total_length(cbha)

    ds = actuator("dragonskin_index")
    d_psi_i, d_E = single_chamber_model(ph, ds)
    d_max = ds["segments"][0]["pressure_range"][1]
    d_kmax = forward_curvatures(ph, ds, [d_max] * len(ds["segments"]))
    cap = 0.030
    need = 2 / cap  # the curvature of the cap's surface: 1 / its radius
    inv = arc_inverse(ph, ds["segments"][0], need)["segments"][0]
    if inv["reachable"]:
        reach = f"The EB model reaches it at {sig(inv['pressures'][0] / 1e5, 2)} bar."
    elif "required_pressures" in inv:
        reach = (f"The EB model would need {sig(inv['required_pressures'][0] / 1e5, 3)} bar for that, beyond the "
                 f"{bar(d_max)} bar range: at {bar(d_max)} bar it reaches {sig(min(d_kmax), 3)} 1/m "
                 f"({fixed(100 * (1 - min(d_kmax) / need), 0)} % short).")
    else:
        reach = f"No pressure reaches it in the EB model (Ψ/I = {sig(d_psi_i, 3)} 1/m as p grows)."
    return "\n".join([
        f"- **Agilus finger:** I = 6.72e-9 m⁴ and Ψ = 1.28e-6 m³, so Ψ/I = {fixed(a_psi_i, 0)} 1/m. It reaches "
        f"{sig(a_kmax, 3)} 1/m at {bar(a_max)} bar; the 90 mm ball needs {sig(ball_k, 3)} 1/m, at "
        f"{sig(ball_p / 1e5, 2)} bar.",
        f"- **CBHA:** {bar(c_max)} bar in one chamber bends section 1 by {fixed(c_turn, 0)}°. The arm's "
        f"{fixed(1e3 * c_mass, 0)} g ({sig(cbha['line_density'], 3)} kg/m) is carried with a factor of 2 against "
        f"self-weight buckling when it stands upright.",
        f"- **Dragon Skin fingers:** E = {sig(d_E / 1e6, 3)} MPa and Ψ/I = {fixed(d_psi_i, 0)} 1/m. A {fixed(1e3 * cap, 0)} mm "
        f"cap needs {sig(need, 3)} 1/m (its radius, {sig(1e3 * cap / 2, 2)} mm). {reach} Wall ballooning, which the "
        f"EB model ignores (thesis 4.6), bends the real finger further at a given pressure.",
    ])


# ---- the gripper (docs/gripper.md) -----------------------------------------------------------------


def grasp_presets():
    return sorted(glob.glob(os.path.join(ROOT, "assets", "grasps", "*.json")))


# "Without the regulation": the control fields the open-loop run overrides (the block says which).
OPEN_LOOP_CONTROL = {"mode": "thesis", "kp": 0, "ki": 0}
OPEN_LOOP_FROM = 0.5  # s: the force's decay is measured from here (the contact has settled) to the end


def scene_with(path, control, push=True):
    """The scene with `control` merged in (and without its push unless `push`), the gripper's path made
    absolute (the temporary file is elsewhere)."""
    with open(path) as f:
        s = json.load(f)
    if isinstance(s.get("gripper"), str):
        s["gripper"] = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(path)), s["gripper"]))
    s.setdefault("control", {}).update(control)
    if not push:
        s.pop("push", None)
    return s


def open_loop_scene(path):
    """The scene with OPEN_LOOP_CONTROL and without its push: the goal's pressures held while the flesh creeps."""
    return scene_with(path, OPEN_LOOP_CONTROL, push=False)


def grasp_runs(ph):
    """Every preset, each again under the thesis's regulation, and the 45 mm sphere without regulation
    (--samples), in parallel."""
    presets = grasp_presets()
    if not presets:
        raise Failure("no grasp presets in assets/grasps")
    open_loop = os.path.join(ROOT, "assets", "grasps", "cap45_sphere.json")
    names = [os.path.splitext(os.path.basename(p))[0] for p in presets]
    with tempfile.TemporaryDirectory() as tmp:
        scene = os.path.join(tmp, "cap45_sphere_open_loop.json")
        with open(scene, "w") as f:
            json.dump(open_loop_scene(open_loop), f)
        thesis = []
        for name, p in zip(names, presets):
            thesis.append(os.path.join(tmp, name + "_thesis.json"))
            with open(thesis[-1], "w") as f:
                json.dump(scene_with(p, {"mode": "thesis"}), f)
        jobs = [(["grasp", p], None) for p in presets] + [(["grasp", t], None) for t in thesis] + [(["grasp", scene, "--samples"], None)]
        with concurrent.futures.ThreadPoolExecutor(max(1, min(len(jobs), os.cpu_count() or 2))) as pool:
            out = list(pool.map(lambda job: ph.run(*job), jobs))
    n = len(presets)
    return dict(zip(names, out[:n])), dict(zip(names, out[n:2 * n])), out[-1]


def field(finger, *path):
    x = finger
    for k in path:
        if not isinstance(x, dict) or k not in x:
            raise Failure(f"grasp output: finger {finger.get('name')} has no {'.'.join(path)}")
        x = x[k]
    return x


def block_gripper_measured(ph):
    runs, thesis, open_loop = grasp_runs(ph)
    fingers = [(preset, f) for preset, r in runs.items() for f in r["fingers"]]
    failing = [f"`{p}` does not ({'; '.join(r['messages']) or 'no message'})" for p, r in runs.items() if not r["holds"]]
    holds = (f"every preset holds ({', '.join(f'`{p}`' for p in runs)})" if not failing else
             f"{len(runs) - len(failing)} of {len(runs)} presets hold; " + "; ".join(failing))
    deviation = max(field(f, "max_force_deviation") for _, f in fingers)
    conf = [100 * field(f, "conformity_error") / field(f, "length") for _, f in fingers]
    worst_conf = max(fingers, key=lambda pf: pf[1]["conformity_error"] / pf[1]["length"])
    clearance = [field(f, "approach", "min_clearance") for _, f in fingers]
    proximal = [field(f, "pressures")[0] for _, f in fingers]
    distal = [field(f, "pressures")[-1] for _, f in fingers]
    penetration = [field(f, "max_penetration") for _, f in fingers]
    achieved = [field(f, "achieved_error") for _, f in fingers]
    achieved_rel = [100 * field(f, "achieved_error") / field(f, "length") for _, f in fingers]
    worst_shape = max(fingers, key=lambda pf: pf[1]["achieved_error"] / pf[1]["length"])
    thesis_rel = [100 * field(f, "achieved_error") / field(f, "length") for r in thesis.values() for f in r["fingers"]]
    thesis_holding = sum(1 for r in thesis.values() if r["holds"])
    optimum_rel = [100 * field(f, "optimum", "error") / field(f, "length") for _, f in fingers]
    equivalent_rel = [100 * field(f, "optimum", "equivalent_error") / field(f, "length") for _, f in fingers]
    loads = [(p, l) for p, r in runs.items() for l in r.get("rated_load", [])]
    if not loads:
        raise Failure("grasp output: no rated_load")
    weakest = min(loads, key=lambda pl: pl[1]["load"])
    setpoint = open_loop.get("force_setpoint", 0.5)
    final = [field(f, "contact_force") for f in open_loop["fingers"]]
    samples = open_loop.get("samples")
    if not samples:
        raise Failure("grasp --samples gave no samples")
    start = min(samples, key=lambda smp: abs(smp["t"] - OPEN_LOOP_FROM))
    peaks = [max(smp["fsr"][i] for smp in samples) for i in range(len(final))]
    decay = [f"{fixed(100 * (start['fsr'][i] - samples[-1]['fsr'][i]) / start['fsr'][i], 1)} % ({f['name']})"
             for i, f in enumerate(open_loop["fingers"])]
    control = ", ".join(f"{k} = {v}" for k, v in OPEN_LOOP_CONTROL.items())
    kpa = lambda p: fixed(p / 1e3, 0)
    first_run = next(iter(runs.values()))
    if "setpoints" not in first_run:
        raise Failure("grasp output: no setpoints")
    names = [f["name"] for f in first_run["fingers"]]
    chosen = [f"{n} {span([field(f, 'setpoint') for _, f in fingers if f['name'] == n], lambda x: fixed(x, 2))} N" for n in names]
    shifts = [1e3 * math.hypot(*r["cap_shift"]) for r in runs.values()]
    return "\n".join([
        f"`phstudio grasp` on the {len(runs)} presets of `assets/grasps/` (generated by `make figures`):",
        f"- **Holding:** {holds}. The worst force deviation after the push is {fixed(100 * deviation, 1)} % of its set point.",
        f"- **Conformity** to the cap's offset path: {span(conf, lambda x: fixed(x, 2))} % of each finger's length, worst on "
        f"`{worst_conf[0]}`'s {worst_conf[1]['name']}.",
        f"- **The set points** (`control.setpoints` {first_run['setpoints']}, their mean {fixed(first_run['force_setpoint'], 2)} N) at the end: "
        f"{', '.join(chosen)}; the cap then sits {span(shifts, lambda x: fixed(x, 2))} mm off the goals' axis.",
        f"- **The approach's** least clearance (a bound): {span(clearance, lambda x: fixed(1e3 * x, 3))} mm.",
        f"- **Pressures at the end:** {span(proximal, kpa)} kPa (proximal) and {span(distal, kpa)} kPa (distal).",
        f"- **The flesh's give** (`max_penetration`): {span(penetration, lambda x: fixed(1e3 * x, 2))} mm.",
        f"- **The achieved shape** (`achieved_error`): {span(achieved, lambda x: fixed(1e3 * x, 1))} mm, "
        f"{span(achieved_rel, lambda x: fixed(x, 1))} % of the finger's length, worst on `{worst_shape[0]}`'s "
        f"{worst_shape[1]['name']}.",
        f"- **The optimal pressures** (the whole grasp's optimum, the flesh fresh) put the fingers "
        f"{span(optimum_rel, lambda x: fixed(x, 1))} % of their length from their goals; the equivalent-curvature pressures "
        f"[5.15]-[5.16] themselves, {span(equivalent_rel, lambda x: fixed(x, 1))} %.",
        f"- **Under the thesis's regulation** (`control.mode` thesis) the achieved shape is {span(thesis_rel, lambda x: fixed(x, 1))} % "
        f"of the finger's length; {thesis_holding} of {len(thesis)} presets hold with the {fixed(100 * runs[next(iter(runs))]['shape_bound'], 0)} % shape bound.",
        f"- **The rated load** (the largest push the held grasp takes statically, per direction): "
        f"{span([l['load'] for _, l in loads], lambda x: fixed(x, 1))} N over the presets and 8 directions; the least, "
        f"{fixed(weakest[1]['load'], 2)} N, on `{weakest[0]}` pushed toward {fixed(weakest[1]['direction_deg'], 0)}° ({weakest[1]['limit']}).",
        f"- **Without the regulation** (`cap45_sphere` with {control}, no push): the FSRs end at "
        f"{span(final, lambda x: fixed(x, 2))} N (their peaks {span(peaks, lambda x: fixed(x, 2))} N) where {fixed(setpoint, 2)} N is "
        f"asked. From {fixed(start['t'], 1)} s to the end ({fixed(samples[-1]['t'] - start['t'], 1)} s) the forces decay by "
        f"{', '.join(decay)} as the flesh creeps.",
    ])


# ---- the blocks ------------------------------------------------------------------------------------

BLOCKS = {
    "mechanics-derived": (block_mechanics_derived,
                          "the presets' derived values: Psi/I, curvature at the range's limit, the 90 mm ball's and the 30 mm cap's needs, the CBHA's bend"),
    "mechanics-cases": (block_mechanics_cases, "the thesis's ball and mango cases: the desired shape against the contour and the rod against it"),
    "mechanics-cbha": (block_mechanics_cbha, "the CBHA's SME and MTE: no load, its weight and + 200 g, compensated or not"),
    "cbha-forward-solves": (block_cbha_forward_solves, "the forward solves of the CBHA's load compensation (inline)"),
    "gripper-measured": (block_gripper_measured,
                         "the grasp presets: holds, force deviation, conformity, clearance, pressures, penetration, achieved shape; the 45 mm cap without regulation"),
}


def documents(paths):
    return paths or sorted(glob.glob(os.path.join(ROOT, "docs", "*.md")))


WIDTH = 104  # the documents' line length
UNIT = re.compile(r"(\d) (mm|bar|1/m|%|N|kPa|MPa|s|g|kg/m|m⁴|m³|°)(?=[\s,.;:)]|$)")


def wrap(text):
    """Paragraphs and bullets filled to WIDTH (a bullet's lines hang under its text); tables and blank
    lines as they are."""
    out = []
    for line in text.rstrip("\n").split("\n"):
        if not line.strip() or line.lstrip().startswith("|") or len(line) <= WIDTH:
            out.append(line)
            continue
        lead = re.match(r"\s*(?:[-*] |\d+\. )?", line).group(0)
        body = UNIT.sub(lambda m: m.group(1) + "\0" + m.group(2), line[len(lead):])  # a number keeps its unit
        out.extend(w.replace("\0", " ") for w in textwrap.wrap(body, WIDTH, initial_indent=lead, subsequent_indent=" " * len(lead),
                                                                break_long_words=False, break_on_hyphens=False))
    return "\n".join(out)


def render(name, text, inline):
    if inline:
        if "\n" in text:
            raise Failure(f"figures:{name} is inline (on one line) but its text has several lines")
        return text
    return "\n" + wrap(text) + "\n"


def rewrite(text, path, produce):
    """The document with each block's text replaced; unknown names and unpaired markers refused."""
    names = [m.group(1) for m in MARKER.finditer(text)]
    paired = 2 * len(names)
    if len(OPENING.findall(text)) != paired:
        raise Failure(f"{path}: a figures marker without its pair (<!-- figures:NAME --> ... <!-- /figures:NAME -->)")
    for n in names:
        if n not in BLOCKS:
            raise Failure(f"{path}: unknown figures block '{n}' (known: {', '.join(BLOCKS)})")
    def one(m):
        name, inline = m.group(1), "\n" not in m.group(2)
        return f"<!-- figures:{name} -->{render(name, produce(name), inline)}<!-- /figures:{name} -->"
    return MARKER.sub(one, text)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("docs", nargs="*", help="documents (default: docs/*.md)")
    ap.add_argument("--phstudio", default=os.environ.get("PHSTUDIO", os.path.join(ROOT, "build", "phstudio")))
    ap.add_argument("--check", action="store_true", help="write nothing; exit 1 when a block is not what it would be now")
    ap.add_argument("--print", metavar="NAME", action="append", default=[], help="print a block's text (any block, markers or not)")
    ap.add_argument("--list", action="store_true", help="list the blocks")
    a = ap.parse_args(argv)
    if a.list:
        for n, (_, what) in BLOCKS.items():
            print(f"{n}: {what}")
        return 0
    try:
        ph = Phstudio(a.phstudio)
        made = {}

        def produce(name):
            if name not in made:
                made[name] = BLOCKS[name][0](ph)
            return made[name]

        if a.print:
            for n in a.print:
                if n not in BLOCKS:
                    raise Failure(f"unknown block '{n}' (known: {', '.join(BLOCKS)})")
                print(wrap(produce(n)))
            return 0
        stale = []
        for path in documents(a.docs):
            with open(path, encoding="utf-8") as f:
                old = f.read()
            if "figures:" not in old:
                continue
            new = rewrite(old, path, produce)
            if new == old:
                continue
            rel = os.path.relpath(path, ROOT)
            stale.append(rel)
            if a.check:
                sys.stdout.writelines(difflib.unified_diff(old.splitlines(True), new.splitlines(True), rel, rel + " (now)"))
            else:
                with open(path, "w", encoding="utf-8") as f:
                    f.write(new)
                print(f"rewrote {rel}")
        if a.check and stale:
            print(f"\nstale figures in {', '.join(stale)}: run `make figures` and commit the documents", file=sys.stderr)
            return 1
        if not made:
            print("no figures blocks found", file=sys.stderr)
        return 0
    except Failure as e:
        print(f"figures: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
