# expect: objects[0].parent: the parent must come before its child in objects (got 'arm')
name: parent_after_child
sensors:
  - {name: k0, pose: {position: [0, 0, 1], look_at: [0, 3, 1]}}
objects:
  - {name: hand, class: dynamic, parent: arm, shape: {sphere: {radius: 0.05}}}
  - {name: arm, class: dynamic, shape: {box: {size: [0.1, 0.1, 0.3]}}, pose: {position: [0, 2, 1]}}
