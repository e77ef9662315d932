name: heldout_study
description: Held out (no default was chosen on it) - a crate turned on the floor of a room and a blue ball thrown across in front of the wall; every seed 000 task, colour segmentation and pose.
seed: 47
frames: 30
fps: 30
sensors:
  - name: k0
    noise: statistical
    pose: {position: [0.2, -0.3, 1.3], look_at: [0, 2.2, 0.3]}
objects:
  - name: floor
    class: background
    shape: {plane: {size: [6, 8]}}
    pose: {position: [0, 2, 0]}
    material: {color: [0.5, 0.48, 0.45], ir_reflectance: 0.6}
  # 2.8 m from the sensor: beyond about 3.2 m the sensor's depth step exceeds the planes' 3 cm
  # inlier distance, and a wall comes out as two planes.
  - name: back_wall
    class: background
    shape: {box: {size: [5, 0.1, 3]}}
    pose: {position: [0, 2.5, 1.5]}
    material: {color: [0.75, 0.78, 0.8], ir_reflectance: 0.9}
  - name: crate
    class: stationary
    template: true
    shape: {box: {size: [0.5, 0.4, 0.35]}}
    pose: {position: [0.5, 1.95, 0.175], rotation: {rpy_deg: [0, 0, 30]}}
    material: {color: [0.15, 0.6, 0.25], ir_reflectance: 0.7}
  - name: ball
    class: dynamic
    shape: {sphere: {radius: 0.1}}
    material: {color: [0.1, 0.3, 0.95], ir_reflectance: 0.8}
    motion: {ballistic: {position: [-0.6, 2.0, 1.2], velocity: [0.8, 0, 0.5], restitution: 0.6}}
lights:
  - {direction: [0.3, 1, -1], intensity: 0.7}
  - {direction: [-0.5, 0.2, -1], intensity: 0.3}
