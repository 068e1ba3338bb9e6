#!/usr/bin/env python3
"""Accuracy against cost: run sphdem over a ladder of resolutions and numerical
choices, time every run, measure its error with the examples' own scripts, and write a table and
plots.

    python3 job_scripts/accuracy_cost.py --ladder quick|default [--out OUTROOT] [--np 2]
    (normally through: bash job_scripts/accuracy_cost.sh [quick|default] [OUTROOT])

Cases and their ladders, in run order (the main case first, so the budget never skips it; --cases
picks some, in the order given):
  rising_block  examples/rising_block/rising_block_4mm.opts with -dp and -body0_position overridden,
                dp 8, 6, 5, 4 mm, 1.5 s (default only); error: examples/rising_block/plot_rising_block.py
  sphere_drop   examples/sphere_drop/sphere_drop.opts, time step -ts_dt 4e-4 .. 2.5e-5 (both ladders);
                error: examples/sphere_drop/plot_sphere_drop.py (contact time, largest overlap, apex,
                RMS of z against the exact linear-spring bounce)
  dam_break     examples/dam_break/dam_break.opts, dp a/8, a/10 for 0.15 s (quick), a/10, a/15,
                a/20 for 0.25 s (default); error: examples/dam_break/plot_front.py against Martin &
                Moyce (1952)
  hydrostatic   examples/hydrostatic_tank/hydrostatic_tank.opts, dp 20, 15, 10 mm for 0.3 s (quick),
                20 .. 5 mm for 0.5 s (default), plus one option changed at a time at one dp (15 mm
                quick, 10 mm default): -sph_kernel cubic, -sph_hfac 1.0/1.5, -sph_density_diffusion
                none, -ts_cfl 0.1/0.4; error: examples/hydrostatic_tank/plot_pressure.py

Budget: --budget-min (quick 10, default 120 minutes of wall clock for the whole study). Before each
run its cost is estimated from the runs already made in its ladder (cost ~ dp^-k or dt^-k, k fitted
on the measured points; k = 4 for dp and 1 for dt while only one point is measured); a point whose
estimate does not fit in what is left of the budget is skipped and reported as "skipped: estimated
X min". A run that outlives the budget is stopped ("timeout").

Outputs: OUTROOT/results.csv and results.json (every point, measured or skipped), OUTROOT/runs/
(sphdem output), OUTROOT/logs/ (sphdem logs), OUTROOT/metrics/ (the examples' PNGs, metrics files
and printed output); --doc (doc/reports/accuracy-cost.md) and --fig-dir (doc/figures/accuracy_cost_<case>.png).
--from-results regenerates the doc and the figures from OUTROOT/results.json without running; --notes F
appends the markdown file F to the doc.
numpy and matplotlib (Agg) only; the examples' scripts need h5py.
"""
import argparse
import csv
import datetime
import json
import math
import os
import re
import shlex
import signal
import subprocess
import sys
import time

import numpy as np

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
SPHDEM = os.environ.get("SPHDEM", os.path.join(ROOT, "build", "sphdem"))  # another build: SPHDEM=path
EX = os.path.join(ROOT, "examples")
# run order: the main case first, so that the budget never skips it; the hydrostatic tank, last, has its
# finest level measured on its own in doc/validation.md
ALL_CASES = ("rising_block", "sphere_drop", "dam_break", "hydrostatic")

# the environment of job_scripts/env.sh (the shell entry sources it; this is for direct calls)
ENV_DEFAULTS = {
    "OMPI_ALLOW_RUN_AS_ROOT": "1",
    "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1",
    "OMPI_MCA_btl": "self,vader",
    "OMPI_MCA_rmaps_base_oversubscribe": "1",
    "OMPI_MCA_mpi_yield_when_idle": "1",
}

H_TANK = 0.131           # hydrostatic tank: water depth asked for [m]
A_DAM = 0.1              # dam break: column base a [m]
H_BLOCK_WATER = 0.052    # rising block: water depth asked for [m]
SETTLE_REF_MM = 44.25    # rising block: Archimedes settled centre height for 52 mm of water [mm]

# error metrics per case: (column, label for plots and tables, True if signed: the plots use |value|)
METRICS = {
    "sphere_drop": [
        ("tc_err_pct", "contact time error [%]", True),
        ("overlap_err_pct", "largest overlap error [%]", True),
        ("apex_err_pct", "rebound apex error [%]", True),
        ("rms_z_mm", "RMS of z - z_exact [mm]", False),
    ],
    "hydrostatic": [
        ("p_err_pct", "largest layer pressure error, lower 90 % [%]", False),
        ("vmax_all_pct", "largest speed, all outputs [% sqrt(gH)]", False),
        ("vmax_end_pct", "largest speed at the end [% sqrt(gH)]", False),
    ],
    "dam_break": [
        ("front_err_pct", "largest front error vs Martin & Moyce, T <= 3 [%]", False),
        ("front_rms_pct", "RMS front error vs Martin & Moyce, T <= 3 [%]", False),
    ],
    "rising_block": [
        ("rms_mm", "RMS of z against the experiment [mm]", False),
        ("settle_err_own_mm", "settled height - own-water Archimedes [mm]", True),
        ("settle_err_mm", "settled height - 44.25 mm [mm]", True),
        ("period_err_pct", "heave period error vs experiment [%]", True),
    ],
}
PRIMARY = {"sphere_drop": "rms_z_mm", "hydrostatic": "p_err_pct", "dam_break": "front_err_pct",
           "rising_block": "rms_mm"}
# the examples' pass criteria, for the guidance sentences (metric, limit in the metric's unit, words)
CRITERIA = {
    "sphere_drop": ("tc_err_pct", 2.0, "the contact time within 2 %"),
    "hydrostatic": ("p_err_pct", 2.0, "the layer pressure within 2 % over the lower 90 %"),
    "dam_break": ("front_err_pct", 5.0, "the front within 5 % of Martin & Moyce"),
    "rising_block": ("settle_err_own_mm", 1.0, "the settled height within 1 mm of Archimedes"),
}
EXTRA_INFO = {  # further result columns per case (not errors)
    "sphere_drop": ["contact_steps"],
    "hydrostatic": ["H_mm", "p_err_bottom_pct", "lost"],
    "dam_break": ["front_err_all_pct", "front_points"],
    "rising_block": ["water_mm", "settle_own_ref_mm", "period_s"],
}
CASE_TITLE = {"sphere_drop": "Sphere drop (no water)", "hydrostatic": "Hydrostatic tank",
              "dam_break": "Dam break", "rising_block": "Rising block"}

BASE_COLUMNS = ["case", "group", "parameter", "value", "label", "np", "particles", "steps", "sim_time_s",
                "wall_loop_s", "wall_s", "core_s", "core_s_loop", "peak_MB", "status", "estimate_s", "note"]


def lattice_layers(height, dp):
    """Particle layers sphdem puts in [0, height): the points (i + 1/2) dp below height (src/scene.c)."""
    return int(math.ceil(height / dp - 0.5 - 1e-9))


def fmt_g(x, n=3):
    return f"{x:.{n}g}"


# ------------------------------------------------------------------------------------------------
# the ladders


def point(case, group, parameter, value, label, x, args, **kw):
    d = dict(case=case, group=group, parameter=parameter, value=value, label=label, x=x, args=args)
    d.update(kw)
    return d


def ladders(mode):
    quick = mode == "quick"
    pts = {c: [] for c in ALL_CASES}

    # sphere drop: the time step; bodies.csv every step so the metrics' sampling follows dt
    opts = os.path.join(EX, "sphere_drop", "sphere_drop.opts")
    for dt in (4e-4, 2e-4, 1e-4, 5e-5, 2.5e-5):
        pts["sphere_drop"].append(point("sphere_drop", "dt", "ts_dt", f"{dt:g}", f"sphere_drop_dt{dt:g}", dt,
                                        ["-options_file", opts, "-ts_dt", f"{dt:g}", "-body_out_interval", "0"]))

    # hydrostatic tank: dp ladder, then one choice changed at a time at dp_choice
    opts = os.path.join(EX, "hydrostatic_tank", "hydrostatic_tank.opts")
    tmax = 0.3 if quick else 0.5
    dps = (0.020, 0.015, 0.010) if quick else (0.020, 0.015, 0.010, 0.0075, 0.005)
    dp_choice = 0.015 if quick else 0.010
    choices = [("sph_kernel", "cubic", 1.0), ("sph_hfac", "1.0", (1.0 / 1.2) ** 2), ("sph_hfac", "1.5", (1.5 / 1.2) ** 2),
               ("sph_density_diffusion", "none", 1.0), ("ts_cfl", "0.1", 2.0), ("ts_cfl", "0.4", 0.5)]

    def hargs(dp):
        return ["-options_file", opts, "-dp", f"{dp:g}", "-ts_max_time", f"{tmax:g}", "-out_interval", "0.1"]

    for dp in dps:
        lab = f"hydrostatic_dp{1000 * dp:g}mm"
        pts["hydrostatic"].append(point("hydrostatic", "dp", "dp", f"{1000 * dp:g} mm", lab, dp, hargs(dp), tmax=tmax,
                                        choice_baseline=abs(dp - dp_choice) < 1e-12))
        if abs(dp - dp_choice) < 1e-12:
            for opt, val, factor in choices:
                pts["hydrostatic"].append(point(
                    "hydrostatic", "choice", opt, val, f"hydrostatic_dp{1000 * dp:g}mm_{opt}_{val}", dp,
                    hargs(dp) + [f"-{opt}", val], tmax=tmax, baseline=lab, cost_factor=factor))

    # dam break: dp = a/n
    opts = os.path.join(EX, "dam_break", "dam_break.opts")
    tmax = 0.15 if quick else 0.25
    for n in ((8, 10) if quick else (10, 15, 20)):
        dp = A_DAM / n
        pts["dam_break"].append(point("dam_break", "dp", "dp", f"a/{n}", f"dam_break_a{n}", dp,
                                      ["-options_file", opts, "-dp", f"{dp:.10g}", "-ts_max_time", f"{tmax:g}"], tmax=tmax))

    # rising block: the 4 mm file with dp and the start 2 dp above the floor (see its comments);
    # particle files only at the start and the end (the trajectory is in bodies.csv)
    if not quick:
        opts = os.path.join(EX, "rising_block", "rising_block_4mm.opts")
        for dpmm in (8, 6, 5, 4):
            dp = dpmm / 1000.0
            pts["rising_block"].append(point(
                "rising_block", "dp", "dp", f"{dpmm:g} mm", f"rising_block_dp{dpmm:g}mm", dp,
                ["-options_file", opts, "-dp", f"{dp:g}", "-body0_position", f"0.075,0.07,{0.012 + 2 * dp:.6g}",
                 "-out_interval", "0"]))
    return pts


# ------------------------------------------------------------------------------------------------
# running sphdem and reading its log


def parse_log(txt):
    r = {}
    m = re.search(r"^Scene: .*\((\d+) in all\)", txt, re.M)
    r["particles"] = int(m.group(1)) if m else None
    m = re.search(r"^Run: (\d+) steps, ([\d.eE+-]+) s simulated, ([\d.eE+-]+) s wall in the loop", txt, re.M)
    if m:
        r["steps"], r["sim_time_s"], r["wall_loop_s"] = int(m.group(1)), float(m.group(2)), float(m.group(3))
    m = re.search(r"^Memory: peak resident ([\d.eE+-]+) MB over all ranks", txt, re.M)
    r["peak_MB"] = float(m.group(1)) if m else None
    return r


def last_error_line(txt):
    lines = [l for l in txt.splitlines() if l.strip()]
    for l in reversed(lines):
        if "rror" in l or "refused" in l or "above" in l:
            return l.strip()[:300]
    return lines[-1].strip()[:300] if lines else ""


def run_cmd(cmd, log_path, timeout, env):
    """Run cmd (its own process group) with output to log_path; returns (rc, wall seconds, log text).
    rc None: stopped after timeout seconds."""
    t0 = time.perf_counter()
    with open(log_path, "w") as f:
        f.write("# " + " ".join(shlex.quote(c) for c in cmd) + "\n")
        f.flush()
        p = subprocess.Popen(cmd, stdout=f, stderr=subprocess.STDOUT, cwd=ROOT, env=env, start_new_session=True)
        try:
            rc = p.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGTERM)
            try:
                p.wait(timeout=15)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()
            rc = None
    wall = time.perf_counter() - t0
    with open(log_path) as f:
        txt = f.read()
    return rc, wall, txt


def post_script(cmd, out_txt, env):
    p = subprocess.run(cmd, cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=900)
    with open(out_txt, "w") as f:
        f.write("# " + " ".join(shlex.quote(c) for c in cmd) + "\n" + p.stdout)
    return p.returncode, p.stdout


# ------------------------------------------------------------------------------------------------
# the error metrics, from the examples' scripts


def metrics_sphere_drop(pt, out_dir, mdir, env):
    png = os.path.join(mdir, pt["label"] + ".png")
    rc, txt = post_script([sys.executable, os.path.join(EX, "sphere_drop", "plot_sphere_drop.py"), out_dir, "--png", png],
                          os.path.join(mdir, pt["label"] + ".txt"), env)
    with open(os.path.splitext(png)[0] + "_metrics.json") as f:
        rows = {r["metric"]: r for r in json.load(f)}

    def pct(k):
        e = rows[k]["error"]
        return None if e is None else 100.0 * e

    rms = rows["rms_z_m"]["value"]
    return dict(tc_err_pct=pct("contact_time_s"), overlap_err_pct=pct("largest_overlap_m"),
                apex_err_pct=pct("rebound_apex_m"), rms_z_mm=None if rms is None else 1000.0 * rms)


RE_P = re.compile(r"largest layer error over the lower 90 % of the depth ([\d.eE+-]+|nan) %")
RE_PB = re.compile(r"relative to the bottom pressure rho g H: ([\d.eE+-]+|nan) %")
RE_V = re.compile(r"= ([\d.eE+-]+|nan) % of sqrt\(gH\) at the end; over all outputs ([\d.eE+-]+|nan) %")
RE_LOST = re.compile(r"particles: (-?\d+) lost, (\d+) fluid particles outside")


def metrics_hydrostatic(pt, out_dir, mdir, env):
    dp = pt["x"]
    H = lattice_layers(H_TANK, dp) * dp  # the water the lattice holds: layers of dp (131 mm asked for)
    png = os.path.join(mdir, pt["label"] + ".png")
    rc, txt = post_script([sys.executable, os.path.join(EX, "hydrostatic_tank", "plot_pressure.py"), out_dir,
                           "--dp", f"{dp:g}", "--H", f"{H:.6g}", "--png", png], os.path.join(mdir, pt["label"] + ".txt"), env)
    m, mb, mv, ml = RE_P.search(txt), RE_PB.search(txt), RE_V.search(txt), RE_LOST.search(txt)
    if not (m and mv):
        raise RuntimeError("plot_pressure.py: could not read its output:\n" + txt[-800:])
    return dict(p_err_pct=float(m.group(1)), p_err_bottom_pct=float(mb.group(1)) if mb else None,
                vmax_end_pct=float(mv.group(1)), vmax_all_pct=float(mv.group(2)),
                lost=int(ml.group(1)) + int(ml.group(2)) if ml else None, H_mm=1000.0 * H)


RE_FRONT = re.compile(r"^(Martin & Moyce 1952, a = [\d.]+ in|Koshizuka & Oka 1996)\s+([\d.]+)\s+([\d.]+)\s+([\d.]+)\s+([+-]?[\d.]+)%\s*$", re.M)
RE_FRONT_ALL = re.compile(r"largest \|error\| for T <= 3: ([\d.]+) %")


def metrics_dam_break(pt, out_dir, mdir, env):
    dp = pt["x"]
    png = os.path.join(mdir, pt["label"] + ".png")
    rc, txt = post_script([sys.executable, os.path.join(EX, "dam_break", "plot_front.py"), out_dir, "--a", f"{A_DAM:g}",
                           "--dp", f"{dp:.10g}", "--png", png], os.path.join(mdir, pt["label"] + ".txt"), env)
    mm = [float(g[4]) for g in RE_FRONT.findall(txt) if g[0].startswith("Martin")]
    ma = RE_FRONT_ALL.search(txt)
    if not mm:
        raise RuntimeError("plot_front.py: no Martin & Moyce point inside the run:\n" + txt[-800:])
    e = np.abs(np.array(mm))
    return dict(front_err_pct=float(e.max()), front_rms_pct=float(np.sqrt(np.mean(e ** 2))),
                front_err_all_pct=float(ma.group(1)) if ma else None, front_points=len(mm))


def metrics_rising_block(pt, out_dir, mdir, env):
    dp = pt["x"]
    png = os.path.join(mdir, pt["label"] + ".png")
    rc, txt = post_script([sys.executable, os.path.join(EX, "rising_block", "plot_rising_block.py"), out_dir,
                           "--labels", f"dp {1000 * dp:g} mm", "--png", png], os.path.join(mdir, pt["label"] + ".txt"), env)
    with open(os.path.splitext(png)[0] + "_metrics.json") as f:
        rows = json.load(f)
    r = rows[1]

    def mm(v):
        return None if v is None else 1000.0 * v

    own = r.get("z_settle_archimedes_own_water_m")
    return dict(rms_mm=mm(r["rms_m"]), settle_err_mm=mm(r["z_settle_diff_m"]),
                settle_err_own_mm=mm(r["z_settle_m"] - own) if (own is not None and r["z_settle_m"] is not None) else None,
                settle_own_ref_mm=mm(own),
                period_err_pct=None if r["period_rel_diff"] is None else 100.0 * r["period_rel_diff"],
                period_s=r["period_s"], water_mm=1000.0 * lattice_layers(H_BLOCK_WATER, dp) * dp)


METRIC_FUNCS = {"sphere_drop": metrics_sphere_drop, "hydrostatic": metrics_hydrostatic,
                "dam_break": metrics_dam_break, "rising_block": metrics_rising_block}


# ------------------------------------------------------------------------------------------------
# cost model


def fit_power(x, y):
    """Least-squares slope and intercept of log y against log x (None with fewer than 2 distinct x)."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    ok = np.isfinite(x) & np.isfinite(y) & (x > 0) & (y > 0)
    x, y = x[ok], y[ok]
    if len(np.unique(x)) < 2:
        return None
    s, c = np.polyfit(np.log(x), np.log(y), 1)
    return float(s), float(c)


def measured_ladder(results, case):
    return [r for r in results if r["case"] == case and r["group"] in ("dp", "dt") and r["status"] == "ok"
            and r.get("wall_loop_s")]


def cost_exponent(results, case):
    """k of cost ~ x^-k over the measured ladder points (loop wall time), or None."""
    ms = measured_ladder(results, case)
    f = fit_power([r["x"] for r in ms], [r["wall_loop_s"] for r in ms])
    return None if f is None else -f[0]


def estimate(pt, results):
    """Estimated wall seconds of a point from the runs made so far (None: no basis, run it)."""
    case = pt["case"]
    ms = measured_ladder(results, case)
    overhead = np.median([r["wall_s"] - r["wall_loop_s"] for r in ms]) if ms else 0.0
    k_default, k_lo, k_hi = (1.0, 0.5, 2.0) if pt["group"] == "dt" else (4.0, 1.0, 6.0)

    def ladder_loop(x):
        if not ms:
            return None
        k = cost_exponent(results, case)
        k = k_default if k is None else min(max(k, k_lo), k_hi)
        ref = min(ms, key=lambda r: abs(math.log(r["x"] / x)))
        return ref["wall_loop_s"] * (x / ref["x"]) ** (-k)

    if pt["group"] == "choice":
        base = next((r for r in results if r["label"] == pt["baseline"] and r["status"] == "ok"), None)
        loop = base["wall_loop_s"] if base else ladder_loop(pt["x"])
        if loop is None:
            return None
        return loop * pt.get("cost_factor", 1.0) + overhead
    loop = ladder_loop(pt["x"])
    return None if loop is None else loop + overhead


# ------------------------------------------------------------------------------------------------
# the study


def machine_info():
    info = {"nproc": len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()}
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    info["cpu"] = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    try:
        with open("/proc/meminfo") as f:
            kb = int(f.readline().split()[1])
            info["mem_GB"] = round(kb / 1024 ** 2, 1)
    except (OSError, ValueError, IndexError):
        pass
    info["host"] = os.uname().nodename
    return info


def loadavg():
    try:
        with open("/proc/loadavg") as f:
            return [float(v) for v in f.read().split()[:3]]
    except OSError:
        return None


def source_revision():
    """The checkout's commit, read from .git (best effort, no git command), and the binary's date."""
    rev = None
    try:
        g = os.path.join(ROOT, ".git")
        head = open(os.path.join(g, "HEAD")).read().strip()
        if head.startswith("ref: "):
            ref = head[5:]
            p = os.path.join(g, ref)
            if os.path.isfile(p):
                rev = open(p).read().strip()
            elif os.path.isfile(os.path.join(g, "packed-refs")):
                for line in open(os.path.join(g, "packed-refs")):
                    if line.strip().endswith(" " + ref):
                        rev = line.split()[0]
        else:
            rev = head
    except OSError:
        pass
    built = None
    if os.path.isfile(SPHDEM):
        built = datetime.datetime.fromtimestamp(os.path.getmtime(SPHDEM), datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    return rev, built


def write_results(path_base, results, meta):
    cols = list(BASE_COLUMNS)
    for c in ALL_CASES:
        for k, _, _ in METRICS[c]:
            if k not in cols:
                cols.append(k)
        for k in EXTRA_INFO[c]:
            if k not in cols:
                cols.append(k)
    cols.append("args")
    os.makedirs(os.path.dirname(os.path.abspath(path_base)), exist_ok=True)
    with open(path_base + ".csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols, extrasaction="ignore")
        w.writeheader()
        for r in results:
            row = {}
            for k in cols:
                v = r.get(k)
                if isinstance(v, float):
                    v = f"{v:.6g}"
                row[k] = "" if v is None else v
            w.writerow(row)
    with open(path_base + ".json", "w") as f:
        json.dump(dict(meta=meta, results=results), f, indent=1)


def run_study(a):
    pts_all = ladders(a.ladder)
    cases = a.cases
    maxp = a.max_points
    extra = a.extra
    env = dict(os.environ)
    for k, v in ENV_DEFAULTS.items():
        env.setdefault(k, v)
    if not os.access(SPHDEM, os.X_OK):
        raise SystemExit(f"no {SPHDEM}: build it first (bash job_scripts/build.sh)")
    out = os.path.abspath(a.out)
    for d in ("runs", "logs", "metrics"):
        os.makedirs(os.path.join(out, d), exist_ok=True)
    budget = 60.0 * a.budget_min
    rev, built = source_revision()
    meta = dict(ladder=a.ladder, cases=cases, np=a.np, budget_min=a.budget_min, max_points=maxp,
                extra_args={k: v for k, v in extra.items()}, started_utc=datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
                machine=machine_info(), load_start=loadavg(), revision=rev, sphdem_built=built,
                command=" ".join(shlex.quote(c) for c in sys.argv), out=out)
    todo = []
    for c in cases:
        ps = pts_all[c]
        n = maxp.get(c, maxp.get("all"))
        todo += ps[:n] if n is not None else ps
    print(f"accuracy_cost: ladder {a.ladder}, cases {','.join(cases)}, {len(todo)} points, {a.np} rank(s), "
          f"budget {a.budget_min:g} min; output {out}", flush=True)
    t0 = time.perf_counter()
    results = []
    for i, pt in enumerate(todo):
        r = {k: pt.get(k) for k in ("case", "group", "parameter", "value", "label", "x", "baseline")}
        r["np"] = a.np
        args = list(pt["args"]) + extra.get("all", []) + extra.get(pt["case"], [])
        r["args"] = " ".join(args)
        elapsed = time.perf_counter() - t0
        est = estimate(pt, results)
        r["estimate_s"] = est
        left = budget - elapsed
        tag = f"[{i + 1}/{len(todo)}] {pt['case']} {pt['parameter']} = {pt['value']}"
        if left <= 0 or (est is not None and est > left):
            r["status"] = "skipped"
            r["note"] = (f"skipped: estimated {est / 60:.{1 if est >= 60 else 2}f} min" if est is not None else "skipped") + \
                f", {max(left, 0) / 60:.1f} min of the budget left"
            print(f"{tag}: {r['note']}", flush=True)
            results.append(r)
            write_results(os.path.join(out, "results"), results, meta)
            continue
        print(f"{tag}: running (estimated {'?' if est is None else f'{est / 60:.2f} min'}, "
              f"{elapsed / 60:.1f} of {a.budget_min:g} min used)", flush=True)
        run_dir = os.path.join(out, "runs", pt["label"])
        log = os.path.join(out, "logs", pt["label"] + ".log")
        notes = []
        contact_steps = 50
        timeout = max(left + 0.05 * budget, 60.0)
        while True:
            cmd = ["mpiexec", "-n", str(a.np), SPHDEM] + args + ["-out_dir", run_dir]
            rc, wall, txt = run_cmd(cmd, log, timeout, env)
            if (rc not in (0, None) and pt["case"] == "sphere_drop" and "above the stability limit" in txt
                    and contact_steps != 4):
                # a fixed dt above tc / (contact_steps cfl): lower -ts_contact_steps to its floor, 4
                contact_steps = 4
                args = args + ["-ts_contact_steps", "4"]
                r["args"] = " ".join(args)
                notes.append("refused at -ts_contact_steps 50, run with 4")
                continue
            break
        if pt["case"] == "sphere_drop":
            r["contact_steps"] = contact_steps
        if "Warning: -ts_dt" in txt:
            notes.append("dt above the CFL 0.2 step (sphdem warns)")
        r.update(parse_log(txt))
        r["wall_s"] = wall
        if rc is None:
            r["status"] = "timeout"
            notes.append(f"stopped after {wall / 60:.1f} min (budget)")
        elif rc != 0 or r.get("wall_loop_s") is None:
            r["status"] = "failed"
            notes.append(f"sphdem exit {rc}: {last_error_line(txt)}")
        else:
            r["status"] = "ok"
            r["core_s"] = a.np * wall
            r["core_s_loop"] = a.np * r["wall_loop_s"]
            try:
                r.update(METRIC_FUNCS[pt["case"]](pt, run_dir, os.path.join(out, "metrics"), env))
            except Exception as e:  # keep the timing, say why the metrics are missing
                r["status"] = "no-metrics"
                notes.append(f"metrics failed: {str(e).splitlines()[0][:200]}")
        r["note"] = "; ".join(notes)
        prim = r.get(PRIMARY[pt["case"]])
        print(f"    {r['status']}: {r.get('particles')} particles, {r.get('steps')} steps, wall {wall:.1f} s "
              f"(loop {r.get('wall_loop_s')} s), peak {r.get('peak_MB')} MB, {PRIMARY[pt['case']]} = {prim}"
              + (f"; {r['note']}" if r["note"] else ""), flush=True)
        results.append(r)
        write_results(os.path.join(out, "results"), results, meta)
    meta["finished_utc"] = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    meta["study_wall_s"] = time.perf_counter() - t0
    meta["load_end"] = loadavg()
    write_results(os.path.join(out, "results"), results, meta)
    print(f"wrote {os.path.join(out, 'results.csv')} ({meta['study_wall_s'] / 60:.1f} min)", flush=True)
    return meta, results


# ------------------------------------------------------------------------------------------------
# analysis: Pareto fronts, orders of convergence, guidance


# a cost factor to halve an error above this is reported as "more than": the order is then too
# small (or too scattered) for the factor itself to mean anything
HALVE_CAP = 100.0


def halving_cost(p, k):
    """Cost factor to halve an error of order p in dp (or dt) when the cost grows as dp^-k; None when
    the error does not fall (p <= 0.1), inf above HALVE_CAP (reported as "more than")."""
    if p is None or k is None or p <= 0.1:
        return None
    f = 2 ** (k / p)
    return math.inf if f > HALVE_CAP else f


def err_value(r, key, signed):
    v = r.get(key)
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return None
    return abs(v) if signed else v


def pareto(points):
    """points: [(cost, err, idx)]; the indices of those no other point beats in both (<= both, < one)."""
    front = []
    for c, e, i in points:
        dominated = any((c2 <= c and e2 <= e) and (c2 < c or e2 < e) for c2, e2, _ in points)
        if not dominated:
            front.append(i)
    return front


def convergence(results, case):
    """Per metric: (order p of |err| ~ x^p over the ladder, number of points); cost exponent k."""
    ms = [r for r in results if r["case"] == case and r["group"] in ("dp", "dt") and r["status"] == "ok"]
    out = {}
    for key, _, signed in METRICS[case]:
        xs = [r["x"] for r in ms if (err_value(r, key, signed) or 0) > 0]
        ys = [err_value(r, key, signed) for r in ms if (err_value(r, key, signed) or 0) > 0]
        f = fit_power(xs, ys)
        out[key] = (None if f is None else f[0], len(xs))
    f = fit_power([r["x"] for r in ms], [r["core_s_loop"] for r in ms])
    k = None if f is None else -f[0]
    return out, k, ms


def xdesc(case, r):
    if case == "sphere_drop":
        return f"dt = {r['value']} s"
    if r["group"] == "choice":
        return f"-{r['parameter']} {r['value']} (dp = {1000 * r['x']:g} mm)"
    return f"dp = {r['value']}"


def fmt_cost(cs):
    """core-seconds in words: core-s below a minute, core-min below an hour, else core-h."""
    if cs < 60:
        return f"{cs:.2g} core-s" if cs < 10 else f"{cs:.0f} core-s"
    if cs < 3600:
        return f"{cs / 60:.1f} core-min"
    return f"{cs / 3600:.2f} core-h"


def unit_of(case, key):
    lab = dict((m[0], m[1]) for m in METRICS[case])[key]
    m = re.search(r"\[(.*)\]\s*$", lab)
    return m.group(1) if m else ""


def guidance(case, results):
    """Plain sentences from the numbers of one case."""
    s = []
    conv, k, ms = convergence(results, case)
    var = "dt" if case == "sphere_drop" else "dp"
    key = PRIMARY[case]
    label = dict((m[0], m[1]) for m in METRICS[case])[key]
    p, n = conv[key]
    if k is not None:
        s.append(f"Over this ladder the cost grows as {var}^-{k:.2f} (loop time, least squares over {len(ms)} points).")
    if p is not None and k is not None:
        f = halving_cost(p, k)
        if f == math.inf:
            s.append(f"The {label.split(' [')[0]} falls only weakly with {var} on this ladder (order {p:.2f}): halving it "
                     f"by refinement alone would cost more than {HALVE_CAP:g} times the time, so it is not the resolution "
                     f"that sets it here.")
        elif f is not None:
            s.append(f"The {label.split(' [')[0]} falls as {var}^{p:.2f}: halving it costs about {f:.1f} times "
                     f"the time ({var} divided by {2 ** (1 / p):.2f}).")
        else:
            s.append(f"The {label.split(' [')[0]} does not fall with {var} on this ladder (order {p:+.2f}): it is not "
                     f"set by the resolution here, and refining only adds cost.")
    ok = [r for r in results if r["case"] == case and r["status"] == "ok"]
    if ok:
        ck, lim, words = CRITERIA[case]
        signed = dict((m[0], m[2]) for m in METRICS[case])[ck]
        meet = [r for r in ok if err_value(r, ck, signed) is not None and err_value(r, ck, signed) <= lim]
        if meet:
            b = min(meet, key=lambda r: r["core_s"])
            s.append(f"The cheapest run with {words} is {xdesc(case, b)}: {err_value(b, ck, signed):.3g} "
                     f"{unit_of(case, ck)} in {fmt_cost(b['core_s'])}.")
        else:
            best = min((r for r in ok if err_value(r, ck, signed) is not None), key=lambda r: err_value(r, ck, signed), default=None)
            if best:
                s.append(f"No run has {words}; the closest is {xdesc(case, best)} with {err_value(best, ck, signed):.3g} "
                         f"{unit_of(case, ck)}, in {fmt_cost(best['core_s'])}.")
    ladder_ok = [r for r in ok if r["group"] in ("dp", "dt")]
    if case == "rising_block" and ladder_ok:
        for r in sorted(ladder_ok, key=lambda r: -r["x"]):
            so = r.get("settle_err_own_mm")
            pe = r.get("period_err_pct")
            s.append(f"At dp = {r['value']} the rising block follows the experiment within {r['rms_mm']:.2f} mm RMS "
                     f"(settled height {'?' if so is None else f'{so:+.2f}'} mm from its own water's Archimedes height, "
                     f"{r['settle_err_mm']:+.2f} mm from 44.25 mm; period {'?' if pe is None else f'{pe:+.1f}'} %) "
                     f"in {fmt_cost(r['core_s'])}.")
    if case == "dam_break" and ladder_ok:
        for r in sorted(ladder_ok, key=lambda r: -r["x"]):
            s.append(f"At dp = {r['value']} the front is within {r['front_err_pct']:.1f} % of Martin & Moyce "
                     f"(RMS {r['front_rms_pct']:.1f} %) in {fmt_cost(r['core_s'])}.")
    if case == "hydrostatic" and ladder_ok:
        for r in sorted(ladder_ok, key=lambda r: -r["x"]):
            s.append(f"At dp = {r['value']} the layer pressure is within {r['p_err_pct']:.2f} % over the lower 90 % "
                     f"(largest speed {r['vmax_all_pct']:.2f} % of sqrt(gH) over the run, {r['vmax_end_pct']:.2f} % at the end) "
                     f"in {fmt_cost(r['core_s'])}.")
        base = next((r for r in ok if r["group"] == "dp" and any(c.get("baseline") == r["label"] for c in ok)), None)
        if base:
            for c in (c for c in ok if c.get("baseline") == base["label"]):
                s.append(f"At dp = {base['value']}, -{c['parameter']} {c['value']} costs {c['core_s'] / base['core_s']:.2f} times "
                         f"the baseline and gives a pressure error of {c['p_err_pct']:.2f} % (baseline {base['p_err_pct']:.2f} %), "
                         f"largest speed {c['vmax_all_pct']:.2f} % (baseline {base['vmax_all_pct']:.2f} %).")
    if case == "sphere_drop" and ladder_ok:
        fine = min(ladder_ok, key=lambda r: r["x"])
        coarse = max(ladder_ok, key=lambda r: r["x"])
        s.append(f"From dt = {coarse['value']} s to {fine['value']} s the RMS of z goes from {coarse['rms_z_mm']:.3g} to "
                 f"{fine['rms_z_mm']:.3g} mm for {fine['core_s'] / coarse['core_s']:.1f} times the cost "
                 f"({fmt_cost(coarse['core_s'])} to {fmt_cost(fine['core_s'])}); at these sizes start-up is a large part "
                 f"of a run (loop {coarse['wall_loop_s']:.2f} of {coarse['wall_s']:.2f} s wall at the coarsest), so the "
                 f"cost grows more slowly than 1/dt.")
    return s


def extrapolate(results, case, x_target):
    """(k, estimated loop core-seconds at x_target) from the measured ladder, or None."""
    ms = measured_ladder(results, case)
    f = fit_power([r["x"] for r in ms], [r["core_s_loop"] for r in ms])
    if f is None:
        return None
    s, c = f
    return -s, float(math.exp(c) * x_target ** s), len(ms)


# ------------------------------------------------------------------------------------------------
# figures and the doc


def plot_case(case, results, png, meta):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    ms = METRICS[case]
    ok = [r for r in results if r["case"] == case and r["status"] == "ok" and r.get("core_s")]
    if not ok:
        return None
    from matplotlib import ticker
    ncol = 2 if len(ms) == 4 else len(ms)
    nrow = (len(ms) + ncol - 1) // ncol
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.2 * ncol, 3.6 * nrow), squeeze=False)

    def log_labels(axis, lo, hi):
        """Plain numbers on a log axis: the decades, and as many minor ticks as the span allows."""
        span = math.log10(hi / lo) if lo > 0 and hi > lo else 9
        keep = () if span > 1.3 else ((2, 3, 5) if span > 0.5 else tuple(range(2, 10)))

        def num(v):
            return f"{v:.0e}" if (v >= 1e5 or v < 1e-3) else f"{v:.3g}" if v < 1000 else f"{v:.0f}"

        def minor(v, _):
            lead = v / 10 ** math.floor(math.log10(v) + 1e-9)
            return num(v) if round(lead) in keep else ""

        axis.set_major_formatter(ticker.FuncFormatter(lambda v, _: num(v)))
        axis.set_minor_formatter(ticker.FuncFormatter(minor))

    # costs not measured: skipped points (their estimate) and, for the rising block, the paper's 2 mm
    marks = [(r["np"] * r["estimate_s"], f"{r['value']} skipped (est.)") for r in results
             if r["case"] == case and r["status"] == "skipped" and r.get("estimate_s")]
    if case == "rising_block":
        ex = extrapolate(results, case, 0.002)
        if ex:
            marks.append((ex[1], "2 mm (extrapolated)"))

    for ax, (key, label, signed) in zip(axes.ravel(), ms):
        pts = [(r["core_s"], err_value(r, key, signed), j) for j, r in enumerate(ok)
               if err_value(r, key, signed) is not None and err_value(r, key, signed) > 0]
        if not pts:
            ax.set_title(label + "\n(no data)", fontsize=8)
            continue
        lad = sorted([p for p in pts if ok[p[2]]["group"] in ("dp", "dt")], key=lambda p: -ok[p[2]]["x"])
        cho = [p for p in pts if ok[p[2]]["group"] == "choice"]
        if lad:
            ax.plot([p[0] for p in lad], [p[1] for p in lad], "o-", color="C0", ms=5,
                    label=("dt ladder" if case == "sphere_drop" else "dp ladder"))
            for c, e, j in lad:
                ax.annotate(ok[j]["value"], (c, e), textcoords="offset points", xytext=(4, 3), fontsize=6.5, color="C0")
        if cho:
            ax.plot([p[0] for p in cho], [p[1] for p in cho], "s", color="C2", ms=5, mfc="none", label="one option changed")
            for c, e, j in cho:
                ax.annotate(f"{ok[j]['parameter'].replace('sph_', '').replace('density_', '')} {ok[j]['value']}", (c, e),
                            textcoords="offset points", xytext=(4, -8), fontsize=6, color="C2")
        fr = sorted([p for p in pts if p[2] in pareto(pts)])
        ax.step([p[0] for p in fr], [p[1] for p in fr], where="post", color="C3", lw=1, alpha=0.7)
        ax.plot([p[0] for p in fr], [p[1] for p in fr], "o", ms=10, mfc="none", mec="C3", label="Pareto front")
        ax.set_xscale("log")
        ax.set_yscale("log")
        for c, txt in marks:
            ax.axvline(c, color="0.5", ls=":", lw=1)
            ax.annotate(txt, (c, 0.02), xycoords=("data", "axes fraction"), rotation=90, fontsize=6.5,
                        color="0.35", ha="right", va="bottom")
        log_labels(ax.xaxis, *ax.get_xlim())
        log_labels(ax.yaxis, *ax.get_ylim())
        ax.tick_params(which="both", labelsize=7)
        ax.set_xlabel("cost [core-seconds]" + (" (dotted: not run)" if marks else ""))
        ax.set_title(label, fontsize=8)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=6.5, loc="best")
    fig.suptitle(f"{CASE_TITLE[case]}: error against cost ({meta['ladder']} ladder, {meta['np']} rank(s), "
                 f"{meta.get('started_utc', '')})", fontsize=9)
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(png)), exist_ok=True)
    fig.savefig(png, dpi=120)
    plt.close(fig)
    return png


def cell(v, fmt):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return ""
    return fmt.format(v)


def case_table(case, rows):
    """Markdown table of one case."""
    head = ["point", "np", "particles", "steps", "loop wall [s]", "wall [s]", "core-s", "peak MB"]
    mcols = METRICS[case]
    extra = {"sphere_drop": [("contact_steps", "contact steps", "{:d}")],
             "hydrostatic": [("H_mm", "H [mm]", "{:.1f}")],
             "dam_break": [("front_points", "points", "{:d}")],
             "rising_block": [("water_mm", "water [mm]", "{:.0f}")]}[case]
    head += [e[1] for e in extra] + [m[1] for m in mcols] + ["note"]
    out = ["| " + " | ".join(head) + " |", "|" + " --- |" * len(head)]
    for r in rows:
        if r["group"] == "choice":
            pt = f"-{r['parameter']} {r['value']} (dp {1000 * r['x']:g} mm)"
        elif case == "sphere_drop":
            pt = f"dt {r['value']} s"
        else:
            pt = f"dp {r['value']}"
        if r["status"] != "ok":
            est = r.get("estimate_s")
            note = r.get("note") or r["status"]
            cells = [pt, str(r["np"])] + [""] * (len(head) - 3) + [note]
            out.append("| " + " | ".join(cells) + " |")
            continue
        cells = [pt, str(r["np"]), f"{r['particles']:,}", f"{r['steps']:,}", f"{r['wall_loop_s']:.2f}", f"{r['wall_s']:.2f}",
                 f"{r['core_s']:.1f}", cell(r.get("peak_MB"), "{:.1f}")]
        cells += [cell(r.get(k), f) for k, _, f in extra]
        for k, _, signed in mcols:
            v = r.get(k)
            cells.append(cell(v, "{:+.4g}" if signed else "{:.4g}"))
        cells.append(r.get("note") or "")
        out.append("| " + " | ".join(cells) + " |")
    return out


METRIC_DEFS = {
    "sphere_drop": """Error: `examples/sphere_drop/plot_sphere_drop.py OUT --png P` (it writes `P_metrics.json`), against
the exact linear-spring bounce (`data/ANALYTIC.md`). Contact time: from the first time the
overlap d = R - z is > 0 to the time it is back to <= 0, crossings interpolated linearly between
rows, relative to 11.67667 ms; largest overlap: the largest d of the first contact refined by a
parabola, relative to 11.69067 mm; rebound apex: the largest z between the first and second
contact, parabola-refined, relative to 0.55 m; RMS of z - z_exact over 0-1.3 s (z_exact from the
tabulated solution interpolated linearly, itself within 1e-5 m: RMS values near 0.01 mm and below
are at the floor of that reading). The signed values
are in the table; the plots and the orders use |error|. `bodies.csv` has a row every step
(`-body_out_interval 0`), so the sampling of the metrics follows dt.""",
    "hydrostatic": """Error: `examples/hydrostatic_tank/plot_pressure.py OUT --dp DP --H H --png P`, its printed lines
parsed. Pressure error: fluid particles of the last output averaged in horizontal layers one dp
thick, the largest |p_layer - rho g (H - z)| / (rho g (H - z)) over the layers in the lower 90 % of
the depth. H is the water the lattice holds, whole layers of dp (sphdem fills the points
(i + 1/2) dp below 131 mm: 140, 135, 130, 127.5, 130 mm at dp = 20, 15, 10, 7.5, 5 mm), not
131 mm. Largest spurious speed: the largest fluid speed over all outputs (the start transient
included) and in the last output, in % of sqrt(g H).""",
    "dam_break": """Error: `examples/dam_break/plot_front.py OUT --a 0.1 --dp DP --png P`, its printed rows parsed.
The front is the largest x of the water with at least 3 other particles within dp behind it; at
every Martin & Moyce (1952) point with T = t sqrt(2g/a) <= 3 inside the run (both series,
a = 2.25 in and 1.125 in) the relative error (Z_sph - Z_exp) / Z_exp. Largest |error| and its RMS;
the script's own largest over the three references (Koshizuka & Oka included) is in results.csv
(`front_err_all_pct`).""",
    "rising_block": """Error: `examples/rising_block/plot_rising_block.py OUT --png P` (`P_metrics.json`, the run's row).
RMS of z_sim - z_exp over the experiment's points (Wu et al. 2014) with t <= 1.5 s; settled height:
level of a damped-sine fit over the last whole heave period(s), minus the Archimedes height of the
run's own water (worked out by the script from the first particle file) and minus 44.25 mm (52 mm of
water); heave period: mean peak-to-peak interval, relative to the experiment's. The 52 mm of water
are whole layers of dp: 48, 54, 50, 52 mm at dp = 8, 6, 5, 4 mm (column "water"), which moves the
settled height by about as much (so the own-water error is the numerical one, the 44.25 mm error
includes the lattice's water depth). Options: `rising_block_4mm.opts` with `-dp DP
-body0_position 0.075,0.07,(0.012 + 2 DP) -out_interval 0` (particle files at the start and the
end only).""",
}


def write_doc(meta, results, doc, fig_dir, cases_shown, partial_note, notes_md=None):
    lines = []
    mi = meta["machine"]
    lad = meta["ladder"]
    lines += ["# Accuracy against cost", ""]
    if partial_note:
        lines += [f"> **Partial study.** {partial_note}", ""]
    if lad == "quick":
        lines += ["The quick ladder is a smoke test of the study (coarse resolutions, short runs); the "
                  "`default` ladder is the study itself.", ""]
    lines += [f"Produced by the **{lad}** ladder of `job_scripts/accuracy_cost.py` "
              f"(`bash job_scripts/accuracy_cost.sh {lad}`), started {meta.get('started_utc')}, finished "
              f"{meta.get('finished_utc', '?')} ({meta.get('study_wall_s', 0) / 60:.1f} min), on {mi.get('host')}: "
              f"{mi.get('nproc')} cores (nproc), {mi.get('cpu', '?')}, {mi.get('mem_GB', '?')} GB; sphdem on "
              f"{meta['np']} rank(s); load average at the start {meta.get('load_start')}, at the end "
              f"{meta.get('load_end')} (other jobs share the cores: the timings are what this machine gave then). "
              f"Source revision {meta.get('revision') or '?'}, build/sphdem built {meta.get('sphdem_built') or '?'}.", ""]
    if any(meta.get("extra_args", {}).values()):
        lines += ["Extra sphdem options given to the study: " + "; ".join(
            f"{k}: `{' '.join(v)}`" for k, v in meta["extra_args"].items() if v) + ".", ""]
    lines += ["Command: `" + meta.get("command", "") + "`. Raw results: `" + os.path.relpath(os.path.join(meta["out"], "results.csv"), ROOT)
              + "` (every point: particles, steps, wall times, core-seconds, peak memory, errors, the sphdem options).", ""]
    lines += ["Cost: `wall [s]` is the wall clock of the whole `mpiexec` call (start-up and output included), "
              "`loop wall` sphdem's own time in the time loop (its log line `Run: ...`); core-seconds = ranks x wall. "
              "The cost exponents k (cost ~ dp^-k, or dt^-k) are fitted on the loop time. Peak memory: sphdem's "
              "`Memory: peak resident ... MB over all ranks`. Each figure has one panel per error metric, "
              "error against core-seconds on log-log axes; the red circles and steps are the Pareto front "
              "(the points that no other point beats in both error and cost).", ""]
    for case in cases_shown:
        rows = [r for r in results if r["case"] == case]
        if not rows:
            continue
        lines += [f"## {CASE_TITLE[case]}", "", METRIC_DEFS[case], ""]
        lines += case_table(case, rows)
        lines += [""]
        png = os.path.join(fig_dir, f"accuracy_cost_{case}.png")
        if plot_case(case, results, png, meta):
            lines += [f"![{case}]({os.path.relpath(png, os.path.dirname(os.path.abspath(doc)))})", ""]
        conv, k, ms = convergence(results, case)
        var = "dt" if case == "sphere_drop" else "dp"
        lines += [f"Observed order of convergence in {var} (least-squares slope of log |error| against log {var} over "
                  f"the {'time-step' if case == 'sphere_drop' else 'dp'} ladder; > 0: the error falls as {var} falls):", ""]
        lines += [f"| metric | order | points | cost to halve the error (k = {'?' if k is None else f'{k:.2f}'}) |",
                  "| --- | --- | --- | --- |"]
        for key, label, _ in METRICS[case]:
            p, n = conv[key]
            f = halving_cost(p, k)
            if p is not None and p <= 0.1:
                halve = "(error does not fall)"
            elif f is None:
                halve = ""
            else:
                halve = f"> {HALVE_CAP:g} x" if f == math.inf else f"{f:.1f} x"
            lines.append(f"| {label} | {'' if p is None else f'{p:+.2f}'} | {n} | {halve} |")
        lines += [""]
        if case == "rising_block":
            ex = extrapolate(results, case, 0.002)
            if ex:
                kk, cs, n = ex
                lines += [f"The paper's dp = 2 mm, extrapolated from the measured growth (cost ~ dp^-{kk:.2f}, fitted "
                          f"on {n} measured points, loop time): about {cs:.3g} core-seconds = {cs / 3600:.3g} core-hours, "
                          f"{cs / meta['np'] / 3600:.3g} h on {meta['np']} rank(s) of this machine.", ""]
        g = guidance(case, results)
        if g:
            lines += ["Guidance (generated from the numbers above):", ""] + [f"- {t}" for t in g] + [""]
    if notes_md and os.path.exists(notes_md):
        # hand-written reading of the numbers: kept in its own file, so regenerating keeps it
        with open(notes_md) as f:
            lines += [f"<!-- from {os.path.relpath(notes_md, ROOT)}: edit that file, not this section -->", "", f.read().rstrip(), ""]
    os.makedirs(os.path.dirname(os.path.abspath(doc)), exist_ok=True)
    with open(doc, "w") as f:
        f.write("\n".join(lines))
    print("wrote", doc)


def parse_kv_list(items, convert):
    out = {}
    for it in items or []:
        for part in ([it] if ":" in it else it.split(",")):
            if not part:
                continue
            if ":" in part:
                k, v = part.split(":", 1)
            elif "=" in part:
                k, v = part.split("=", 1)
            else:
                k, v = "all", part
            out[k.strip()] = convert(v)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog=__doc__.split("\n", 2)[2])
    ap.add_argument("--ladder", choices=("quick", "default"), default="default")
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "accuracy_cost"), help="OUTROOT")
    ap.add_argument("--np", type=int, default=2, help="MPI ranks of every run")
    ap.add_argument("--cases", default=None, help="comma list, in run order (default: all of the ladder's)")
    ap.add_argument("--max-points", action="append", default=None,
                    help="N (every case) or CASE=N (repeatable, or comma list): the first N points of a case's ladder")
    ap.add_argument("--extra-args", action="append", default=None,
                    help="CASE:'sphdem options' or all:'...' appended to that case's runs (repeatable), "
                         "e.g. 'hydrostatic:-ts_max_time 0.1'")
    ap.add_argument("--budget-min", type=float, default=None, help="wall-clock budget of the study [min] (quick 10, default 120)")
    ap.add_argument("--doc", default=os.path.join(ROOT, "doc", "reports", "accuracy-cost.md"))
    ap.add_argument("--fig-dir", default=os.path.join(ROOT, "doc", "figures"))
    ap.add_argument("--from-results", action="store_true", help="only regenerate the doc and figures from OUTROOT/results.json")
    ap.add_argument("--notes", default=None, help="a markdown file appended to the doc (none by default)")
    a = ap.parse_args()
    if a.budget_min is None:
        a.budget_min = 10.0 if a.ladder == "quick" else 120.0
    ladder_cases = [c for c in ALL_CASES if ladders(a.ladder)[c]]
    a.cases = [c.strip() for c in a.cases.split(",")] if a.cases else ladder_cases
    bad = [c for c in a.cases if c not in ALL_CASES]
    if bad:
        raise SystemExit(f"--cases: unknown {','.join(bad)} (known: {','.join(ALL_CASES)})")
    a.max_points = parse_kv_list(a.max_points, int)
    a.extra = parse_kv_list(a.extra_args, shlex.split)
    for k in list(a.max_points) + list(a.extra):
        if k != "all" and k not in ALL_CASES:
            raise SystemExit(f"unknown case {k} in --max-points/--extra-args")

    if a.from_results:
        with open(os.path.join(a.out, "results.json")) as f:
            d = json.load(f)
        meta, results = d["meta"], d["results"]
        shown = [c for c in a.cases if any(r["case"] == c for r in results)]
    else:
        meta, results = run_study(a)
        shown = a.cases
    lad = meta["ladder"]
    full = [c for c in ALL_CASES if ladders(lad)[c]]
    missing = [c for c in full if c not in shown]
    notes = []
    if missing:
        names = [CASE_TITLE[c].lower() for c in missing]
        notes.append(f"Only the {', '.join(CASE_TITLE[c].lower() for c in shown)} in this file; the "
                     f"{', '.join(names)} {'is' if len(names) == 1 else 'are'} pending the full run: "
                     f"`bash job_scripts/accuracy_cost.sh {lad}`.")
        if lad == "quick":
            notes.append("The full study, `bash job_scripts/accuracy_cost.sh default` (at most 2 hours on 2 cores), "
                         "adds finer points, longer runs and the rising block.")
    mp = {k: v for k, v in (meta.get("max_points") or {}).items() if k == "all" or k in shown}
    ea = {k: v for k, v in (meta.get("extra_args") or {}).items() if v and (k == "all" or k in shown)}
    meta = dict(meta, max_points=mp, extra_args=ea)
    if meta.get("max_points"):
        notes.append("Points per case limited to the first " + ", ".join(
            f"{v} ({'every case' if k == 'all' else k})" for k, v in meta["max_points"].items()) + ".")
    if any(meta.get("extra_args", {}).values()):
        notes.append("Runs with extra options (below): not the ladder's settings.")
    write_doc(meta, results, a.doc, a.fig_dir, shown, " ".join(notes), a.notes)
    return 0


if __name__ == "__main__":
    sys.exit(main())
