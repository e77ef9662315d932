#!/usr/bin/env python3
"""Writes seed 001's room scenarios from scenarios/room_10k.yaml (its room and furniture):
room_10k_prescan.yaml, a handheld Kinect walked once around the furnished room at head height
looking at its middle (Sec. 2.3, step 1: the pre-scan), in 24 frames (ci); the same walk in 96
frames, room_10k_prescan_long.yaml (full), and in 24 with each reported pose off by 0.2 degrees
and 5 mm, room_10k_prescan_pose_error.yaml (full); and room_10k_empty.yaml, the ten-Kinect rig on the
room without its furniture."""
import math
import pathlib

ROOT = pathlib.Path(__file__).resolve().parent.parent / "scenarios"
WALK_S = 12          # one loop of the room takes 12 s


def look_quaternion(position, target):
    """The depth camera's rotation (OpenCV axes: x right, y down, z forward) looking from
    `position` at `target` with the world's z up, as [w, x, y, z]."""
    f = [t - p for t, p in zip(target, position)]
    n = math.sqrt(sum(c * c for c in f))
    f = [c / n for c in f]
    up = [0.0, 0.0, 1.0]
    r = [f[1] * up[2] - f[2] * up[1], f[2] * up[0] - f[0] * up[2], f[0] * up[1] - f[1] * up[0]]
    n = math.sqrt(sum(c * c for c in r))
    r = [c / n for c in r]
    d = [f[1] * r[2] - f[2] * r[1], f[2] * r[0] - f[0] * r[2], f[0] * r[1] - f[1] * r[0]]
    m = [[r[i], d[i], f[i]] for i in range(3)]  # columns right, down, forward
    tr = m[0][0] + m[1][1] + m[2][2]
    if tr > 0:
        s = 2 * math.sqrt(tr + 1)
        q = [s / 4, (m[2][1] - m[1][2]) / s, (m[0][2] - m[2][0]) / s, (m[1][0] - m[0][1]) / s]
    else:
        i = max(range(3), key=lambda k: m[k][k])
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2 * math.sqrt(1 + m[i][i] - m[j][j] - m[k][k])
        q = [0.0] * 4
        q[0] = (m[k][j] - m[j][k]) / s
        q[1 + i] = s / 4
        q[1 + j] = (m[j][i] + m[i][j]) / s
        q[1 + k] = (m[k][i] + m[i][k]) / s
    if q[0] < 0:
        q = [-c for c in q]
    return q


def room_parts():
    """room_10k's objects, split into the room's (background) and the rest, without the ball."""
    lines = (ROOT / "room_10k.yaml").read_text().splitlines()
    start = lines.index("objects:")
    end = lines.index("lights:")
    objects = [l for l in lines[start + 1:end] if l.startswith("  - {name:")]
    lights = lines[end:]
    room = [l for l in objects if "class: background" in l]
    furniture = [l for l in objects if "class: background" not in l]
    sensors = lines[lines.index("sensors:"):start]
    return room, furniture, lights, sensors


def prescan(name, frames, seed, room, furniture, lights, pose_error=None):
    """The walk in `frames` frames (every fourth looking up), as scenario `name`; with
    `pose_error` (degrees, metres) each frame's reported pose is off by that much."""
    fps = frames / WALK_S
    out = ["# Written by scripts/room_scenarios.py.",
           f"name: {name}",
           "description: Seed 001's pre-scan (Sec. 2.3, step 1) - one handheld Kinect walked once around room_10k's "
           "furnished room at head height, looking at its middle, a frame every " + f"{360 / frames:g}" + " degrees; its frames are fused "
           "at the poses it reports, every fourth frame looking up at the ceiling. Depth calibrated by the regional quadratic."
           + (f" Each reported pose is off by {pose_error[0]:g} deg and {pose_error[1] * 1000:g} mm in random directions "
              "(an alignment's residual; the others' exact poses are the best case)." if pose_error else ""),
           "tasks: [fusion, prescan]",
           f"seed: {seed}",
           f"frames: {frames}",
           f"fps: {fps:g}",
           "depth_calibration: regional_quadratic",
           "sensors:",
           "  - name: handheld",
           "    noise: statistical"]
    if pose_error:
        out.append(f"    pose_error: {{rotation_deg: {pose_error[0]:g}, translation_m: {pose_error[1]:g}}}")
    for i in range(frames + 1):
        a = 2 * math.pi * i / frames
        # An ellipse inside the 4 x 5 m room, clear of the furniture below head height, the
        # height bobbing as a walker's does; the gaze sweeps about the room's middle.
        p = [1.25 * math.cos(a), 1.55 * math.sin(a), 1.55 + 0.05 * math.sin(3 * a)]
        # Every fourth frame looks up at the ceiling's far half, the rest down at the middle.
        up = i % 4 == 2
        target = [0.35 * math.cos(a + 2.2), 0.45 * math.sin(a + 2.2), 2.4 if up else 0.55 + 0.25 * math.sin(2 * a)]
        q = look_quaternion(p, target)
        if i == 0:
            out += [f"    pose: {{position: [{p[0]:.4f}, {p[1]:.4f}, {p[2]:.4f}], "
                    f"quaternion: [{q[0]:.6f}, {q[1]:.6f}, {q[2]:.6f}, {q[3]:.6f}]}}",
                    "    motion:", "      keyframes:"]
        out.append(f"        - {{t: {i / fps:g}, position: [{p[0]:.4f}, {p[1]:.4f}, {p[2]:.4f}], "
                   f"quaternion: [{q[0]:.6f}, {q[1]:.6f}, {q[2]:.6f}, {q[3]:.6f}]}}")
    out += ["objects:"] + room + furniture + lights
    (ROOT / f"{name}.yaml").write_text("\n".join(out) + "\n")


def main():
    room, furniture, lights, sensors = room_parts()
    prescan("room_10k_prescan", 24, 31, room, furniture, lights)
    prescan("room_10k_prescan_long", 96, 34, room, furniture, lights)
    prescan("room_10k_prescan_pose_error", 24, 37, room, furniture, lights, pose_error=(0.2, 0.005))

    empty = ["# Written by scripts/room_scenarios.py.",
             "name: room_10k_empty",
             "description: Seed 001's ten-Kinect rig on its empty 4 x 5 x 3 m room (room_10k without furniture) - what the "
             "rig's fusion makes of the room frame alone. Depth calibrated by the regional quadratic.",
             "tasks: [fusion]",
             "seed: 32",
             "frames: 4",
             "depth_calibration: regional_quadratic"] + sensors + ["objects:"] + room + lights
    (ROOT / "room_10k_empty.yaml").write_text("\n".join(empty) + "\n")


if __name__ == "__main__":
    main()
