name: human
frames: 2
sensors:
  - {name: k0, noise: ideal, pose: {position: [0, 0, 1.2], look_at: [0, 3, 1]}}
objects:
  - {name: floor, class: background, shape: {plane: {size: [6, 6]}}}
  - {name: chair, class: stationary, shape: {box: {size: [0.45, 0.45, 0.45]}}, pose: {position: [0, 3.2, 0.225]}}
  - name: p
    class: human
    shape: {human: {height: 1.7, girth: 1.1, seat: 0.45, wave_hz: 2, keyframes: [{t: 0, pose: wave}, {t: 0.5, pose: sit, joints: {l_elbow: [0, 0, -45]}}]}}
    pose: {position: [0, 3, 0], rotation: {rpy_deg: [0, 0, -90]}}
