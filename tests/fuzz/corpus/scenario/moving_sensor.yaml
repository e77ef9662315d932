name: moving_sensor
frames: 3
sensors:
  - name: k0
    pose: {position: [0, 0, 1], look_at: [0, 3, 1]}
    motion: {keyframes: [{t: 0, position: [0, 0, 1]}, {t: 0.1, position: [0.1, 0.2, 1], rotation: {rpy_deg: [-90, 0, 10]}}]}
    pose_error: {rotation_deg: 1, translation_m: 0.02}
objects:
  - {name: wall, class: background, shape: {box: {size: [4, 0.1, 3]}}, pose: {position: [0, 2.05, 1.5]}}
