"""Run every benchmark and regenerate ``docs/performance.md``.

Usage::

    python benchmarks/run_all.py                 # full run (about 10 minutes on 2 cores), writes docs/performance.md
    python benchmarks/run_all.py --quick --output /tmp/perf.md --no-dsmc   # smoke run (tests)

Each benchmark script (``bench_engine.py``, ``bench_transport.py``, ``bench_startup.py``,
``bench_scale.py``, ``bench_radial.py`` and the existing ``bench_dsmc.py``) runs in its own fresh Python process and
writes its figures to JSON; this script collects them, records the machine (cores, numpy, BLAS) and
the load average before and after each script, and writes the Markdown page.

This module also holds the small timing helpers the benchmark scripts share (:func:`timed`,
:func:`fresh_process_times`, :func:`profile_top`, :func:`machine_info`, :func:`record`).  Every
figure is a median over repeated runs, because the machine may be shared with other jobs: the load
average next to each section says how busy it was.
"""
import argparse
import cProfile
import io
import json
import os
import platform
import pstats
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
SCRIPTS = ("bench_converged.py", "bench_engine.py", "bench_transport.py", "bench_startup.py", "bench_scale.py",
           "bench_radial.py", "bench_dense.py")


# ---------------------------------------------------------------------------------------------
# shared helpers
# ---------------------------------------------------------------------------------------------
def repo_env():
    """Environment for child processes: the working tree first on PYTHONPATH, one BLAS thread pool as usual."""
    env = dict(os.environ)
    env["PYTHONPATH"] = REPO + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    return env


def loadavg():
    try:
        return [round(x, 2) for x in os.getloadavg()]
    except OSError:  # pragma: no cover - not on Unix
        return None


def summarise(times):
    """Median, min, max and the raw list of wall times [s]."""
    return {"median_s": statistics.median(times), "min_s": min(times), "max_s": max(times), "runs": len(times),
            "times_s": [round(t, 6) for t in times]}


def timed(fn, repeat, setup=None, warmup=0):
    """Wall times of ``fn()`` over ``repeat`` runs (``setup()`` before each, untimed); summarised."""
    for _ in range(warmup):
        if setup is not None:
            setup()
        fn()
    times = []
    for _ in range(repeat):
        if setup is not None:
            setup()
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return summarise(times)


def fresh_process_times(code, repeat, marker="__T__"):
    """Run ``python -c code`` ``repeat`` times; ``code`` prints ``marker <seconds>`` for the part it times.

    Returns (summary of the in-process timings, summary of whole-process wall times, last stdout).
    """
    inner, outer, out = [], [], ""
    for _ in range(repeat):
        t0 = time.perf_counter()
        proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=repo_env(), cwd=REPO)
        outer.append(time.perf_counter() - t0)
        if proc.returncode != 0:
            raise RuntimeError(f"child failed:\n{proc.stdout}\n{proc.stderr}")
        out = proc.stdout
        vals = [float(line.split()[1]) for line in out.splitlines() if line.startswith(marker)]
        inner.append(vals[0] if vals else float("nan"))
    return summarise(inner), summarise(outer), out


def profile_top(fn, n=6, cumulative_of=()):
    """cProfile ``fn()`` once; the ``n`` functions with the largest own time, with their share of the total.

    ``cumulative_of``: function names whose cumulative time (and share) is reported as well.
    """
    prof = cProfile.Profile()
    prof.enable()
    fn()
    prof.disable()
    st = pstats.Stats(prof, stream=io.StringIO())
    total = st.total_tt
    rows = []
    for (filename, line, func), (cc, nc, tt, ct, callers) in st.stats.items():
        short = filename
        for prefix in (REPO + os.sep, os.path.dirname(os.__file__) + os.sep):
            if short.startswith(prefix):
                short = short[len(prefix):]
        short = short.replace("site-packages" + os.sep, "")
        rows.append({"function": f"{short}:{line}({func})" if line else func, "calls": nc, "tottime_s": tt,
                     "cumtime_s": ct, "share": tt / total if total else 0.0})
    rows.sort(key=lambda r: -r["tottime_s"])
    cum = {}
    for r in rows:
        name = r["function"].rsplit("(", 1)[-1].rstrip(")")
        if name in cumulative_of and r["cumtime_s"] > cum.get(name, {}).get("cumtime_s", -1):
            cum[name] = {"function": r["function"], "calls": r["calls"], "cumtime_s": r["cumtime_s"],
                         "share": r["cumtime_s"] / total if total else 0.0}
    return {"total_s": total, "top": rows[:n], "cumulative": cum}


def record(label, timing, target_s=None, target=None, baseline=None, ratio_target=None, dominant=None, **extra):
    """One measured figure: a timing summary with its target and, optionally, a baseline ratio."""
    rec = {"label": label, **timing}
    if target_s is not None:
        rec["target_s"] = target_s
        rec["met"] = bool(timing["median_s"] < target_s)
    if target is not None:
        rec["target"] = target
    if baseline is not None:
        rec["baseline_label"] = baseline["label"]
        rec["baseline_s"] = baseline["median_s"]
        rec["ratio"] = timing["median_s"] / baseline["median_s"]
        if ratio_target is not None:
            rec["ratio_target"] = ratio_target
            rec["met"] = bool(rec["ratio"] <= ratio_target)
    if dominant is not None:
        rec["dominant"] = dominant
    rec.update(extra)
    return rec


def blas_info():
    """BLAS/LAPACK that numpy was built against (numpy.show_config), and threadpoolctl's view if installed."""
    import numpy as np

    info = {}
    try:
        cfg = np.show_config(mode="dicts")
        deps = cfg.get("Build Dependencies", {})
        for key in ("blas", "lapack"):
            d = deps.get(key, {})
            info[key] = " ".join(str(d.get(k, "")) for k in ("name", "version")).strip()
    except Exception:  # numpy < 2: show_config prints only
        buf = io.StringIO()
        try:
            from contextlib import redirect_stdout

            with redirect_stdout(buf):
                np.show_config()
            info["show_config"] = buf.getvalue()[:500]
        except Exception:
            pass
    try:
        from threadpoolctl import threadpool_info

        info["threadpools"] = [{k: p.get(k) for k in ("internal_api", "version", "num_threads")} for p in threadpool_info()]
    except ImportError:
        info["threadpools"] = "threadpoolctl not installed"
    return info


def machine_info():
    import numpy as np

    info = {"python": platform.python_version(), "numpy": np.__version__, "platform": platform.platform(),
            "machine": platform.machine(), "cpus": os.cpu_count(), "loadavg": loadavg(),
            "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())}
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    info["cpu_model"] = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    for mod in ("scipy", "sympy"):
        try:
            info[mod] = __import__(mod).__version__
        except ImportError:
            info[mod] = None
    info.update(blas_info())
    try:  # the library version measured: commit, and whether granular_transport/ had uncommitted edits
        rev = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, cwd=REPO)
        dirty = subprocess.run(["git", "status", "--porcelain", "--", "granular_transport"], capture_output=True,
                               text=True, cwd=REPO)
        if rev.returncode == 0:
            info["commit"] = rev.stdout.strip() + (" (+ uncommitted edits in granular_transport/)"
                                                   if dirty.stdout.strip() else "")
    except OSError:
        pass
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        if os.environ.get(var):
            info[var] = os.environ[var]
    return info


def bench_main(name, description, run, argv):
    """Common command line of the benchmark scripts: ``--quick``, ``--json PATH``, ``--no-profile``."""
    p = argparse.ArgumentParser(description=description)
    p.add_argument("--quick", action="store_true", help="small sizes and few repeats (smoke test)")
    p.add_argument("--json", default=None, help="write the figures to this JSON file")
    p.add_argument("--no-profile", action="store_true", help="skip the cProfile runs")
    args = p.parse_args(argv)
    before = loadavg()
    t0 = time.perf_counter()
    returned = run(quick=args.quick, profile=not args.no_profile)
    results, profiles = returned[:2]
    out = {"script": name, "quick": args.quick, "results": results, "profiles": profiles,
           "loadavg_before": before, "loadavg_after": loadavg(), "wall_time_s": time.perf_counter() - t0,
           "machine": machine_info()}
    if len(returned) > 2:  # extra data of the script, e.g. "notes" (Markdown shown under its table)
        out.update(returned[2])
    for key, rec in results.items():
        line = f"{key}: {rec['median_s']:.4g} s (median of {rec['runs']})"
        if "ratio" in rec:
            line += f", {rec['ratio']:.3g}x {rec['baseline_label']}"
        if "met" in rec:
            line += "  [target met]" if rec["met"] else "  [TARGET MISSED]"
        print(line, flush=True)
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(out, fh, indent=2, default=float)
    return out


# ---------------------------------------------------------------------------------------------
# the page
# ---------------------------------------------------------------------------------------------
def _fmt_s(x):
    if x is None:
        return ""
    if x >= 100:
        return f"{x:.0f} s"
    if x >= 1:
        return f"{x:.2f} s"
    if x >= 1e-3:
        return f"{x * 1e3:.3g} ms"
    return f"{x * 1e6:.3g} µs"


def _target_text(rec):
    if "ratio_target" in rec:
        return f"≤ {rec['ratio_target']:g}× baseline"
    if "target_s" in rec:
        t = rec["target_s"]
        return f"< {t:g} s" if t >= 1 else f"< {t * 1e3:g} ms"
    return rec.get("target", "–")


def _status(rec):
    if "met" not in rec:
        return "–"
    return "met" if rec["met"] else "**missed**"


def _table(results, keys=None):
    lines = ["| measurement | median | min … max (runs) | baseline (same run) | ratio | target | status |",
             "|---|---|---|---|---|---|---|"]
    for key in keys or results:
        if key not in results:
            continue
        r = results[key]
        base = f"{r['baseline_label']}: {_fmt_s(r['baseline_s'])}" if "baseline_s" in r else "–"
        ratio = f"{r['ratio']:.3g}×" if "ratio" in r else "–"
        lines.append(f"| {r['label']} | {_fmt_s(r['median_s'])} | {_fmt_s(r['min_s'])} … {_fmt_s(r['max_s'])} "
                     f"({r['runs']}) | {base} | {ratio} | {_target_text(r)} | {_status(r)} |")
    return "\n".join(lines)


def _profiles(profiles):
    out = []
    for key, prof in profiles.items():
        out.append(f"*cProfile of {key}* (one run, total {_fmt_s(prof['total_s'])} under the profiler, whose "
                   "per-call overhead inflates code made of many small Python calls; sorted by own time):\n")
        out.append("| function | calls | own time | share | cumulative |")
        out.append("|---|---|---|---|---|")
        for row in prof["top"]:
            fn = row["function"].replace("|", "\\|").replace("<", "&lt;").replace(">", "&gt;")
            out.append(f"| `{fn}` | {row['calls']} | {_fmt_s(row['tottime_s'])} | {100 * row['share']:.0f}% "
                       f"| {_fmt_s(row['cumtime_s'])} |")
        if prof.get("cumulative"):
            out.append("")
            out.append("Cumulative time (the call and everything below it): " + "; ".join(
                f"`{_short(c['function'])}` {_fmt_s(c['cumtime_s'])} ({100 * c['share']:.0f}%, {c['calls']} calls)"
                for c in prof["cumulative"].values()) + ".")
        out.append("")
    return "\n".join(out)


def _short(function):
    """``granular_transport/hcs.py:120(newton_step)`` -> ``hcs.newton_step``."""
    if function.startswith("<built-in method "):
        return function[len("<built-in method "):].rstrip(">").rsplit(".", 1)[-1]
    if function.startswith("<method "):
        return function[len("<method "):].rstrip(">").replace("'", "")
    head, _, name = function.rpartition("(")
    mod = os.path.basename(head.rsplit(":", 1)[0]).replace(".py", "")
    return f"{mod}.{name.rstrip(')')}" if mod and not mod.startswith("<") else function


def _dominant(results, profiles):
    lines = []
    for r in results.values():
        if r.get("dominant"):
            line = f"- **{r['label'].strip()}**: {r['dominant']}"
            prof = (profiles or {}).get(r.get("profile", ""))
            if prof:
                top = ", ".join(f"`{_short(t['function'])}` {100 * t['share']:.0f}%" for t in prof["top"][:4])
                line += f" *Profile, own time:* {top}."
                if prof.get("cumulative"):
                    cum = ", ".join(f"`{name}` {100 * c['share']:.0f}%" for name, c in prof["cumulative"].items())
                    line += f" *Cumulative:* {cum}."
            lines.append(line)
    return "\n".join(lines)


def _section(data, title, intro):
    if data is None:
        return f"## {title}\n\nNot run.\n"
    parts = [f"## {title}\n", intro.strip() + "\n",
             f"Measured {data.get('machine', {}).get('date', '?')} at commit "
             f"{data.get('machine', {}).get('commit', '?')}; load average (1, 5, 15 min) before / after: "
             f"{data['loadavg_before']} / {data['loadavg_after']}; script wall time {data['wall_time_s']:.0f} s.\n",
             _table(data["results"]) + "\n"]
    extra = data.get("notes")
    if extra:
        parts.append(extra + "\n")
    dom = _dominant(data["results"], data.get("profiles"))
    if dom:
        parts.append("What dominates the cost:\n\n" + dom + "\n")
    if data.get("profiles"):
        parts.append(_profiles(data["profiles"]))
    return "\n".join(parts)


INTROS = {
    "bench_dense.py": """
The dense gas (Enskog, `transport(alpha, phi=...)`): the converged 21 α × 11 φ table with every
dense quantity and its error bound against the dilute 21-α converged table (same run), and 10⁶
(α, φ) points in first Sonine (errors measured against the converged dense values) and converged
against the inline numpy GD99 formulas (`enskog.gd99_first_sonine`, the transcription of MFIX
`GD_99`) with the contact values given.
""",
    "bench_converged.py": """
The converged default (`method="converged"`, the shipped certified series of the radial solution):
10⁶ alpha values with all five quantities and their error bounds against the inline numpy
first-Sonine formulas (same run), one warm scalar call, the 101-row table of the command line as a
whole process against `python -c "import numpy"` (interleaved fresh processes), and, for
comparison, the radial solver run from scratch for a 21-row table.
""",
    "bench_engine.py": """
Collision-moment engine and HCS.  *Exact*: every scalar-family moment R[p, j, k] of
slot 1 (the HCS tables, `collision_moment_exact("scalar", 1, p, j, k, d)`) with p, j, k ≤ 4 and
j, k ≠ 1, d = 3 and d = 2 (80 moments per dimension, p = 0..4), sympy already imported, the exact caches
cleared before each run.  *Float*: `collision_moments("scalar", 1, 10, 10, 10, d)`; "fresh
process" is the first call in a new interpreter (includes loading scipy.special for the Gauss
rules, not the package import), "cache cleared" is in-process after `cache_clear()` of the
moment and quadrature-rule caches, "cached" is the lru_cache hit.  *HCS*: 1000 alpha values in
[0, 1], K = 6 nonlinear, d = 3, tables warm; the full `hcs()` call solves orders 5, 6 and 7 (the
error estimate), `solve(alpha, 6, 3, True)` is the single-order solve.
""",
    "bench_transport.py": """
Transport solver: `transport(alpha, order=8, hcs_order=4, weight=w, method="sonine")` for 1000 alpha
values in [0, 1], d = 3, warm (tables cached).  One call solves the HCS at K = 3, 4, 5 and the
Galerkin systems at (N, K), (N+1, K), (N−1, K), (N, K+1), each a vector N×N system twice (A and B)
and a tensor N×N system once.  The **floor** is the time of `numpy.linalg.solve` on exactly those
systems (random well-conditioned matrices of the same sizes, batch 1000), stacked into one call
per matrix size (3000 systems of 7×7, 6000 of 8×8, 3000 of 9×9); the same 12 solves made as
separate calls (as the library makes them) are shown too.  The single `sonine_galerkin` call (N =
8, K = 4, its own HCS solve included) is compared with its own floor, 3000 solves of 8×8.  "Cold"
is the first call in a fresh interpreter (all tables built), package import excluded.
""",
    "bench_startup.py": """
Start-up: wall time of whole fresh processes, interleaved so that load changes hit
every command alike.  The console script `granular-transport` is timed when it is installed;
otherwise `python -m granular_transport` (the same `cli.main`).
""",
    "bench_radial.py": """
Sonine-free radial solver (`method="radial"`): the 21-point table of all coefficients as
a user runs it (a whole fresh process of the command line, import included), against the same 21
solves made one alpha value at a time on one thread (the unbatched path, measured in the same run).
The table computes, per alpha value and for both resolution levels of the error estimate, the HCS
collision tensor (also at the continuation-path points) and the four transport kernels in one
batched pass (`radial_transport.kernel_sets`: the collision geometry of each speed pair is shared by
all alpha values of a batch of 16 and by both kinds of kernel), on a thread pool over the speeds.
""",
    "bench_scale.py": """
Large tables: 10⁶ alpha values in [0, 1], d = 3, with the
first-Sonine closed forms, against the BDKS formulas of docs/theory.md, "First Sonine approximation" (van Noije–Ernst a2,
ζ* linear in a2, ν_η*, ν_κ*, η*, κ*, μ*) typed into the benchmark as vectorised numpy (they agree
with the library to rounding, see the summary).  Memory of the high-order path
(`transport(alpha, order=12, hcs_order=8, method="sonine")` for 10⁵ alpha values in [0.5, 1]) is measured in a
fresh subprocess: `tracemalloc` peak (numpy reports its buffers to tracemalloc) and the process
`ru_maxrss`.
""",
}


def _reference_text(ref):
    """The sentence on bench_dsmc.py's fixed reference loop (its ns per step at the start and the end of the run)."""
    if not ref:
        return "Reference loop: not measured (numba not installed, or a run from before it existed).\n"
    return (f"Reference loop (`reference_step_ns` in `bench_dsmc.py`: a fixed compiled loop of random reads "
            f"of a 1.2 MB array, the same in every revision, so it measures the machine, not the code): "
            f"{' ns per step at the start, '.join(f'{x:.3f}' for x in ref)} ns per step"
            f"{' at the end' if len(ref) > 1 else ''}. Compare it across runs before comparing their rates.\n")


def _dsmc_section(data):
    if data is None:
        return "## DSMC\n\nNot run (`--no-dsmc`); see `benchmarks/bench_dsmc.py`.\n"
    lines = ["## DSMC\n", "`benchmarks/bench_dsmc.py`, run by this script. Collisions per second of `dsmc.hcs` "
             "(α = 0.5, medians and best of its repeats, burn-in and sampling included; the status is the median's) with the numpy rounds (target "
             "≥ 10⁶/s wall) and the compiled loop (numba) on one thread (target ≥ 10⁷ per CPU second) and on "
             "all cores, all in the same run; the numpy rate is the baseline of the ratio. Then the Green–Kubo "
             "runs of `dsmc.transport` on one thread (target ≥ 10⁷ collisions per CPU second), and the wall "
             "time to a2 at α = 0.5, d = 3 with a standard error ≤ 0.001 (target < 1 min).\n",
             f"Load average before / after: {data.get('loadavg_before')} / {data.get('loadavg_after')}.\n",
             _reference_text(data.get("reference_ns")),
             "| backend | threads | d | particles | replicas | collisions/s (wall) | per CPU second | best per CPU "
             "second | ratio to numpy | target | status |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    rows = data.get("throughput", [])
    base = {(r["dim"], r["particles"]): r["collisions_per_second"] for r in rows if r.get("backend") == "numpy"}
    for r in rows:
        backend = r.get("backend", "numpy")
        one = backend == "numba" and r.get("workers") == 1
        if backend == "numpy":
            target, ok = "≥ 1e6 (wall)", r["collisions_per_second"] >= 1e6
        elif one:
            target, ok = "≥ 1e7 (per CPU s)", r["collisions_per_cpu_second"] >= 1e7
        else:
            target, ok = "–", None
        status = "–" if ok is None else ("met" if ok else "**missed**")
        if ok is not None and r["particles"] < 10000:
            status += " (small N, not in the target)"
        b = base.get((r["dim"], r["particles"]))
        ratio = f"{r['collisions_per_second'] / b:.3g}" if (b and backend != "numpy") else "–"
        lines.append(f"| {backend} | {r.get('workers', 1)} | {r['dim']} | {r['particles']} | {r['replicas']} | "
                     f"{r['collisions_per_second']:.3g} | {r.get('collisions_per_cpu_second', float('nan')):.3g} | "
                     f"{r.get('best_per_cpu_second', float('nan')):.3g} | {ratio} | {target} | {status} |")
    gk = data.get("green_kubo") or []
    if gk:
        lines += ["", "Green–Kubo runs (`dsmc.transport`, one thread, 2 replicas, 3000 collisions per particle, "
                  "dt = 0.2/ν0; the CPU time of the collision loop, the analysis not counted):", "",
                  "| settings | d | α | particles | basis K | per CPU second (median) | best | target | status |",
                  "|---|---|---|---|---|---|---|---|---|"]
        for r in gk:
            ok = "met" if r["collisions_per_cpu_second"] >= 1e7 else "**missed**"
            lines.append(f"| {r['settings']} | {r['dim']} | {r['alpha']} | {r['particles']} | {r['basis']} | "
                         f"{r['collisions_per_cpu_second']:.3g} | {r['best']:.3g} | ≥ 1e7 | {ok} |")
    t = data.get("time_to_a2")
    if t:
        ok = "met" if (t["wall_time"] < 60 and t["a2_err"] <= 0.001) else "**missed**"
        lines.append("")
        lines.append(f"Time to a2 = {t['a2']:.5f} ± {t['a2_err']:.5f} (α = {t['alpha']}, d = {t['dim']}): "
                     f"{t['wall_time']:.1f} s including the pilot run (target < 60 s): {ok}.")
    return "\n".join(lines) + "\n"


def _summary(all_data):
    lines = ["| measurement | median | ratio | target | status | note |", "|---|---|---|---|---|---|"]
    for name in SCRIPTS:
        data = all_data.get(name)
        if not data:
            continue
        for r in data["results"].values():
            if "met" not in r and "ratio" not in r and not r.get("in_summary"):
                continue
            ratio = f"{r['ratio']:.3g}× {r['baseline_label']}" if "ratio" in r else "–"
            note = r.get("note") or r.get("memory", "")
            lines.append(f"| {r['label']} | {_fmt_s(r['median_s'])} | {ratio} | {_target_text(r)} | {_status(r)} "
                         f"| {note} |")
    return "\n".join(lines)


def render(all_data, machine, command, dsmc=None):
    m = machine
    blas = m.get("blas") or m.get("show_config", "?")
    parts = [
        "# Performance",
        "",
        "<!-- generated by benchmarks/run_all.py: do not edit by hand; rerun the command below -->",
        "",
        f"Run started {m['date']} with `{command}` (regenerates this page; each section states when it was "
        "measured).  Every figure is the **median** "
        "of repeated runs; ratios compare with a baseline measured in the same run and process.  The machine "
        "is shared with other developers' jobs, so single runs can be slower: the load average is given "
        "with each section, and the min … max spread next to each median.",
        "",
        "## Machine",
        "",
        "| | |",
        "|---|---|",
        f"| CPU | {m.get('cpu_model', m.get('machine'))}, {m['cpus']} logical cores |",
        f"| OS | {m['platform']} |",
        f"| Python | {m['python']} |",
        f"| numpy / scipy / sympy | {m['numpy']} / {m.get('scipy')} / {m.get('sympy')} |",
        f"| BLAS / LAPACK (numpy.show_config) | {blas} / {m.get('lapack', '?')} |",
        f"| thread pools (threadpoolctl) | {m.get('threadpools')} |",
        f"| load average at start (1, 5, 15 min) | {m['loadavg']} |",
        f"| library commit at start | {m.get('commit', '?')} |",
        "",
        "## Summary",
        "",
        _summary(all_data),
        "",
    ]
    for name in SCRIPTS:
        title = {"bench_converged.py": "Converged default", "bench_engine.py": "Engine and HCS", "bench_transport.py": "Transport solver",
                 "bench_startup.py": "Start-up", "bench_scale.py": "Large tables and memory",
                 "bench_radial.py": "Sonine-free radial solver", "bench_dense.py": "Dense gas (Enskog)"}[name]
        parts.append(_section(all_data.get(name), f"{title} (`benchmarks/{name}`)", INTROS[name]))
    parts.append(_dsmc_section(dsmc))
    return "\n".join(parts).rstrip() + "\n"


def run_script(name, quick, profile, extra=()):
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "out.json")
        cmd = [sys.executable, os.path.join(HERE, name), "--json", path, *extra]
        if quick:
            cmd.append("--quick")
        if not profile:
            cmd.append("--no-profile")
        before = loadavg()
        print(f"== {name}", flush=True)
        proc = subprocess.run(cmd, env=repo_env(), cwd=REPO)
        if not os.path.exists(path):
            print(f"{name} failed (exit {proc.returncode})", file=sys.stderr)
            return None
        with open(path) as fh:
            data = json.load(fh)
        data.setdefault("loadavg_before", before)
        data.setdefault("loadavg_after", loadavg())
        return data


def run_dsmc():
    """Figures of ``bench_dsmc.py`` (its --json), with the load average before and after; None if it failed."""
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "dsmc.json")
        before = loadavg()
        print("== bench_dsmc.py", flush=True)
        subprocess.run([sys.executable, os.path.join(HERE, "bench_dsmc.py"), "--json", path], env=repo_env(),
                       cwd=REPO)
        if not os.path.exists(path):
            return None
        with open(path) as fh:
            dsmc = json.load(fh)
        dsmc["loadavg_before"], dsmc["loadavg_after"] = before, loadavg()
        return dsmc


def replace_dsmc_section(path, section):
    """Put ``section`` in place of the page's "## DSMC" section (up to the comparison block or the end)."""
    with open(path, encoding="utf-8") as fh:
        old = fh.read()
    start = old.index("## DSMC\n")
    end = old.find("<!-- BEGIN comparison with an earlier revision", start)
    end = len(old) if end < 0 else end
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(old[:start] + section.rstrip("\n") + "\n\n" + old[end:])


def write_page(path, page):
    """Write the page, keeping the block that ``benchmarks/compare_revisions.py`` writes into it."""
    begin, end = "<!-- BEGIN comparison with an earlier revision", "<!-- END comparison with an earlier revision -->"
    if os.path.exists(path):
        with open(path, encoding="utf-8") as fh:
            old = fh.read()
        if begin in old and end in old:
            page = page.rstrip("\n") + "\n\n" + old[old.index(begin):old.index(end) + len(end)] + "\n"
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(page)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="small sizes (smoke test); do not overwrite the docs")
    p.add_argument("--output", default=None, help="Markdown file to write (default docs/performance.md)")
    p.add_argument("--json", default=None, help="also write all figures to this JSON file")
    p.add_argument("--no-dsmc", action="store_true", help="skip benchmarks/bench_dsmc.py")
    p.add_argument("--no-profile", action="store_true", help="skip the cProfile runs")
    p.add_argument("--render", default=None, metavar="JSON",
                   help="only rewrite the page from the JSON of an earlier run (--json), measuring nothing")
    p.add_argument("--reuse", default=None, metavar="JSON",
                   help="with --only: take the other sections (and DSMC, unless it is run) from this earlier --json")
    p.add_argument("--only", default=None, help="comma-separated subset of the scripts (e.g. bench_startup.py)")
    p.add_argument("--dsmc-only", action="store_true",
                   help="run only bench_dsmc.py and replace only the DSMC section of the existing page")
    args = p.parse_args(argv)
    output = args.output or (None if args.quick else os.path.join(REPO, "docs", "performance.md"))
    if args.render:
        with open(args.render) as fh:
            saved = json.load(fh)
        page = render(saved["benchmarks"], saved["machine"], saved.get("command", "python benchmarks/run_all.py"),
                      saved.get("dsmc"))
        write_page(output, page)
        print(f"wrote {output}", flush=True)
        return 0
    if args.dsmc_only:
        if not os.path.exists(output):
            p.error(f"--output {output}: no such file (--dsmc-only replaces the DSMC section of an existing page)")
        with open(output, encoding="utf-8") as fh:
            if "## DSMC\n" not in fh.read():
                p.error(f"--output {output}: the page has no '## DSMC' section to replace")
        dsmc = run_dsmc()
        replace_dsmc_section(output, _dsmc_section(dsmc))
        print(f"wrote the DSMC section of {output}", flush=True)
        return 0 if dsmc is not None else 1
    machine = machine_info()
    print("machine:", machine, flush=True)
    scripts = [s for s in SCRIPTS if not args.only or s in args.only.split(",")]
    all_data = {s: run_script(s, args.quick, not args.no_profile) for s in scripts}
    saved = None
    if args.reuse:
        with open(args.reuse) as fh:
            saved = json.load(fh)
        all_data = {s: all_data[s] if s in all_data else saved["benchmarks"].get(s) for s in SCRIPTS}
    dsmc = saved.get("dsmc") if (saved and args.no_dsmc) else None
    if not args.no_dsmc:
        dsmc = run_dsmc()
    command = "python benchmarks/run_all.py" + (" --quick" if args.quick else "")
    if saved:
        machine = dict(saved["machine"], loadavg=saved["machine"]["loadavg"])
    page = render(all_data, machine, command, dsmc)
    if output:
        write_page(output, page)
        print(f"wrote {output}", flush=True)
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"machine": machine, "benchmarks": all_data, "dsmc": dsmc, "command": command}, fh, indent=2,
                      default=float)
    failed = [s for s, d in all_data.items() if d is None]
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
