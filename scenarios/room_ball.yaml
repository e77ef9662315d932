name: room_ball
description: Seed 000's capture area - back and side wall, floor, chair, lamp, box, and a ball dropped so it bounces.
seed: 7
frames: 60
tasks: [planes, objects, register, dynamic, track, colorseg, pipeline]
random_poses: 50
fps: 30
sensors:
  - name: k0
    noise: statistical
    pose: {position: [0, -0.5, 1.0], look_at: [0, 3, 0.8]}
objects:
  - name: floor
    class: background
    shape: {plane: {size: [6, 8]}}
    pose: {position: [0, 1.5, 0]}
    material: {color: [0.55, 0.5, 0.45], ir_reflectance: 0.6}
  - name: back_wall
    class: background
    shape: {box: {size: [5, 0.1, 3]}}
    pose: {position: [0, 3.5, 1.5]}
    material: {color: [0.8, 0.8, 0.75], ir_reflectance: 0.9}
  - name: side_wall
    class: background
    shape: {box: {size: [0.1, 4, 3]}}
    pose: {position: [-1.8, 1.5, 1.5]}
    material: {color: [0.75, 0.8, 0.8], ir_reflectance: 0.9}
  - name: chair
    class: stationary
    shape: {mesh: {file: meshes/chair.obj}}
    pose: {position: [0.6, 2.2, 0], rotation: {rpy_deg: [0, 0, 30]}}
    material: {color: [0.45, 0.3, 0.2], ir_reflectance: 0.7}
    template: true
  - name: lamp
    class: stationary
    shape: {mesh: {file: meshes/lamp.obj}}
    pose: {position: [-1.1, 2.8, 0]}
    material: {color: [0.9, 0.85, 0.6], ir_reflectance: 0.8}
    template: true
  - name: box
    class: stationary
    shape: {mesh: {file: meshes/box.obj}}
    pose: {position: [-0.6, 1.8, 0], rotation: {rpy_deg: [0, 0, -15]}}
    material: {color: [0.7, 0.55, 0.35], ir_reflectance: 0.75}
  - name: ball
    class: dynamic
    shape: {sphere: {radius: 0.11}}
    material: {color: [1.0, 0.35, 0.0], ir_reflectance: 0.8}
    motion: {ballistic: {position: [-0.2, 2.0, 1.6], velocity: [0.3, 0, 0], restitution: 0.7}}
lights:
  - {direction: [0.3, 1, -1], intensity: 0.7}
  - {direction: [-0.5, 0.2, -1], intensity: 0.3}
