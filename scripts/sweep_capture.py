#!/usr/bin/env python3
"""The committed sweep of capture.dou_fuchs's models (issue 20): how much splat weight a marching cube of a
reference model needs (model_min_weight), and which of a person's segment points are fused (max_offset_m,
max_residual_m), on the tuning scene capture_tune only (never the ci, full or held-out scenes), one kinsim run per
setting, the table written to reports/sweeps/capture_models.md.

    scripts/sweep_capture.py [--kinsim build/kinsim] [--seeds 2]
"""
import os
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from sweep_nonrigid import kinsim_run, sweep_args  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENE = "capture_tune"
# (label, --set overrides): the weight first (the frame's model and the accumulated one alike), then the filters.
SETTINGS = [("min_weight %g" % w, {"model_min_weight": w}) for w in (1, 2, 4, 8, 16)] + [
    ("max_residual %g cm" % (100 * r), {"max_residual_m": r}) for r in (0.0025, 0.005, 0.01, 0.03)] + [
    ("max_offset %g cm" % (100 * o), {"max_offset_m": o}) for o in (0.005, 0.01, 0.02)]
KEYS = ["frame_model_fscore_2cm", "frame_model_recall_2cm", "model_fscore_2cm", "model_precision_2cm", "model_recall_2cm",
        "model_fscore_gain"]


def main():
    args = sweep_args(__doc__)
    rows = []
    for label, overrides in SETTINGS:
        with tempfile.TemporaryDirectory() as out:
            results = kinsim_run(args.kinsim, [SCENE], args.seeds, overrides, out, variant="capture.dou_fuchs")
        rows.append((label, {k: sum(r["metrics"][k] for r in results) / len(results) for k in KEYS}))
        print(label, rows[-1][1], file=sys.stderr)
    # What both models share (the marching cubes' weight, the offset filter) is chosen for the single-frame model,
    # the baseline accumulation is measured against (the accumulated model, with many frames' weight, would favour
    # ever heavier thresholds); the residual filter, the accumulated model's alone, for it.
    pick = lambda prefix, key: max((r for r in rows if r[0].startswith(prefix)), key=lambda r: r[1][key])[0]
    chosen = {pick("min_weight", "frame_model_fscore_2cm"), pick("max_residual", "model_fscore_2cm"),
              pick("max_offset", "frame_model_fscore_2cm")}
    lines = ["# capture.dou_fuchs: the reference models", "",
             f"`scripts/sweep_capture.py --seeds {args.seeds}` on the tuning scene `capture_tune` (ten Kinects, statistical "
             "noise with interference; never the ci, full or held-out scenes), one option changed from the defaults per "
             "row; means over the seeds. The frame's model is the person's segment of the last frame fused alone, the "
             "model the segments of every frame deformed back and fused into the reference; both by the same splats and "
             "the same marching cubes.", "",
             "| setting | frame model F@2cm | its recall | model F@2cm | precision | recall | gain |",
             "|---|---|---|---|---|---|---|"]
    for label, m in rows:
        mark = " **(chosen)**" if label in chosen else ""
        lines.append(f"| {label}{mark} | " + " | ".join("%.4f" % m[k] for k in KEYS) + " |")
    lines += ["", "Chosen: the marching cubes' weight and the offset filter, which both models share, by the single-frame "
              "model's F-score (a heavier threshold only favours the accumulated model, whose voxels carry many frames' "
              "weight: at 16 the single frame keeps a third of the surface); the residual filter, the accumulated model's "
              "alone, by its F-score.", ""]
    with open(os.path.join(ROOT, "reports", "sweeps", "capture_models.md"), "w") as f:
        f.write("\n".join(lines))


if __name__ == "__main__":
    main()
