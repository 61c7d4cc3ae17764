//! The ROS 2 messages the ROS 2 node speaks, as serde structs whose field order is the wire
//! order (CDR, as rmw serialises them): the standard ones it needs (`sensor_msgs/PointCloud2`,
//! `std_msgs/Header`, `visualization_msgs/Marker`, ...) and topograsp's own interface,
//! `topograsp_msgs` (`Grasp`, `GraspArray`, `PlanGrasps`), whose `.msg`/`.srv` files are in
//! `ros/topograsp_msgs/` (a test parses them and checks these structs field by field).
//!
//! Written by hand rather than generated: ros2-client's generator needs the ROS interface
//! files of a ROS installation, and the few standard types here are stable since Iron (the
//! `Marker` layout with `texture`, `uv_coordinates` and `mesh_file` is Iron's and Jazzy's).
//! `geometry_msgs/Point`, `Vector3` and `sensor_msgs/PointField` are the same structs as in
//! ROS 1 ([`crate::msgs`]).

use ros2_client::Message;
use serde::{Deserialize, Serialize};

pub use crate::msgs::{Point, PointField, Vector3};

/// `builtin_interfaces/Time`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Time {
    /// Seconds.
    pub sec: i32,
    /// Nanoseconds, below 1e9.
    pub nanosec: u32,
}

/// `builtin_interfaces/Duration`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Duration {
    /// Seconds.
    pub sec: i32,
    /// Nanoseconds, below 1e9.
    pub nanosec: u32,
}

/// `std_msgs/Header` (ROS 2: no `seq`).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// Time of the data.
    pub stamp: Time,
    /// Frame of the data.
    pub frame_id: String,
}

/// `sensor_msgs/PointCloud2` (ROS 2): as ROS 1's, with ROS 2's header.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PointCloud2 {
    /// Frame and time of the points.
    pub header: Header,
    /// Rows (1 for an unorganised cloud).
    pub height: u32,
    /// Points per row.
    pub width: u32,
    /// The channels of a point.
    pub fields: Vec<PointField>,
    /// Whether multi-byte values are big-endian.
    pub is_bigendian: bool,
    /// Bytes per point.
    pub point_step: u32,
    /// Bytes per row.
    pub row_step: u32,
    /// `row_step * height` bytes of points.
    #[serde(with = "serde_bytes")]
    pub data: Vec<u8>,
    /// True when no point is invalid (NaN).
    pub is_dense: bool,
}
impl Message for PointCloud2 {}

impl PointCloud2 {
    /// An unorganised little-endian cloud of `points` with float32 x, y, z (12 bytes a point),
    /// as rclpy's `sensor_msgs_py.point_cloud2.create_cloud_xyz32` builds it.
    pub fn xyz32(points: &[[f32; 3]], header: Header) -> Self {
        let c = crate::pointcloud::encode_xyz(points, crate::msgs::Header::default());
        Self {
            header,
            height: c.height,
            width: c.width,
            fields: c.fields,
            is_bigendian: c.is_bigendian,
            point_step: c.point_step,
            row_step: c.row_step,
            data: c.data,
            is_dense: c.is_dense,
        }
    }

    /// The layout [`crate::pointcloud::decode_layout`] reads.
    pub fn layout(&self) -> crate::pointcloud::CloudLayout<'_> {
        crate::pointcloud::CloudLayout {
            height: self.height,
            width: self.width,
            fields: &self.fields,
            is_bigendian: self.is_bigendian,
            point_step: self.point_step,
            row_step: self.row_step,
            data: &self.data,
        }
    }
}

/// `geometry_msgs/Quaternion`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Quaternion {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
    /// w.
    pub w: f64,
}

impl Default for Quaternion {
    /// The identity rotation (as ROS 2's default).
    fn default() -> Self {
        Self {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 1.0,
        }
    }
}

/// `geometry_msgs/Pose`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// Position (m).
    pub position: Point,
    /// Orientation.
    pub orientation: Quaternion,
}

/// `std_msgs/ColorRGBA` (0..1 each).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct ColorRGBA {
    /// Red.
    pub r: f32,
    /// Green.
    pub g: f32,
    /// Blue.
    pub b: f32,
    /// Opacity.
    pub a: f32,
}

/// `sensor_msgs/CompressedImage` (a marker's texture; empty here).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct CompressedImage {
    /// Frame and time.
    pub header: Header,
    /// `jpeg`, `png`, ...
    pub format: String,
    /// The compressed image.
    #[serde(with = "serde_bytes")]
    pub data: Vec<u8>,
}

/// `visualization_msgs/UVCoordinate`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct UvCoordinate {
    /// u.
    pub u: f32,
    /// v.
    pub v: f32,
}

/// `visualization_msgs/MeshFile` (empty here).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct MeshFile {
    /// The mesh's file name.
    pub filename: String,
    /// Its bytes.
    #[serde(with = "serde_bytes")]
    pub data: Vec<u8>,
}

/// `visualization_msgs/Marker` (Iron / Jazzy layout).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Marker {
    /// Frame and time.
    pub header: Header,
    /// Namespace: with `id`, names the marker.
    pub ns: String,
    /// Id in the namespace.
    pub id: i32,
    /// [`Marker::LINE_LIST`], [`Marker::SPHERE_LIST`], ...
    #[serde(rename = "type")]
    pub marker_type: i32,
    /// [`Marker::ADD`], [`Marker::DELETEALL`], ...
    pub action: i32,
    /// Pose of the marker's own frame.
    pub pose: Pose,
    /// Line width / sphere diameter (m).
    pub scale: Vector3,
    /// Colour of the whole marker.
    pub color: ColorRGBA,
    /// How long it stays (0: until replaced).
    pub lifetime: Duration,
    /// Whether it follows its frame.
    pub frame_locked: bool,
    /// The points of a list marker.
    pub points: Vec<Point>,
    /// Per-point colours (empty: `color`).
    pub colors: Vec<ColorRGBA>,
    /// Unused here.
    pub texture_resource: String,
    /// Unused here.
    pub texture: CompressedImage,
    /// Unused here.
    pub uv_coordinates: Vec<UvCoordinate>,
    /// Text of a text marker.
    pub text: String,
    /// Unused here.
    pub mesh_resource: String,
    /// Unused here.
    pub mesh_file: MeshFile,
    /// Unused here.
    pub mesh_use_embedded_materials: bool,
}

impl Marker {
    /// `LINE_LIST`: a line for each pair of points.
    pub const LINE_LIST: i32 = 5;
    /// `SPHERE_LIST`: a sphere at each point.
    pub const SPHERE_LIST: i32 = 7;
    /// `TEXT_VIEW_FACING`: `text` at the pose.
    pub const TEXT_VIEW_FACING: i32 = 9;
    /// `ADD` (or modify).
    pub const ADD: i32 = 0;
    /// `DELETEALL`: removes every marker of the namespace.
    pub const DELETEALL: i32 = 3;
}

/// `visualization_msgs/MarkerArray`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct MarkerArray {
    /// The markers.
    pub markers: Vec<Marker>,
}
impl Message for MarkerArray {}

/// `topograsp_msgs/Grasp`: one two-finger grasp, in the frame of its [`GraspArray`]'s header.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Grasp {
    /// The first finger point (m).
    pub finger1: Point,
    /// The second finger point (m).
    pub finger2: Point,
    /// The grasp centre (m), between the finger points.
    pub centre: Point,
    /// The approach vector (unit).
    pub approach: Vector3,
    /// Roll about the approach vector, radians.
    pub roll_rad: f64,
    /// Distance between the finger points, metres.
    pub opening_m: f64,
    /// The planner's evaluation (higher is better).
    pub score: f64,
}

/// `topograsp_msgs/GraspArray`: grasps found in one cloud, best first.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct GraspArray {
    /// The cloud's frame and stamp.
    pub header: Header,
    /// The grasps, best first.
    pub grasps: Vec<Grasp>,
}
impl Message for GraspArray {}

/// `topograsp_msgs/PlanGrasps` request: a cloud and the planner's parameters; zero means
/// "the default" (the defaults of `topograsp grasp`).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PlanGraspsRequest {
    /// The scene, z up, the table at z = 0.
    pub cloud: PointCloud2,
    /// Whether `search_centre` is used (else: the middle of the cloud's x-y extent, z = 0).
    pub use_search_centre: bool,
    /// The search centre, metres, cloud frame.
    pub search_centre: Point,
    /// Search area along x, metres (0: 0.18).
    pub search_area_x_m: f64,
    /// Search area along y, metres (0: 0.30).
    pub search_area_y_m: f64,
    /// Approach vector ((0, 0, 0): (0, 0, 1)).
    pub approach: Vector3,
    /// Roll step, radians (0: 15 degrees).
    pub roll_step_rad: f64,
    /// Grasps returned at most (0: 5).
    pub max_grasps: u32,
    /// Grasps must score above this.
    pub min_score: f64,
    /// A fixed opening, metres (0: fitted to the object).
    pub opening_m: f64,
    /// The widest fitted opening, metres (0: no limit).
    pub max_opening_m: f64,
}
impl Message for PlanGraspsRequest {}

/// `topograsp_msgs/PlanGrasps` response.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PlanGraspsResponse {
    /// True when the cloud was searched (even if no grasp was found).
    pub success: bool,
    /// What was wrong (empty on success).
    pub message: String,
    /// The grasps, best first.
    pub grasps: GraspArray,
    /// Finite points searched.
    pub points: u32,
    /// Seconds in the planner's search.
    pub planner_time_s: f64,
}
impl Message for PlanGraspsResponse {}

#[cfg(test)]
mod tests;
