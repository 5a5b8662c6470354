"""Run the same benchmark scripts on an older checkout and on this one, in the same session, and compare.

Usage::

    git worktree add /tmp/old <commit>
    python benchmarks/compare_revisions.py --old /tmp/old [--scripts bench_transport.py,bench_scale.py]

Each script of each checkout runs in its own fresh process with that checkout first on PYTHONPATH
(the two runs alternate script by script, so that a change of load hits both); the figures with the
same key are paired and their ratio new / old printed as a Markdown table, and written into
``docs/performance.md`` between the markers below (``--no-write`` to leave the page alone).
Benchmarks whose definition changed between the checkouts say so in their label.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
BEGIN = "<!-- BEGIN comparison with an earlier revision: benchmarks/compare_revisions.py -->"
END = "<!-- END comparison with an earlier revision -->"


def run(checkout, script, out):
    env = dict(os.environ, PYTHONPATH=checkout)
    proc = subprocess.run([sys.executable, os.path.join(checkout, "benchmarks", script), "--json", out,
                           "--no-profile"], capture_output=True, text=True, env=env, cwd=checkout)
    if proc.returncode != 0:
        raise RuntimeError(f"{checkout}/{script} failed:\n{proc.stdout}\n{proc.stderr}")
    with open(out) as fh:
        return json.load(fh)


def commit(checkout):
    return subprocess.run(["git", "-C", checkout, "rev-parse", "--short", "HEAD"], capture_output=True,
                          text=True).stdout.strip()


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--old", required=True, help="path of the older checkout")
    p.add_argument("--scripts", default="bench_transport.py,bench_scale.py,bench_engine.py")
    p.add_argument("--no-write", action="store_true")
    args = p.parse_args(argv)
    tmp = tempfile.mkdtemp()
    rows = []
    for script in args.scripts.split(","):
        old = run(args.old, script, os.path.join(tmp, "old_" + script + ".json"))
        new = run(REPO, script, os.path.join(tmp, "new_" + script + ".json"))
        for key, rec in new["results"].items():
            if key in old["results"]:
                o = old["results"][key]
                rows.append((script, key, o["label"], rec["label"], o["median_s"], rec["median_s"],
                             old["loadavg_before"], new["loadavg_before"]))
    lines = [BEGIN, "", "## Against an earlier revision", "",
             f"`python benchmarks/compare_revisions.py --old <checkout of {commit(args.old)}>` at {commit(REPO)}: the "
             "same benchmark scripts of both revisions, alternating in one session, medians; ratio = new / old "
             "(below 1.1: not more than 10 % slower).", "",
             "| script | figure | old label | new label | old [s] | new [s] | new / old |", "|---|---|---|---|---|---|---|"]
    for script, key, lo, ln, to, tn, _, _ in rows:
        lines.append(f"| {script} | {key} | {lo} | {ln if ln != lo else '(same)'} | {to:.4g} | {tn:.4g} | "
                     f"{tn / to:.2f} |")
    lines += ["", END]
    text = "\n".join(lines)
    print(text)
    if not args.no_write:
        page_path = os.path.join(REPO, "docs", "performance.md")
        with open(page_path, encoding="utf-8") as fh:
            page = fh.read()
        if BEGIN in page and END in page:
            page = page[:page.index(BEGIN)] + text + page[page.index(END) + len(END):]
        else:
            page = page.rstrip("\n") + "\n\n" + text + "\n"
        with open(page_path, "w", encoding="utf-8") as fh:
            fh.write(page)
    return 0


if __name__ == "__main__":
    sys.exit(main())
