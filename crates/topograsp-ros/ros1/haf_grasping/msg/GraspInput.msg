# haf_grasping's goal: a point cloud and where and how to search it for a grasp.
sensor_msgs/PointCloud2 input_pc
string goal_frame_id
geometry_msgs/Point grasp_area_center
float32 grasp_area_length_x
float32 grasp_area_length_y
duration max_calculation_time
bool show_only_best_grasp
int32 threshold_grasp_evaluation
geometry_msgs/Vector3 approach_vector
int32 gripper_opening_width
