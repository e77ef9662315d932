# expect: template_capture: expected sensor or ideal
name: template_capture_unknown
template_capture: noisy
sensors:
  - {name: k0, pose: {position: [0, 0, 1]}}
