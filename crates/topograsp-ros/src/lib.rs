//! ROS front ends of topograsp's grasp planner, in pure Rust (no ROS installation at build time).
//!
//! - [`msgs`]: haf_grasping's ROS 1 message and service types (and the standard ones they use),
//!   with haf_grasping's MD5 sums, so a robot program written for haf_grasping connects unchanged;
//! - [`pointcloud`]: `sensor_msgs/PointCloud2` decoding with the file readers' bounded-allocation
//!   rules;
//! - [`haf`]: a goal -> planner -> result mapping that any transport can drive (the unit tests
//!   drive it in-process);
//! - [`ros1`]: the ROS 1 node, haf_grasping's `calc_grasppoints_svm_action_server` action and
//!   its `set_*` services over roslibrust's native TCPROS client.
//!
//! The binary `topograsp-ros` starts the nodes (`topograsp-ros ros1 --help`); see docs/ros.md.

pub mod haf;
pub mod msgs;
pub mod pointcloud;
pub mod ros1;
