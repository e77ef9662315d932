#!/usr/bin/env python3
"""The committed weight sweep of nonrigid.unified (issue 20): E_reg's weight and the reach term's on the
tuning scene fold_arms_tune only (the ci and full scenes are never tuned on), one kinsim run per
setting, the table written to reports/sweeps/nonrigid_weights.md (its later sections, from the first "## ", are
kept as they are: the rounds and carving comparisons, measured by hand).

    scripts/sweep_nonrigid.py [--kinsim build/kinsim] [--seeds 2]
"""
import argparse
import itertools
import json
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
W_REG = [10, 30]
W_REACH = [0, 0.3, 1, 3]
KEYS = ["vertex_error_m", "vertex_error_p95_m", "lost_frames", "penetration_count"]


def sweep_args(doc):
    """A sweep's command line: --kinsim (the binary) and --seeds."""
    ap = argparse.ArgumentParser(description=doc.splitlines()[0])
    ap.add_argument("--kinsim", default=os.path.join(ROOT, "build", "kinsim"))
    ap.add_argument("--seeds", type=int, default=2)
    return ap.parse_args()


def kinsim_run(kinsim, scenes, seeds, overrides, out, variant="nonrigid.unified"):
    """One `kinsim run` of `variant` on `scenes` with `overrides` (option -> value) in `out`; its results."""
    suite = os.path.join(out, "suite.yaml")
    with open(suite, "w") as f:
        f.write("name: sweep\nscenarios: [%s]\n" % ", ".join(scenes))
    sets = []
    for k, v in overrides.items():
        sets += ["--set", f"{variant}:{k}={v}"]
    subprocess.run([kinsim, "run", "--suite", suite, "--algorithms", variant, "--seeds", str(seeds), "--no-images",
                    *sets, "--out", out], check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return json.load(open(os.path.join(out, "report.json")))["results"]


def run(kinsim, seeds, w_reg, w_reach, out):
    results = kinsim_run(kinsim, ["fold_arms_tune"], seeds, {"w_reg": w_reg, "w_reach": w_reach}, out)
    return {k: sum(r["metrics"][k] for r in results) / len(results) for k in KEYS}


def main():
    args = sweep_args(__doc__)
    rows = []
    for w_reg, w_reach in itertools.product(W_REG, W_REACH):
        with tempfile.TemporaryDirectory() as out:
            m = run(args.kinsim, args.seeds, w_reg, w_reach, out)
        rows.append((w_reg, w_reach, m))
        print(w_reg, w_reach, m, file=sys.stderr)
    best = min(rows, key=lambda r: r[2]["vertex_error_m"])
    lines = ["# nonrigid.unified: the weight sweep", "",
             f"`scripts/sweep_nonrigid.py --seeds {args.seeds}` on `fold_arms_tune` (the tuning scene; never fold_arms_ci or "
             "fold_arms), w_dns = 100, w_rot = 1, the other options at their defaults. Means over the seeds.", "",
             "| w_reg | w_reach | vertex_error_m | vertex_error_p95_m | lost_frames | penetration_count |",
             "|---|---|---|---|---|---|"]
    for w_reg, w_reach, m in rows:
        mark = " **(chosen)**" if (w_reg, w_reach) == best[:2] else ""
        lines.append(f"| {w_reg}{mark} | {w_reach} | {m['vertex_error_m']:.4f} | {m['vertex_error_p95_m']:.4f} | "
                     f"{m['lost_frames']:.1f} | {m['penetration_count']:.1f} |")
    lines += ["", f"Chosen: the lowest mean vertex error, w_reg = {best[0]}, w_reach = {best[1]}.", ""]
    path = os.path.join(ROOT, "reports", "sweeps", "nonrigid_weights.md")
    kept = ""
    if os.path.exists(path):
        old = open(path).read()
        if "\n## " in old:
            kept = old[old.index("\n## ") + 1:]
    with open(path, "w") as f:
        f.write("\n".join(lines) + ("\n" + kept if kept else ""))


if __name__ == "__main__":
    main()
