# Everything bundled, the ten-Kinect room included.
scenarios: [wall, shadow, walls, room_ball, triangle_planar, pose_objects, room_10k]
