# The grasps topograsp's planner found in one point cloud, best first.

# The cloud's frame and stamp: every point of the grasps is in this frame.
std_msgs/Header header
Grasp[] grasps
