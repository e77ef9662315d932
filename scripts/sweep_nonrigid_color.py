#!/usr/bin/env python3
"""The committed sweep of nonrigid.unified's colour term E_clr (issue 20): its weight w_clr on the
tuning scenes fold_arms_tune and sit_chair_tune only (never the ci, full or held-out scenes), one
kinsim run per setting and scene, the table written to reports/sweeps/nonrigid_color.md. w_clr = 0
is nonrigid.unified.no_color.

    scripts/sweep_nonrigid_color.py [--kinsim build/kinsim] [--seeds 2]
"""
import os
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from sweep_nonrigid import ROOT, kinsim_run, sweep_args  # noqa: E402

W_CLR = [0, 0.3, 1, 3, 10, 30, 100]
SCENES = ["fold_arms_tune", "sit_chair_tune"]
KEYS = ["vertex_error_m", "vertex_error_p95_m", "lost_frames"]


def main():
    args = sweep_args(__doc__)
    rows = []
    for w in W_CLR:
        per_scene = {}
        for scene in SCENES:
            with tempfile.TemporaryDirectory() as out:
                results = kinsim_run(args.kinsim, [scene], args.seeds, {"w_clr": w}, out)
            per_scene[scene] = {k: [r["metrics"][k] for r in results] for k in KEYS}
        rows.append((w, per_scene))
        print(w, per_scene, file=sys.stderr)

    def mean_error(row):
        values = [v for s in SCENES for v in row[1][s]["vertex_error_m"]]
        return sum(values) / len(values)

    best = min(rows, key=mean_error)
    head = " | ".join(f"{s} vertex_error_m | p95 | lost_frames" for s in SCENES)
    lines = ["# nonrigid.unified: the colour term's weight", "",
             f"`scripts/sweep_nonrigid_color.py --seeds {args.seeds}` on the tuning scenes {' and '.join(f'`{s}`' for s in SCENES)} "
             "(never the ci, full or held-out scenes; the people in clothes: skin, shirt, trousers and shoes of four colours), "
             "the other options at their defaults; one value per seed, mm. w_clr = 0 is `nonrigid.unified.no_color`.", "",
             f"| w_clr | {head} | mean |", "|---|" + "---|---|---|" * len(SCENES) + "---|"]
    for row in rows:
        w, per_scene = row
        cells = []
        for s in SCENES:
            m = per_scene[s]
            cells += [" / ".join(f"{1000 * v:.1f}" for v in m["vertex_error_m"]),
                      " / ".join(f"{1000 * v:.1f}" for v in m["vertex_error_p95_m"]),
                      " / ".join(f"{v:g}" for v in m["lost_frames"])]
        mark = " **(chosen)**" if w == best[0] else ""
        lines.append(f"| {w}{mark} | " + " | ".join(cells) + f" | {1000 * mean_error(row):.1f} |")
    lines += ["", f"Chosen: the lowest mean vertex error over both scenes and seeds, w_clr = {best[0]}.", ""]
    with open(os.path.join(ROOT, "reports", "sweeps", "nonrigid_color.md"), "w") as f:
        f.write("\n".join(lines))


if __name__ == "__main__":
    main()
