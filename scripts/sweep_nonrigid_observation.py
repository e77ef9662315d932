#!/usr/bin/env python3
"""The committed sweep of nonrigid.unified's observation (issue 20): how the fused field is sampled
(sample_coverage) and its voxel, on the tuning scenes sit_chair_tune and fold_arms_tune only (the
ci, full and held-out scenes are never tuned on), one kinsim run per setting over both scenes, the
table written to reports/sweeps/nonrigid_observation.md.

    scripts/sweep_nonrigid_observation.py [--kinsim build/kinsim] [--seeds 2]
"""
import os
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from sweep_nonrigid import kinsim_run, sweep_args  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENES = ["sit_chair_tune", "fold_arms_tune"]
# (label, --set overrides)
SETTINGS = [
    ("coverage 1 (all eight corners)", {"sample_coverage": 1}),
    ("coverage 0.5", {"sample_coverage": 0.5}),
    ("coverage 0.25", {"sample_coverage": 0.25}),
    ("coverage 0.5, 1.5 cm voxels", {"sample_coverage": 0.5, "voxel_m": 0.015}),
    ("coverage 0.5, 2 cm voxels, 4 cm band", {"sample_coverage": 0.5, "voxel_m": 0.02, "truncation_m": 0.04}),
]
KEYS = ["vertex_error_m", "lost_frames", "self_intersection_count"]


def run(kinsim, seeds, overrides, out):
    results = kinsim_run(kinsim, SCENES, seeds, overrides, out)
    return {s: [r["metrics"] for r in results if r["scenario"] == s] for s in SCENES}


def cell(runs, key, fmt):
    return " / ".join(fmt % m[key] for m in runs)


def main():
    args = sweep_args(__doc__)
    rows = []
    for label, overrides in SETTINGS:
        with tempfile.TemporaryDirectory() as out:
            rows.append((label, run(args.kinsim, args.seeds, overrides, out)))
        print(label, file=sys.stderr)
    mean = lambda runs: sum(m["vertex_error_m"] for s in SCENES for m in runs[s]) / sum(len(runs[s]) for s in SCENES)
    best = min(rows, key=lambda r: mean(r[1]))[0]
    lines = ["# nonrigid.unified: sampling the observation", "",
             f"`scripts/sweep_nonrigid_observation.py --seeds {args.seeds}` on the tuning scenes `sit_chair_tune` and "
             "`fold_arms_tune` (never the ci, full or held-out scenes), the other options at their defaults; one value per "
             "seed. With ten Kinects a fifth of each sensor's pixels survive the interference, and asking all eight corners "
             "of a cell to be observed leaves most of the surface without a value.", "",
             "| setting | sit_chair_tune vertex_error_m | lost_frames | fold_arms_tune vertex_error_m | lost_frames | "
             "self_intersection_count (sit, then fold) |", "|---|---|---|---|---|---|"]
    for label, runs in rows:
        mark = " **(chosen)**" if label == best else ""
        sit, fold = runs["sit_chair_tune"], runs["fold_arms_tune"]
        lines.append(f"| {label}{mark} | {cell(sit, 'vertex_error_m', '%.4f')} | {cell(sit, 'lost_frames', '%.0f')} | "
                     f"{cell(fold, 'vertex_error_m', '%.4f')} | {cell(fold, 'lost_frames', '%.0f')} | "
                     f"{cell(sit + fold, 'self_intersection_count', '%.1f')} |")
    lines += ["", f"Chosen: the lowest mean vertex error over both scenes and seeds, {best}.", ""]
    with open(os.path.join(ROOT, "reports", "sweeps", "nonrigid_observation.md"), "w") as f:
        f.write("\n".join(lines))


if __name__ == "__main__":
    main()
