name: arm_chain_skin_light
frames: 3
light_level: low
ambient: [0.2, 0.15, 0.1]
waved_over: box
lights: [{direction: [0.3, 0.5, -1], intensity: 0.6, color: [1.0, 0.9, 0.8]}]
sensors:
  - {name: head, noise: statistical, params: {rgb_resolution: [128, 128], rgb_fx: 154, rgb_max_gain: 3}, pose: {position: [0, -2.5, 1.2], look_at: [0, 0, 0.6]}}
objects:
  - {name: box, class: stationary, identity: box, shape: {box: {size: [1, 0.5, 0.5]}}, pose: {position: [0, 0.3, 0.25]}, material: {color: [0.8, 0.6, 0.5], skin: false}}
  - name: shoulder
    class: dynamic
    shape: {sphere: {radius: 0.03}}
    motion: {keyframes: [{t: 0, position: [1.5, -0.4, 0.9]}, {t: 0.05, position: [0.7, -0.4, 0.9]}]}
  - name: upper
    class: dynamic
    parent: shoulder
    shape: {cylinder: {radius: 0.04, height: 0.3}}
    pose: {position: [-0.1, 0, -0.1], rotation: {rpy_deg: [0, -135, 0]}}
    motion: {oscillate: [{axis: [0, 1, 0], pivot: [0, 0, -0.15], amplitude_deg: 8, frequency_hz: 1.5}]}
  - name: fore
    class: dynamic
    parent: upper
    shape: {cylinder: {radius: 0.035, height: 0.26}}
    pose: {position: [0.11, 0, 0.21], rotation: {rpy_deg: [0, 60, 0]}}
    material: {color: [0.8, 0.6, 0.5], skin: true}
    motion: {oscillate: [{axis: [0, 1, 0], pivot: [0, 0, -0.13], amplitude_deg: 30, frequency_hz: 1.5}]}
