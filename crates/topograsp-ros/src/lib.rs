//! ROS front ends of topograsp's grasp planner, in pure Rust (no ROS installation at build time).
//!
//! - [`msgs`]: haf_grasping's ROS 1 message and service types (and the standard ones they use),
//!   with haf_grasping's MD5 sums, so a robot program written for haf_grasping connects unchanged;
//! - [`pointcloud`]: `sensor_msgs/PointCloud2` decoding with the file readers' bounded-allocation
//!   rules;
//! - [`haf`]: a goal -> planner -> result mapping that any transport can drive (the unit tests
//!   drive it in-process);
//! - [`ros1`]: the ROS 1 node, haf_grasping's `calc_grasppoints_svm_action_server` action and
//!   its `set_*` services over roslibrust's native TCPROS client;
//! - [`ros2_msgs`]: the ROS 2 messages, `topograsp_msgs` (`ros/topograsp_msgs/`) and the
//!   standard ones it uses;
//! - [`plan_grasps`]: a `PlanGrasps` request -> planner -> `GraspArray` mapping and its RViz
//!   markers, transport-free;
//! - [`ros2`]: the ROS 2 node (service `plan_grasps`, topic mode) over DDS with ros2-client.
//!
//! The binary `topograsp-ros` starts the nodes (`topograsp-ros ros1 --help`, `topograsp-ros
//! ros2 --help`); see docs/ros.md.

pub mod haf;
pub mod msgs;
pub mod plan_grasps;
pub mod pointcloud;
pub mod ros1;
pub mod ros2;
pub mod ros2_msgs;
