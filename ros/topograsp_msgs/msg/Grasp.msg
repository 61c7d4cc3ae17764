# One two-finger grasp found by topograsp's planner, in the frame of the GraspArray's header
# (the frame of the cloud it was found in). Metres and radians.

# The finger points: where the two fingers touch the object.
geometry_msgs/Point finger1
geometry_msgs/Point finger2
# The grasp centre, between the finger points.
geometry_msgs/Point centre
# The direction the gripper moves along to reach the grasp (unit vector).
geometry_msgs/Vector3 approach
# Roll of the gripper about the approach vector, radians.
float64 roll_rad
# Distance between the finger points, metres.
float64 opening_m
# The planner's evaluation of the grasp (a weighted mean of the model's decision values); higher
# is better.
float64 score
