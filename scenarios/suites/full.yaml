# Everything bundled, the ten-Kinect room included.
scenarios: [wall, shadow, walls, room_ball, triangle_planar, box_vertical, door_frame, actor_chair, pose_objects, room_10k]
