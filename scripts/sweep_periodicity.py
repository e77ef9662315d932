#!/usr/bin/env python3
"""The committed sweep of the periodicity variants (issue 21): the forward-backward check, whether
a periodic point must be on skin at the decision, and the seed's negligible-band share
(periodicity.stft) or the autocorrelation peak (periodicity.autocorr), on the tuning scenes
skin_tune_low and skin_tune_high only (never the scenes they are reported on); one kinsim run
per setting, the table written to reports/sweeps/periodicity.md. Chosen: the highest F1 of
precision and recall over both scenes' decisions (ties: the lower frequency error).

    scripts/sweep_periodicity.py [--kinsim build/kinsim] [--seeds 1]
"""
import itertools
import os
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from sweep_nonrigid import ROOT, kinsim_run, sweep_args  # noqa: E402

GRID = {"on_skin": [1, 0], "max_fb_error_px": [0.5, 1, 2]}
SWEEPS = {"periodicity.stft": ("negligible", [0.3, 0.5]), "periodicity.autocorr": ("min_peak", [0.3, 0.5])}
SCENES = ["skin_tune_low", "skin_tune_high"]


def f1(p, r):
    return 0 if not p or not r else 2 * p * r / (p + r)


def main():
    args = sweep_args(__doc__)
    lines = ["# periodicity: the periodic test's threshold", "",
             f"`scripts/sweep_periodicity.py --seeds {args.seeds}` on the tuning scenes {' and '.join(f'`{s}`' for s in SCENES)} "
             "(another room, another skin tone; never the scenes the task is reported on), the other options at their "
             "defaults. Precision, recall and frequency error (Hz) of the decisions per scene and seed.", ""]
    for variant, (option, values) in SWEEPS.items():
        rows = []
        for on_skin, fb, t in itertools.product(GRID["on_skin"], GRID["max_fb_error_px"], values):
            v = f"on_skin {on_skin}, max_fb_error_px {fb}, {option} {t}"
            with tempfile.TemporaryDirectory() as out:
                results = kinsim_run(args.kinsim, SCENES, args.seeds, {"on_skin": on_skin, "max_fb_error_px": fb, option: t}, out, variant)
            cells = {s: [r["metrics"] for r in results if r["scenario"] == s] for s in SCENES}
            scores = [f1(m["periodic_precision"], m["periodic_recall"]) for s in SCENES for m in cells[s]]
            errors = [m["frequency_error_hz"] for s in SCENES for m in cells[s] if m["frequency_error_hz"] is not None]
            rows.append((v, cells, sum(scores) / len(scores), sum(errors) / len(errors) if errors else float("inf")))
            print(variant, v, rows[-1][2:], file=sys.stderr)
        best = max(rows, key=lambda r: (r[2], -r[3]))
        lines += [f"## `{variant}`", "",
                  "| setting | " + " | ".join(f"{s} precision / recall / Hz" for s in SCENES) + " | mean F1 |",
                  "|---|" + "---|" * len(SCENES) + "---|"]
        fmt = lambda x: "-" if x is None else f"{x:.3f}"
        for v, cells, score, _ in rows:
            mark = " **(chosen)**" if v == best[0] else ""
            row = [" ; ".join(f"{fmt(m['periodic_precision'])} / {fmt(m['periodic_recall'])} / {fmt(m['frequency_error_hz'])}"
                              for m in cells[s]) for s in SCENES]
            lines.append(f"| {v}{mark} | " + " | ".join(row) + f" | {score:.3f} |")
        lines += ["", f"Chosen: {best[0]}.", ""]
    os.makedirs(os.path.join(ROOT, "reports", "sweeps"), exist_ok=True)
    with open(os.path.join(ROOT, "reports", "sweeps", "periodicity.md"), "w") as f:
        f.write("\n".join(lines))


if __name__ == "__main__":
    main()
