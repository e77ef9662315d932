# expect: waved_over: no object has that identity (got 'sofa')
name: waved_over_unknown
waved_over: sofa
sensors:
  - {name: k0, pose: {position: [0, 0, 1], look_at: [0, 3, 1]}}
objects:
  - {name: table, class: stationary, shape: {box: {size: [1, 1, 0.7]}}, pose: {position: [0, 2, 0.35]}}
