#!/usr/bin/env python3
"""Writes scenarios/calib_checkerboard.yaml: seed 001's calibration capture (Sec. 3.1) - a
checkerboard held before one Kinect at 0.8-4 m, across the view at each distance, tilted, and
turned in its plane so that its edges are off the pixel grid; two sweeps, one pose a frame."""
import math
import pathlib
import sys

COLS, ROWS, SQUARE = 7, 5, 0.08  # squares; m. Inner corners 6 x 4; 0.72 x 0.56 m with the margin.
FX = 525.0                       # the Kinect's RGB focal length, px
STEP = 0.10                      # spacing of the board's positions across the view, m


def poses():
    half_w, half_h = (COLS + 2) * SQUARE / 2, (ROWS + 2) * SQUARE / 2
    out = []
    for sweep in range(2):
        for i in range(9):
            z = 0.8 + 0.4 * i
            # The view's half extents at z (less 20 px), less the board's, less 3 % of z.
            rx = z * 300 / FX - half_w - 0.03 * z
            rz = z * 220 / FX - half_h - 0.03 * z
            nx = max(1, min(6, 1 + int(2 * rx / STEP))) if rx > 0 else 1
            nz = max(1, min(5, 1 + int(2 * rz / STEP))) if rz > 0 else 1
            for j in range(nz):
                for k in range(nx):
                    n = len(out)
                    x = 0 if nx == 1 else -rx + 2 * rx * k / (nx - 1)
                    h = 0 if nz == 1 else -rz + 2 * rz * j / (nz - 1)
                    roll = 90 + {0: 12, 1: -12, 2: 0}[(n + sweep) % 3]
                    pitch = (n * 37) % 11 - 5
                    yaw = (15 if n % 4 < 2 else -15) if (n + sweep) % 2 else 0
                    out.append((x, z, 1.0 + h, roll, pitch, yaw))
        # Near the sensor a board square-on cannot bring its corners near the image's edges:
        # turned 35 deg away at the edges (the outer side receding) it reaches further out.
        for z in (0.8, 1.2, 1.6):
            t = math.radians(35)
            rx = (300 / FX - 0.03) * (z + half_w * math.sin(t)) - half_w * math.cos(t)
            rz = (220 / FX - 0.03) * (z + half_h * math.sin(t)) - half_h * math.cos(t)
            for sx, sz in ((-1, 0), (1, 0), (0, -1), (0, 1), (-1, -1), (1, -1), (-1, 1), (1, 1)):
                out.append((sx * rx, z, 1.0 + sz * rz, 90 - 35 * sz, 0, 35 * sx))
    return out


def main():
    path = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else pathlib.Path(__file__).parent.parent / "scenarios" / "calib_checkerboard.yaml")
    p = poses()
    lines = [
        "name: calib_checkerboard",
        f"description: Seed 001's depth calibration by its own procedure (Sec. 3.1, Fig. 7) - a {COLS} x {ROWS} checkerboard "
        f"of {round(SQUARE * 100)} cm squares held before one Kinect at 0.8-4 m, across the view and tilted, one pose a frame "
        "in two sweeps; every calib variant is scored on flat walls the device never saw. Written by scripts/calib_checkerboard.py.",
        "tasks: [calib]",
        "seed: 23",
        f"frames: {len(p)}",
        "fps: 1",
        "sensors:",
        "  - name: k0",
        "    noise: statistical",
        "    pose: {position: [0, 0, 1], look_at: [0, 3, 1]}",
        "    params: {rgb_supersample: 3}  # corners to a fraction of a pixel, as a real camera's area integration gives",
        "objects:",
        "  - name: board",
        "    class: dynamic",
        f"    shape: {{checkerboard: {{squares: [{COLS}, {ROWS}], square_m: {SQUARE}}}}}",
        "    material: {ir_reflectance: 0.8}",
        "    motion:",
        "      keyframes:",
    ]
    for t, (x, y, z, roll, pitch, yaw) in enumerate(p):
        lines.append(f"        - {{t: {t}, position: [{x:.3f}, {y:.3f}, {z:.3f}], rotation: {{rpy_deg: [{roll}, {pitch}, {yaw}]}}}}")
    path.write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
