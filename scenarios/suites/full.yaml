# Everything bundled, the ten-Kinect room included.
scenarios: [wall, shadow, walls, walls_calibrated, rig_calibrated, calib_checkerboard, room_ball, triangle_planar, triangle_planar_calibrated, box_vertical, door_frame, actor_chair, pose_objects, pose_objects_calibrated, room_10k, room_10k_prescan, room_10k_prescan_long, room_10k_prescan_pose_error, room_10k_empty]
