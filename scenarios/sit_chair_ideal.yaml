name: sit_chair_ideal
description: "sit_chair with ideal depth (no noise, no bias, no calibration) - the tracker's best case on the same motion, for the issue's 1.5 cm target."
seed: 74
frames: 60
fps: 30
tasks: [nonrigid]
sensors:
  - name: k0
    noise: ideal
    pose: {position: [-1.85, -2.35, 2.60], look_at: [0.00, 0.00, 0.9]}
  - name: k1
    noise: ideal
    pose: {position: [1.85, -2.35, 2.60], look_at: [0.00, 0.00, 0.9]}
  - name: k2
    noise: ideal
    pose: {position: [1.85, 2.35, 2.60], look_at: [0.00, 0.00, 0.9]}
  - name: k3
    noise: ideal
    pose: {position: [-1.85, 2.35, 2.60], look_at: [0.00, 0.00, 0.9]}
  - name: k4
    noise: ideal
    pose: {position: [0.00, -2.35, 2.60], look_at: [0.00, 0.00, 0.9]}
  - name: k5
    noise: ideal
    pose: {position: [0.00, 2.35, 1.00], look_at: [0.00, 0.00, 0.9]}
  - name: k6
    noise: ideal
    pose: {position: [-1.85, 0.00, 1.00], look_at: [0.00, 0.00, 0.9]}
  - name: k7
    noise: ideal
    pose: {position: [1.85, 0.00, 1.00], look_at: [0.00, 0.00, 0.9]}
  - name: k8
    noise: ideal
    pose: {position: [-1.00, -2.35, 1.00], look_at: [0.00, 0.00, 0.9]}
  - name: k9
    noise: ideal
    pose: {position: [1.00, 2.35, 1.00], look_at: [0.00, 0.00, 0.9]}
objects:
  - {name: floor, class: background, shape: {plane: {size: [4, 4]}}, pose: {position: [0, 0, 0]}, material: {color: [0.5, 0.45, 0.4], ir_reflectance: 0.6}}
  - name: chair
    class: stationary
    shape: {mesh: {file: meshes/chair.obj}}
    pose: {position: [0, 0.2, 0]}
    material: {color: [0.45, 0.3, 0.2], ir_reflectance: 0.7}
  - name: person
    class: human
    shape:
      human:
        clothes: {skin: [0.80, 0.58, 0.46], shirt: [0.20, 0.35, 0.65], trousers: [0.28, 0.28, 0.32], shoes: [0.15, 0.12, 0.10]}
        height: 1.66
        girth: 1.1
        seat: 0.47
        keyframes: [{t: 0, pose: open}, {t: 0.1, pose: open}, {t: 0.6, pose: stand}, {t: 1.9, pose: sit}]
    pose: {position: [0, -0.2, 0], rotation: {rpy_deg: [0, 0, -90]}}
    material: {color: [0.6, 0.35, 0.3], ir_reflectance: 0.6}
    motion: {keyframes: [{t: 0.6, position: [0, -0.2, 0], rotation: {rpy_deg: [0, 0, -90]}}, {t: 1.9, position: [0, 0.28, 0], rotation: {rpy_deg: [0, 0, -90]}}]}
lights:
  - {direction: [0.2, 0.3, -1], intensity: 0.7}
  - {direction: [-0.4, -0.2, -1], intensity: 0.3}
