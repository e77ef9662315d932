#!/usr/bin/env python3
"""The committed sweep of skin.histogram (issue 21): its bins per channel and likelihood-ratio
threshold theta on the tuning scenes skin_tune_low and skin_tune_high only (never the scenes it
is reported on), trained as always on the skin_train renders; one kinsim run per setting, the
table written to reports/sweeps/skin_histogram.md. Chosen: the highest Youden index
(TPR - FPR) averaged over both light levels.

    scripts/sweep_skin.py [--kinsim build/kinsim] [--seeds 1]
"""
import itertools
import os
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from sweep_nonrigid import ROOT, kinsim_run, sweep_args  # noqa: E402

BINS = [16, 32, 64]
THETA = [0.5, 1, 2, 4, 8, 16]
SCENES = ["skin_tune_low", "skin_tune_high"]


def main():
    args = sweep_args(__doc__)
    rows = []
    for bins, theta in itertools.product(BINS, THETA):
        with tempfile.TemporaryDirectory() as out:
            results = kinsim_run(args.kinsim, SCENES, args.seeds, {"bins": bins, "theta": theta}, out, "skin.histogram")
        per = {s: [(r["metrics"]["skin_tpr"], r["metrics"]["skin_fpr"]) for r in results if r["scenario"] == s] for s in SCENES}
        j = sum(t - f for s in SCENES for t, f in per[s]) / sum(len(per[s]) for s in SCENES)
        rows.append((bins, theta, per, j))
        print(bins, theta, per, j, file=sys.stderr)
    best = max(rows, key=lambda r: r[3])
    lines = ["# skin.histogram: bins and threshold", "",
             f"`scripts/sweep_skin.py --seeds {args.seeds}` on the tuning scenes {' and '.join(f'`{s}`' for s in SCENES)} "
             "(another room, another skin tone; never the scenes the skin task is reported on), trained on the "
             "`skin_train`, `skin_train_low` and `skin_train_high` renders as always. TPR / FPR per pixel over every frame.", "",
             "| bins | theta | " + " | ".join(f"{s} TPR / FPR" for s in SCENES) + " | mean TPR - FPR |",
             "|---|---|" + "---|" * len(SCENES) + "---|"]
    for bins, theta, per, j in rows:
        mark = " **(chosen)**" if (bins, theta) == best[:2] else ""
        cells = [" ; ".join(f"{t:.3f} / {f:.3f}" for t, f in per[s]) for s in SCENES]
        lines.append(f"| {bins} | {theta}{mark} | " + " | ".join(cells) + f" | {j:.3f} |")
    lines += ["", f"Chosen: bins = {best[0]}, theta = {best[1]} (the highest mean TPR - FPR).", ""]
    os.makedirs(os.path.join(ROOT, "reports", "sweeps"), exist_ok=True)
    with open(os.path.join(ROOT, "reports", "sweeps", "skin_histogram.md"), "w") as f:
        f.write("\n".join(lines))


if __name__ == "__main__":
    main()
