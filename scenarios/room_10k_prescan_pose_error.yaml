# Written by scripts/room_scenarios.py.
name: room_10k_prescan_pose_error
description: Seed 001's pre-scan (Sec. 2.3, step 1) - one handheld Kinect walked once around room_10k's furnished room at head height, looking at its middle, a frame every 15 degrees; its frames are fused at the poses it reports, every fourth frame looking up at the ceiling. Depth calibrated by the regional quadratic. Each reported pose is off by 0.2 deg and 5 mm in random directions (an alignment's residual; the others' exact poses are the best case).
tasks: [fusion, prescan]
seed: 37
frames: 24
fps: 2
depth_calibration: regional_quadratic
sensors:
  - name: handheld
    noise: statistical
    pose_error: {rotation_deg: 0.2, translation_m: 0.005}
    pose: {position: [1.2500, 0.0000, 1.5500], quaternion: [0.371984, -0.694868, -0.542598, 0.290470]}
    motion:
      keyframes:
        - {t: 0, position: [1.2500, 0.0000, 1.5500], quaternion: [0.371984, -0.694868, -0.542598, 0.290470]}
        - {t: 0.5, position: [1.2074, 0.4012, 1.5854], quaternion: [0.331345, -0.591917, -0.641126, 0.358891]}
        - {t: 1, position: [1.0825, 0.7750, 1.6000], quaternion: [0.473048, -0.285800, -0.430961, 0.713314]}
        - {t: 1.5, position: [0.8839, 1.0960, 1.5854], quaternion: [0.224228, -0.359701, -0.768614, 0.479134]}
        - {t: 2, position: [0.6250, 1.3423, 1.5500], quaternion: [0.162028, -0.253298, -0.803413, 0.513921]}
        - {t: 2.5, position: [0.3235, 1.4972, 1.5146], quaternion: [0.099451, -0.156809, -0.829795, 0.526271]}
        - {t: 3, position: [0.0000, 1.5500, 1.5000], quaternion: [0.065559, -0.040883, -0.527563, 0.845995]}
        - {t: 3.5, position: [-0.3235, 1.4972, 1.5146], quaternion: [0.013887, -0.024295, 0.867847, -0.496043]}
        - {t: 4, position: [-0.6250, 1.3423, 1.5500], quaternion: [0.063123, -0.118157, 0.874076, -0.466953]}
        - {t: 4.5, position: [-0.8839, 1.0960, 1.5854], quaternion: [0.110401, -0.218097, 0.865135, -0.437935]}
        - {t: 5, position: [-1.0825, 0.7750, 1.6000], quaternion: [0.306830, -0.192611, 0.495554, -0.789419]}
        - {t: 5.5, position: [-1.2074, 0.4012, 1.5854], quaternion: [0.219319, -0.435518, 0.779763, -0.392674]}
        - {t: 6, position: [-1.2500, 0.0000, 1.5500], quaternion: [0.290470, -0.542598, 0.694868, -0.371984]}
        - {t: 6.5, position: [-1.2074, -0.4012, 1.5146], quaternion: [0.370167, -0.634682, 0.585968, -0.341756]}
        - {t: 7, position: [-1.0825, -0.7750, 1.5000], quaternion: [0.723879, -0.412968, 0.273868, -0.480054]}
        - {t: 7.5, position: [-0.8839, -1.0960, 1.5146], quaternion: [0.492971, -0.759814, 0.355583, -0.230704]}
        - {t: 8, position: [-0.6250, -1.3423, 1.5500], quaternion: [0.513921, -0.803413, 0.253298, -0.162028]}
        - {t: 8.5, position: [-0.3235, -1.4972, 1.5854], quaternion: [0.512938, -0.838102, 0.158379, -0.096932]}
        - {t: 9, position: [-0.0000, -1.5500, 1.6000], quaternion: [0.833956, -0.546395, 0.042342, -0.064626]}
        - {t: 9.5, position: [0.3235, -1.4972, 1.5854], quaternion: [0.483887, -0.874683, -0.024487, 0.013546]}
        - {t: 10, position: [0.6250, -1.3423, 1.5500], quaternion: [0.466953, -0.874076, -0.118157, 0.063123]}
        - {t: 10.5, position: [0.8839, -1.0960, 1.5146], quaternion: [0.449470, -0.859199, -0.216600, 0.113309]}
        - {t: 11, position: [1.0825, -0.7750, 1.5000], quaternion: [0.801028, -0.476561, -0.185229, 0.311342]}
        - {t: 11.5, position: [1.2074, -0.4012, 1.5146], quaternion: [0.404243, -0.773829, -0.432204, 0.225780]}
        - {t: 12, position: [1.2500, -0.0000, 1.5500], quaternion: [0.371984, -0.694868, -0.542598, 0.290470]}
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
lights:
  - {direction: [0.2, 0.3, -1], intensity: 0.7}
  - {direction: [-0.4, -0.2, -1], intensity: 0.3}
