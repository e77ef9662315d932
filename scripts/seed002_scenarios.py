#!/usr/bin/env python3
"""Writes seed 002's scenarios (scenarios/<name>.yaml): a person's arm waving over furniture,
seen by the robot's head camera (128 x 128 colour), each situation under the paper's high (H)
and low (L) light, with short versions for the ci suite. Deterministic: the same script writes
the same bytes. Run from anywhere; the furniture meshes come from scripts/make_meshes.py.

The waving arm is a chain of rigid parts (`parent:`), so that its truth is exact: a shoulder
comes into view after the first frames (the stationary image) and drifts across; the upper arm
(in its sleeve, not skin) swings a little about it;
the forearm (skin) swings about the elbow in the upper arm's frame, and the hand (skin) rides
on the forearm. All of it lies in a plane facing the camera, and the swings turn about the
camera's viewing direction, so the hand sweeps an arc across the furniture behind it."""
import os

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# The robot's head: a 128 x 128 colour camera with a 45 deg field of view (f = 154 px), 1.25 m
# above the floor; at the arm's 2 m the forearm (7 cm) is about 5.4 px wide, as the paper's 5.83.
HEAD = ("  - {name: head, noise: statistical, params: {rgb_resolution: [128, 128], rgb_fx: 154, rgb_fy: 154}, "
        "pose: {position: [%.2f, -2.5, 1.25], look_at: [%.2f, 0.1, 0.62]}}")

LIGHTS = """lights:
  - {direction: [0.3, 0.5, -1], intensity: 0.6, color: [1.0, 0.95, 0.88]}
  - {direction: [-0.5, 0.2, -0.6], intensity: 0.3}"""

ROOM = """  - {name: floor, class: background, shape: {plane: {size: [8, 8]}}, pose: {position: [0, 0, 0]}, material: {color: [%s]}}
  - {name: back_wall, class: background, shape: {box: {size: [8, 0.1, 4]}}, pose: {position: [0, 1.3, 2]}, material: {color: [%s]}}"""


def arm(shoulder_x, shoulder_z, frequency_hz, skin, sleeve, phase_deg=0, sweep_m=0.5):
    """The arm: a shoulder (a small sphere hidden in the top of the upper arm) that comes in from
    beyond the image's right edge by 0.8 s (before it, the first frames show the scene alone: the
    stationary image) to (shoulder_x, -0.45, shoulder_z), then drifts `sweep_m` to the left by
    the end at constant speed, so that the hand's arc sweeps across the object; the upper arm
    (in its sleeve, not skin) hangs from it down and left at 45 deg and swings a little about
    it; the forearm (skin) is bent up to 15 deg above horizontal and swings about the elbow; the
    hand (skin) rides on the forearm."""
    c = 0.7071
    return f"""  - name: shoulder
    class: dynamic
    identity: arm
    shape: {{sphere: {{radius: 0.03}}}}
    material: {{color: [{sleeve}]}}
    motion: {{keyframes: [{{t: 0, position: [{shoulder_x + 0.9:.3f}, -0.45, {shoulder_z}]}}, {{t: 0.8, position: [{shoulder_x}, -0.45, {shoulder_z}]}}, {{t: 3.0, position: [{shoulder_x - sweep_m:.3f}, -0.45, {shoulder_z}]}}]}}
  - name: upper_arm
    class: dynamic
    identity: arm
    parent: shoulder
    shape: {{cylinder: {{radius: 0.045, height: 0.30}}}}
    pose: {{position: [{-0.15 * c:.4f}, 0, {-0.15 * c:.4f}], rotation: {{rpy_deg: [0, -135, 0]}}}}
    material: {{color: [{sleeve}]}}
    motion: {{oscillate: [{{axis: [0, 1, 0], pivot: [0, 0, -0.15], amplitude_deg: 8, frequency_hz: {frequency_hz}, phase_deg: {phase_deg}}}]}}
  - name: forearm
    class: dynamic
    identity: arm
    parent: upper_arm
    shape: {{cylinder: {{radius: 0.035, height: 0.26}}}}
    pose: {{position: [0.1126, 0, 0.215], rotation: {{rpy_deg: [0, 60, 0]}}}}
    material: {{color: [{skin}], skin: true}}
    motion: {{oscillate: [{{axis: [0, 1, 0], pivot: [0, 0, -0.13], amplitude_deg: 30, frequency_hz: {frequency_hz}, phase_deg: {phase_deg}}}]}}
  - name: hand
    class: dynamic
    identity: arm
    parent: forearm
    shape: {{box: {{size: [0.09, 0.03, 0.18]}}}}
    pose: {{position: [0, 0, 0.22]}}
    material: {{color: [{skin}], skin: true}}"""


def sitter(x, skin, shirt, trousers):
    """A person sitting still on the sofa, facing the camera: face, neck and hands are skin
    that does not wave (the paper's non-periodic skin distractors)."""
    return f"""  - name: sitter
    class: human
    shape: {{human: {{height: 1.70, seat: 0.50, keyframes: [{{t: 0, pose: sit}}],
                    clothes: {{skin: [{skin}], shirt: [{shirt}], trousers: [{trousers}], shoes: [0.10, 0.10, 0.10]}}}}}}
    pose: {{position: [{x}, 0.05, 0], rotation: {{rpy_deg: [0, 0, -90]}}}}"""


def person(name, x, y, yaw, pose, skin, shirt, trousers, height=1.75):
    return f"""  - name: {name}
    class: human
    shape: {{human: {{height: {height}, keyframes: [{{t: 0, pose: {pose}}}], wave_hz: 1.2,
                    clothes: {{skin: [{skin}], shirt: [{shirt}], trousers: [{trousers}], shoes: [0.12, 0.10, 0.08]}}}}}}
    pose: {{position: [{x}, {y}, 0], rotation: {{rpy_deg: [0, 0, {yaw}]}}}}"""


SCENES = {
    # Figs. 1-2: a sofa of three fabrics (frame, seat, back) waved over, a wooden table beside it.
    "sofa_wave": dict(
        waved_over="big_sofa",
        description="Seed 002 Figs. 1-2 - an arm waves at 1.5 Hz over the big sofa (three colour regions: frame, seat and back cushions), a wooden table beside it, a person sitting still at the sofa's far end (a face and hands that do not wave)",
        seed=2100, camera_x=0.1,
        room=ROOM % ("0.50, 0.46, 0.40", "0.88, 0.86, 0.80"),
        objects=[
            "  - {name: sofa, class: stationary, identity: big_sofa, shape: {mesh: {file: meshes/sofa_big.obj}}, pose: {position: [0, 0.2, 0]}}",
            "  - {name: table, class: stationary, identity: table, shape: {mesh: {file: meshes/table_wood.obj}}, pose: {position: [-1.7, 0.1, 0]}}",
            sitter(-0.55, "0.55, 0.38, 0.28", "0.85, 0.80, 0.35", "0.25, 0.25, 0.30"),
            arm(0.8, 0.85, 1.5, "0.86, 0.65, 0.52", "0.20, 0.40, 0.70"),
        ]),
    # Fig. 5 (lower row): a skin-toned sofa the colour rules cannot tell from the arm.
    "skin_sofa": dict(
        waved_over="beige_sofa",
        description="Seed 002 Fig. 5 (lower row) - an arm waves at 2 Hz over a skin-toned sofa (beige-pink fabric, not skin in the truth) beside a wooden cabinet: the non-periodic skin-like distractor a colour rule cannot tell from the arm",
        seed=2200, camera_x=0.1,
        room=ROOM % ("0.35, 0.36, 0.40", "0.70, 0.78, 0.72"),
        objects=[
            "  - {name: sofa_base, class: stationary, identity: beige_sofa, shape: {box: {size: [1.9, 0.85, 0.42]}}, pose: {position: [0, 0.2, 0.21]}, material: {color: [0.88, 0.66, 0.55], skin: false}}",
            "  - {name: sofa_back, class: stationary, identity: beige_sofa, shape: {box: {size: [1.9, 0.22, 0.6]}}, pose: {position: [0, 0.52, 0.72]}, material: {color: [0.84, 0.62, 0.50], skin: false}}",
            "  - {name: cabinet, class: stationary, identity: cabinet, shape: {mesh: {file: meshes/cabinet_wood.obj}}, pose: {position: [-1.5, 0.6, 0]}}",
            arm(0.75, 0.85, 2.0, "0.66, 0.46, 0.34", "0.80, 0.20, 0.25"),
        ]),
    # Fig. 2 (table): two table-coloured regions side by side, the table and a cabinet of the same
    # wood; only the arm's trajectory says which one is shown.
    "table_wave": dict(
        waved_over="table",
        description="Seed 002 Fig. 2 (table) - an arm waves at 1.2 Hz over a wooden table standing beside a cabinet of the same wood (two table-coloured regions side by side), a green chair and a door behind",
        seed=2300, camera_x=0.0,
        room=ROOM % ("0.40, 0.42, 0.45", "0.82, 0.80, 0.72"),
        objects=[
            "  - {name: table, class: stationary, identity: table, shape: {mesh: {file: meshes/table_wood.obj}}, pose: {position: [0.15, 0.1, 0]}}",
            "  - {name: cabinet, class: stationary, identity: cabinet, shape: {mesh: {file: meshes/cabinet_wood.obj}}, pose: {position: [-0.95, 0.45, 0]}}",
            "  - {name: chair, class: stationary, identity: green_chair, shape: {mesh: {file: meshes/chair_green.obj}}, pose: {position: [1.3, 0.5, 0], rotation: {rpy_deg: [0, 0, 180]}}}",
            "  - {name: door, class: background, identity: door, shape: {mesh: {file: meshes/door.obj}}, pose: {position: [0.2, 1.22, 0]}}",
            arm(0.85, 0.95, 1.2, "0.72, 0.50, 0.38", "0.30, 0.30, 0.30"),
        ]),
    # Fig. 3 (black chair): a chair whose black seat and back are two disconnected regions.
    "black_chair": dict(
        waved_over="black_chair",
        description="Seed 002 Fig. 3 (black chair) - an arm waves at 1.8 Hz over a black chair whose seat and back are two disconnected regions (on metal uprights), a blue door behind and the small sofa beside",
        seed=2400, camera_x=0.0,
        room=ROOM % ("0.60, 0.58, 0.52", "0.86, 0.86, 0.84"),
        objects=[
            "  - {name: chair, class: stationary, identity: black_chair, shape: {mesh: {file: meshes/chair_black.obj}}, pose: {position: [0.2, 0.1, 0]}}",
            "  - {name: sofa, class: stationary, identity: small_sofa, shape: {mesh: {file: meshes/sofa_small.obj}}, pose: {position: [-1.1, 0.5, 0]}}",
            "  - {name: door, class: background, identity: blue_door, shape: {mesh: {file: meshes/door_blue.obj}}, pose: {position: [0.9, 1.22, 0]}}",
            arm(0.8, 0.8, 1.8, "0.50, 0.34, 0.25", "0.85, 0.85, 0.85"),
        ]),
    # Tuning only (never reported): another room, another skin tone, for the skin threshold sweep.
    "skin_tune": dict(
        waved_over="green_chair",
        description="Seed 002 tuning scene, never reported - an arm waves at 1.6 Hz over a green chair beside a wooden cabinet and a blue door, a person standing still behind",
        seed=2500, camera_x=0.0,
        room=ROOM % ("0.45, 0.40, 0.36", "0.78, 0.82, 0.86"),
        objects=[
            "  - {name: chair, class: stationary, identity: green_chair, shape: {mesh: {file: meshes/chair_green.obj}}, pose: {position: [0.1, 0.1, 0], rotation: {rpy_deg: [0, 0, 180]}}}",
            "  - {name: cabinet, class: stationary, identity: cabinet, shape: {mesh: {file: meshes/cabinet_wood.obj}}, pose: {position: [-0.9, 0.5, 0]}}",
            "  - {name: door, class: background, identity: blue_door, shape: {mesh: {file: meshes/door_blue.obj}}, pose: {position: [0.8, 1.22, 0]}}",
            person("stander", -0.3, 0.9, -90, "stand", "0.62, 0.42, 0.30", "0.55, 0.55, 0.20", "0.20, 0.20, 0.25", 1.75),
            arm(0.7, 0.8, 1.6, "0.80, 0.60, 0.48", "0.15, 0.35, 0.25"),
        ]),
}

LEVELS = {"high": ("H", "which saturates bright surfaces"), "low": ("L", "a dim room")}


def halton(i, base):
    f, r = 1.0, 0.0
    while i > 0:
        f /= base
        r += f * (i % base)
        i //= base
    return r


def chart(rows, cols, z0, wall_y, first, size=0.3):
    """A colour chart of rows x cols panels (`size` m, on the wall at y = wall_y), colours from a
    Halton sequence over the RGB cube: the training photos' variety of non-skin colours (skin-like
    ones among them, as wood, paper and beige fabric are)."""
    out = []
    for r in range(rows):
        for c in range(cols):
            i = first + r * cols + c
            rgb = ", ".join("%.3f" % (0.04 + 0.92 * halton(i + 1, b)) for b in (2, 3, 5))
            x = (c - (cols - 1) / 2) * (size + 0.01)
            out.append(f"  - {{name: panel_{i:03d}, class: background, shape: {{box: {{size: [{size}, 0.02, {size}]}}}}, "
                       f"pose: {{position: [{x:.3f}, {wall_y:.2f}, {z0 + r * (size + 0.01):.3f}]}}, material: {{color: [{rgb}]}}}}")
    return out


# Training photos (never scored): people of light, medium, brown and dark skin in a room with a
# colour chart, a wooden table and a beige chair, seen by three Kinects at 320 x 240.
TRAIN_SKINS = ["0.94, 0.78, 0.66", "0.78, 0.56, 0.44", "0.55, 0.37, 0.26", "0.36, 0.23, 0.16"]


def training(level):
    name = "skin_train" + ("" if level == "normal" else "_" + level)
    cams = [("a", "0.0, -3.0, 1.4", "0.0, 0.3, 1.1"), ("b", "2.2, -2.2, 1.7", "0.0, 0.4, 1.0"),
            ("c", "-2.2, -2.4, 1.2", "0.2, 0.2, 1.2")]
    lines = ["# Generated by scripts/seed002_scenarios.py; edit it, not this file.",
             f"name: {name}",
             f"description: \"Seed 002's skin model's training photos, never scored - four people of light, medium, brown and dark skin (one waving) before a 312-colour chart, a wooden table and a beige chair, three Kinects at 320 x 240, {level} light.\"",
             f"seed: {900 + ['normal', 'low', 'high'].index(level)}",
             "frames: 6", "fps: 10"]
    if level != "normal":
        lines.append(f"light_level: {level}")
    lines += ["tasks: [skin]", "sensors:"]
    lines += [f"  - {{name: {n}, noise: statistical, params: {{rgb_resolution: [320, 240]}}, pose: {{position: [{p}], look_at: [{t}]}}}}"
              for n, p, t in cams]
    lines += ["objects:", ROOM % ("0.55, 0.50, 0.42", "0.85, 0.84, 0.78")]
    lines += chart(12, 26, 0.1, 1.24, 0, 0.15)
    lines += [
        "  - {name: table, class: stationary, shape: {mesh: {file: meshes/table.obj}}, pose: {position: [1.4, 0.5, 0]}, material: {color: [0.60, 0.40, 0.24]}}",
        "  - {name: chair, class: stationary, shape: {mesh: {file: meshes/chair.obj}}, pose: {position: [-1.5, 0.6, 0]}, material: {color: [0.78, 0.70, 0.56]}}",
        person("p0", 0.0, 0.4, -90, "wave", TRAIN_SKINS[0], "0.15, 0.45, 0.40", "0.22, 0.22, 0.30", 1.70),
        person("p1", -0.9, 0.2, -70, "stand", TRAIN_SKINS[1], "0.90, 0.90, 0.92", "0.35, 0.25, 0.20", 1.80),
        person("p2", 0.9, -0.1, -115, "open", TRAIN_SKINS[2], "0.85, 0.80, 0.30", "0.40, 0.40, 0.45", 1.65),
        person("p3", 1.6, -0.6, 160, "fold_arms", TRAIN_SKINS[3], "0.70, 0.15, 0.15", "0.15, 0.15, 0.20", 1.75),
        LIGHTS]
    with open(os.path.join(ROOT, "scenarios", name + ".yaml"), "w") as f:
        f.write("\n".join(lines) + "\n")


def scene(key, level, frames, short):
    s = SCENES[key]
    name = f"{key}_{level}" + ("_ci" if short else "")
    code, what = LEVELS[level]
    desc = ("Short (%d frames) - " % frames if short else "") + s["description"] + \
        f", under the paper's {'high' if level == 'high' else 'low'} light ({code}: {what}); the robot's head camera, 128 x 128 colour."
    lines = [f"# Generated by scripts/seed002_scenarios.py; edit it, not this file.",
             f"name: {name}",
             f"description: \"{desc}\"",
             f"seed: {s['seed'] + (1 if level == 'low' else 2)}",
             f"frames: {frames}",
             "fps: 30",
             f"light_level: {level}",
             f"waved_over: {s['waved_over']}",
             "tasks: [skin, periodicity, figureground]",
             "sensors:",
             HEAD % (s["camera_x"], s["camera_x"]),
             "objects:",
             s["room"]] + s["objects"] + [LIGHTS]
    with open(os.path.join(ROOT, "scenarios", name + ".yaml"), "w") as f:
        f.write("\n".join(lines) + "\n")


def main():
    for level in ("normal", "low", "high"):
        training(level)
    for key in SCENES:
        for level in LEVELS:
            scene(key, level, 90, False)
    scene("sofa_wave", "low", 80, True)
    scene("skin_sofa", "high", 80, True)


if __name__ == "__main__":
    main()
