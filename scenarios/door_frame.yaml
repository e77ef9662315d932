name: door_frame
description: Seed 000 Fig. 8 - a ball dropped in front of a door frame whose hue is close to the ball's, tracked by mean shift on hue.
seed: 37
frames: 60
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
  - name: door_frame
    class: background
    shape: {mesh: {file: meshes/door_frame.obj}}
    pose: {position: [0.2, 3.42, 0]}
    material: {color: [0.8, 0.42, 0.12], ir_reflectance: 0.7}
  - name: ball
    class: dynamic
    shape: {sphere: {radius: 0.11}}
    material: {color: [1.0, 0.35, 0.0], ir_reflectance: 0.8}
    motion: {ballistic: {position: [-0.25, 2.2, 1.7], velocity: [0.45, 0, 0], restitution: 0.7}}
lights:
  - {direction: [0.3, 1, -1], intensity: 0.7}
  - {direction: [-0.5, 0.2, -1], intensity: 0.3}
