name: oscillate_clothes
frames: 2
sensors:
  - {name: k0, noise: ideal, pose: {position: [0, 0, 1.2], look_at: [0, 3, 1]}}
objects:
  - {name: floor, class: background, shape: {plane: {size: [6, 6]}}}
  - name: arm
    class: dynamic
    shape: {box: {size: [0.08, 0.08, 0.6]}}
    pose: {position: [0.5, 3, 1.4]}
    motion: {oscillate: [{axis: [1, 0, 0], pivot: [0, 0, 0.3], amplitude_deg: 40, frequency_hz: 1.5, phase_deg: 10, start: 0.1, stop: 3, translation: [0.02, 0, 0]}, {axis: [0, 0, 1], amplitude_deg: 5, frequency_hz: 0.5}]}
  - name: p
    class: human
    shape: {human: {height: 1.7, pose: open, clothes: {skin: [0.8, 0.6, 0.5], shirt: [0.2, 0.3, 0.7], trousers: [0.3, 0.3, 0.3], shoes: [0.1, 0.1, 0.1]}}}
    pose: {position: [0, 3, 0], rotation: {rpy_deg: [0, 0, -90]}}
