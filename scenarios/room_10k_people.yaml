name: room_10k_people
description: room_10k with two procedural people (seed 001, Sec. 4) - one walks across the room, waves and folds its arms; the other steps back onto chair_a and sits down, and the walker passes in front of it.
seed: 10
frames: 60
sensors:
  - name: k0
    noise: statistical
    pose: {position: [-1.85, -2.35, 2.60], look_at: [0.00, 0.00, 0.9]}
  - name: k1
    noise: statistical
    pose: {position: [1.85, -2.35, 2.60], look_at: [0.00, 0.00, 0.9]}
  - name: k2
    noise: statistical
    pose: {position: [1.85, 2.35, 2.60], look_at: [0.00, 0.00, 0.9]}
  - name: k3
    noise: statistical
    pose: {position: [-1.85, 2.35, 2.60], look_at: [0.00, 0.00, 0.9]}
  - name: k4
    noise: statistical
    pose: {position: [0.00, -2.35, 2.60], look_at: [0.00, 0.00, 0.9]}
  - name: k5
    noise: statistical
    pose: {position: [0.00, 2.35, 1.00], look_at: [0.00, 0.00, 0.9]}
  - name: k6
    noise: statistical
    pose: {position: [-1.85, 0.00, 1.00], look_at: [0.00, 0.00, 0.9]}
  - name: k7
    noise: statistical
    pose: {position: [1.85, 0.00, 1.00], look_at: [0.00, 0.00, 0.9]}
  - name: k8
    noise: statistical
    pose: {position: [-1.00, -2.35, 1.00], look_at: [0.00, 0.00, 0.9]}
  - name: k9
    noise: statistical
    pose: {position: [1.00, 2.35, 1.00], look_at: [0.00, 0.00, 0.9]}
objects:
  - {name: floor, class: background, shape: {plane: {size: [4, 5]}}, pose: {position: [0, 0, 0]}, material: {color: [0.5, 0.45, 0.4], ir_reflectance: 0.6}}
  - {name: ceiling, class: background, shape: {plane: {size: [4, 5]}}, pose: {position: [0, 0, 3]}, material: {color: [0.9, 0.9, 0.9], ir_reflectance: 0.9}}
  - {name: wall_north, class: background, shape: {box: {size: [4.2, 0.1, 3]}}, pose: {position: [0, 2.55, 1.5]}, material: {color: [0.8, 0.8, 0.75], ir_reflectance: 0.9}}
  - {name: wall_south, class: background, shape: {box: {size: [4.2, 0.1, 3]}}, pose: {position: [0, -2.55, 1.5]}, material: {color: [0.8, 0.75, 0.75], ir_reflectance: 0.9}}
  - {name: wall_east, class: background, shape: {box: {size: [0.1, 5, 3]}}, pose: {position: [2.05, 0, 1.5]}, material: {color: [0.75, 0.8, 0.8], ir_reflectance: 0.9}}
  - {name: wall_west, class: background, shape: {box: {size: [0.1, 5, 3]}}, pose: {position: [-2.05, 0, 1.5]}, material: {color: [0.75, 0.75, 0.8], ir_reflectance: 0.9}}
  - {name: table, class: stationary, shape: {mesh: {file: meshes/table.obj}}, pose: {position: [0.3, 0.4, 0]}, material: {color: [0.5, 0.35, 0.2], ir_reflectance: 0.7}, template: true}
  - {name: chair_a, class: stationary, shape: {mesh: {file: meshes/chair.obj}}, pose: {position: [0.3, -0.35, 0], rotation: {rpy_deg: [0, 0, 0]}}, material: {color: [0.45, 0.3, 0.2], ir_reflectance: 0.7}, template: true}
  - {name: chair_b, class: stationary, shape: {mesh: {file: meshes/chair.obj}}, pose: {position: [0.3, 1.15, 0], rotation: {rpy_deg: [0, 0, 180]}}, material: {color: [0.45, 0.3, 0.2], ir_reflectance: 0.7}}
  - {name: sofa, class: stationary, shape: {mesh: {file: meshes/sofa.obj}}, pose: {position: [-1.2, -1.6, 0], rotation: {rpy_deg: [0, 0, 180]}}, material: {color: [0.3, 0.35, 0.5], ir_reflectance: 0.5}, template: true}
  - {name: lamp, class: stationary, shape: {mesh: {file: meshes/lamp.obj}}, pose: {position: [1.6, -2.0, 0]}, material: {color: [0.9, 0.85, 0.6], ir_reflectance: 0.8}}
  - {name: box, class: stationary, shape: {mesh: {file: meshes/box.obj}}, pose: {position: [-1.4, 1.6, 0], rotation: {rpy_deg: [0, 0, 20]}}, material: {color: [0.7, 0.55, 0.35], ir_reflectance: 0.75}}
  - name: ball
    class: dynamic
    shape: {sphere: {radius: 0.12}}
    material: {color: [0.9, 0.2, 0.1], ir_reflectance: 0.8}
    motion: {ballistic: {position: [-0.6, 0.0, 1.8], velocity: [0.4, 0.3, 0], restitution: 0.6}}
  - name: walker
    class: human
    shape:
      human:
        height: 1.78
        keyframes: [{t: 0, pose: stand}, {t: 0.7, pose: wave}, {t: 1.4, pose: wave}, {t: 2.0, pose: fold_arms}]
    pose: {position: [-1.3, -1.0, 0]}
    material: {color: [0.25, 0.35, 0.6], ir_reflectance: 0.6}
    motion: {keyframes: [{t: 0, position: [-1.3, -1.0, 0]}, {t: 2.0, position: [1.3, -1.0, 0]}]}
  - name: sitter
    class: human
    shape:
      human:
        height: 1.66
        girth: 1.1
        seat: 0.47
        keyframes: [{t: 0, pose: open}, {t: 0.3, pose: stand}, {t: 1.2, pose: sit}]
    pose: {position: [0.3, -0.75, 0], rotation: {rpy_deg: [0, 0, -90]}}
    material: {color: [0.6, 0.3, 0.3], ir_reflectance: 0.6}
    motion: {keyframes: [{t: 0.3, position: [0.3, -0.75, 0], rotation: {rpy_deg: [0, 0, -90]}}, {t: 1.2, position: [0.3, -0.27, 0], rotation: {rpy_deg: [0, 0, -90]}}]}
lights:
  - {direction: [0.2, 0.3, -1], intensity: 0.7}
  - {direction: [-0.4, -0.2, -1], intensity: 0.3}
