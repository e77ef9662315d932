#!/usr/bin/env python3
"""Writes scenarios/calib_checkerboard.yaml: seed 001's calibration capture (Sec. 3.1) - a
checkerboard held before one Kinect at 0.8-4 m and swept across the whole view at each
distance, out to the image's edges, tilted, and turned in its plane so that its edges are off
the pixel grid; two sweeps, one pose a frame.

A block of the calibration sees the board only where the board's squares reach it, so each pose
is placed by projecting the board's outline into the RGB image: the board (with its white
margin, which the detector needs) is pushed as far towards each edge and corner of the view as
keeps it EDGE_PX inside the image."""
import math
import pathlib
import sys

COLS, ROWS, SQUARE = 7, 5, 0.08  # squares; m. Inner corners 6 x 4; 0.72 x 0.56 m with the margin.
FX, CX, CY, W, H = 525.0, 319.5, 239.5, 640, 480  # the Kinect's RGB camera (sim/kinect.h)
RGB_X = -0.025                   # the RGB camera's offset along the depth camera's x axis, m
CAMERA = (0.0, 0.0, 1.0)         # the sensor's position; it looks along +y, world z up
EDGE_PX = 3                      # the board's outline stays this far inside the RGB image
STEP = 0.10                      # spacing of the board's positions across the view, m


def rotation(roll, pitch, yaw):
    """R = Rz(yaw) Ry(pitch) Rx(roll), degrees (the scenario's rpy_deg)."""
    r, p, y = (math.radians(a) for a in (roll, pitch, yaw))
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return [[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr]]


def inside(position, rot):
    """Whether the board's outline at `position` (world) with `rot` lies EDGE_PX inside the RGB image."""
    hw, hh = (COLS + 2) * SQUARE / 2, (ROWS + 2) * SQUARE / 2
    for bx, by in ((-hw, -hh), (hw, -hh), (-hw, hh), (hw, hh)):
        wx, wy, wz = (rot[i][0] * bx + rot[i][1] * by + position[i] for i in range(3))
        # Camera frame (x right, y down, z forward) of the RGB camera.
        x, y, z = wx - CAMERA[0] - RGB_X, -(wz - CAMERA[2]), wy - CAMERA[1]
        if z <= 0.1:
            return False
        u, v = FX * x / z + CX, FX * y / z + CY
        if not (EDGE_PX <= u <= W - 1 - EDGE_PX and EDGE_PX <= v <= H - 1 - EDGE_PX):
            return False
    return True


def reach(z, rot, dx, dh):
    """How far (m) the board at distance z can move along (dx, dh) across the view and stay inside."""
    lo, hi = 0.0, 3.0
    if not inside((0, z, CAMERA[2]), rot):
        return None
    for _ in range(40):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if inside((mid * dx, z, CAMERA[2] + mid * dh), rot) else (lo, mid)
    return lo


def attitude(n, sweep):
    """The n-th pose's roll, pitch and yaw (deg): turned +-12 deg in its plane, tipped by up to
    5 deg, and every other pose turned 15 deg about the vertical, the pattern shifted by sweep."""
    roll = 90 + {0: 12, 1: -12, 2: 0}[(n + sweep) % 3]
    pitch = (n * 37) % 11 - 5
    yaw = (15 if n % 4 < 2 else -15) if (n + sweep) % 2 else 0
    return roll, pitch, yaw


def poses():
    out = []
    for sweep in range(2):
        for i in range(9):
            z = 0.8 + 0.4 * i
            # A grid across the view, its outer positions at the edges, sized by the reach of
            # the attitude the grid starts with.
            rot = rotation(*attitude(len(out), sweep))
            left, right = reach(z, rot, -1, 0), reach(z, rot, 1, 0)
            down, up = reach(z, rot, 0, -1), reach(z, rot, 0, 1)
            if None not in (left, right, down, up):  # else the board does not fit the view here
                nx = max(2, min(7, 1 + round((left + right) / STEP)))
                nh = max(2, min(6, 1 + round((down + up) / STEP)))
                for j in range(nh):
                    for k in range(nx):
                        x = -left + (left + right) * k / (nx - 1)
                        h = -down + (down + up) * j / (nh - 1)
                        att = attitude(len(out), sweep)
                        # Each pose's own attitude may not fit where the grid's did: pull it in.
                        s = 1.0
                        while s > 0 and not inside((s * x, z, CAMERA[2] + s * h), rotation(*att)):
                            s -= 0.02
                        if s > 0:
                            out.append((s * x, z, CAMERA[2] + s * h) + att)
            # The four corners of the view, in one attitude.
            att = attitude(len(out), sweep)
            d = math.hypot(1, 1)
            for sx, sh in ((-1, -1), (1, -1), (-1, 1), (1, 1)):
                r = reach(z, rotation(*att), sx / d, sh / d)
                if r is not None and r > 0:
                    out.append((sx * r / d, z, CAMERA[2] + sh * r / d) + att)
        # Near the sensor a board square-on cannot bring its squares near the image's edges:
        # turned away at the edges (the outer side receding) it reaches further out. Turned
        # about both axes at once (towards a corner) OpenCV rarely finds it, and its failed
        # searches take seconds.
        for z in (0.8, 1.2, 1.6, 2.0):
            for sx, sh in ((-1, 0), (1, 0), (0, -1), (0, 1)):
                for tilt in (35, 50):
                    roll, yaw = 90 - tilt * sh, tilt * sx
                    rot = rotation(roll, 0, yaw)
                    d = math.hypot(sx, sh)
                    r = reach(z, rot, sx / d, sh / d)
                    if r is not None:
                        out.append((sx * r / d, z, CAMERA[2] + sh * r / d, roll, 0, yaw))
    return out


def main():
    path = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else pathlib.Path(__file__).parent.parent / "scenarios" / "calib_checkerboard.yaml")
    p = poses()
    lines = [
        "name: calib_checkerboard",
        f"description: Seed 001's depth calibration by its own procedure (Sec. 3.1, Fig. 7) - a {COLS} x {ROWS} checkerboard "
        f"of {round(SQUARE * 100)} cm squares held before one Kinect at 0.8-4 m, swept across the view to its edges and tilted, "
        "one pose a frame in two sweeps; every calib variant is scored on flat walls the device never saw. Written by "
        "scripts/calib_checkerboard.py.",
        "tasks: [calib]",
        "seed: 23",
        f"frames: {len(p)}",
        "fps: 1",
        "sensors:",
        "  - name: k0",
        "    noise: statistical",
        f"    pose: {{position: [{CAMERA[0]:g}, {CAMERA[1]:g}, {CAMERA[2]:g}], look_at: [0, 3, 1]}}",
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
