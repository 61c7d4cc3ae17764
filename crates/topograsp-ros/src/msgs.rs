//! ROS 1 message types of haf_grasping's interface and the standard messages it is built from,
//! written by hand (no code generator, no ROS installation at build time).
//!
//! Each type carries its full definition as ROS sends it in a connection header (the type's own
//! text, then every type it uses after a line of 80 `=` and `MSG: package/Type`) and its MD5 sum.
//! A ROS 1 peer only talks to us when the sums match haf_grasping's: the tests compute each sum
//! from the definition text as ROS does and compare it with the sums of haf_grasping's own
//! generated types (../shared/haf/README.md). The haf_grasping definitions are the files under
//! `ros1/haf_grasping/` that ship with this crate (for users' Python or C++ clients).
//!
//! Fields are serialised by `serde` in declaration order, which is ROS 1's wire format; the field
//! names follow the ROS definitions (`graspPoint1`, ...), hence the `non_snake_case` allowances.

use roslibrust_common::{MessageDescriptor, RosMessageType, RosServiceType};
use serde::{Deserialize, Serialize};

/// The line ROS puts between the sections of a full message definition.
macro_rules! sep {
    () => {
        "\n================================================================================\nMSG: "
    };
}
macro_rules! header_def {
    () => {
        "uint32 seq\ntime stamp\nstring frame_id\n"
    };
}
macro_rules! point_def {
    () => {
        "float64 x\nfloat64 y\nfloat64 z\n"
    };
}
macro_rules! point_field_def {
    () => {
        "uint8 INT8    = 1\nuint8 UINT8   = 2\nuint8 INT16   = 3\nuint8 UINT16  = 4\n\
         uint8 INT32   = 5\nuint8 UINT32  = 6\nuint8 FLOAT32 = 7\nuint8 FLOAT64 = 8\n\
         string name\nuint32 offset\nuint8  datatype\nuint32 count\n"
    };
}
macro_rules! point_cloud2_def {
    () => {
        "Header header\nuint32 height\nuint32 width\nPointField[] fields\nbool is_bigendian\n\
         uint32 point_step\nuint32 row_step\nuint8[] data\nbool is_dense\n"
    };
}
macro_rules! goal_id_def {
    () => {
        "time stamp\nstring id\n"
    };
}
macro_rules! goal_status_def {
    () => {
        "GoalID goal_id\nuint8 status\nuint8 PENDING = 0\nuint8 ACTIVE = 1\nuint8 PREEMPTED = 2\n\
         uint8 SUCCEEDED = 3\nuint8 ABORTED = 4\nuint8 REJECTED = 5\nuint8 PREEMPTING = 6\n\
         uint8 RECALLING = 7\nuint8 RECALLED = 8\nuint8 LOST = 9\nstring text\n"
    };
}
/// The sections every type holding a `sensor_msgs/PointCloud2` needs.
macro_rules! cloud_sections {
    () => {
        concat!(
            sep!(),
            "sensor_msgs/PointCloud2\n",
            point_cloud2_def!(),
            sep!(),
            "std_msgs/Header\n",
            header_def!(),
            sep!(),
            "sensor_msgs/PointField\n",
            point_field_def!(),
            sep!(),
            "geometry_msgs/Point\n",
            point_def!(),
            sep!(),
            "geometry_msgs/Vector3\n",
            point_def!()
        )
    };
}
macro_rules! grasp_input_def {
    () => {
        include_str!("../ros1/haf_grasping/msg/GraspInput.msg")
    };
}
macro_rules! grasp_output_def {
    () => {
        include_str!("../ros1/haf_grasping/msg/GraspOutput.msg")
    };
}
macro_rules! status_sections {
    () => {
        concat!(
            sep!(),
            "actionlib_msgs/GoalStatus\n",
            goal_status_def!(),
            sep!(),
            "actionlib_msgs/GoalID\n",
            goal_id_def!()
        )
    };
}

macro_rules! ros_message {
    ($t:ty, $name:expr, $md5:expr, $def:expr) => {
        impl RosMessageType for $t {
            const DESCRIPTION: MessageDescriptor =
                MessageDescriptor::new::<Self>($name, $md5, $def, "", &[0; 32]);
        }
    };
}

/// `time`: seconds and nanoseconds since the epoch.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Time {
    /// Whole seconds.
    pub secs: u32,
    /// Nanoseconds past `secs`.
    pub nsecs: u32,
}

impl Time {
    /// The current wall-clock time (ROS 1 without simulated time).
    pub fn now() -> Self {
        let d = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .unwrap_or_default();
        Time {
            secs: d.as_secs() as u32,
            nsecs: d.subsec_nanos(),
        }
    }
}

/// `duration`: signed seconds and nanoseconds.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Duration {
    /// Whole seconds.
    pub secs: i32,
    /// Nanoseconds (added to `secs`).
    pub nsecs: i32,
}

impl Duration {
    /// The duration in seconds.
    pub fn seconds(&self) -> f64 {
        self.secs as f64 + self.nsecs as f64 * 1e-9
    }
}

/// `std_msgs/Header`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// Sequence number (filled by the publisher).
    pub seq: u32,
    /// Acquisition time.
    pub stamp: Time,
    /// The coordinate frame of the data.
    pub frame_id: String,
}
ros_message!(
    Header,
    "std_msgs/Header",
    "2176decaecbce78abc3b96ef049fabed",
    header_def!()
);

/// `std_msgs/String`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct StringMsg {
    /// The text.
    pub data: String,
}
ros_message!(
    StringMsg,
    "std_msgs/String",
    "992ce8a1687cec8c8bd883ec73ca41d1",
    "string data\n"
);

/// `geometry_msgs/Point` (metres).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Point {
    /// x (m).
    pub x: f64,
    /// y (m).
    pub y: f64,
    /// z (m).
    pub z: f64,
}
ros_message!(
    Point,
    "geometry_msgs/Point",
    "4a842b65f413084dc2b10fb484ea7f17",
    point_def!()
);

/// `geometry_msgs/Vector3`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Vector3 {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
}
ros_message!(
    Vector3,
    "geometry_msgs/Vector3",
    "4a842b65f413084dc2b10fb484ea7f17",
    point_def!()
);

/// `sensor_msgs/PointField`: one channel of a [`PointCloud2`] point.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PointField {
    /// The channel's name (`x`, `y`, `z`, `rgb`, ...).
    pub name: String,
    /// Byte offset of the channel in a point.
    pub offset: u32,
    /// One of the `PointField::*` datatype constants (1 = INT8 .. 8 = FLOAT64).
    pub datatype: u8,
    /// Number of elements (1 for a scalar).
    pub count: u32,
}
ros_message!(
    PointField,
    "sensor_msgs/PointField",
    "268eacb2962780ceac86cbd17e328150",
    point_field_def!()
);

impl PointField {
    /// `int8`.
    pub const INT8: u8 = 1;
    /// `uint8`.
    pub const UINT8: u8 = 2;
    /// `int16`.
    pub const INT16: u8 = 3;
    /// `uint16`.
    pub const UINT16: u8 = 4;
    /// `int32`.
    pub const INT32: u8 = 5;
    /// `uint32`.
    pub const UINT32: u8 = 6;
    /// `float32`.
    pub const FLOAT32: u8 = 7;
    /// `float64`.
    pub const FLOAT64: u8 = 8;
}

/// `sensor_msgs/PointCloud2`: points as a binary blob described by `fields`.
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
    pub data: Vec<u8>,
    /// True when no point is invalid (NaN).
    pub is_dense: bool,
}
ros_message!(
    PointCloud2,
    "sensor_msgs/PointCloud2",
    "1158d486dd51d683ce2f1be655c3c181",
    concat!(
        point_cloud2_def!(),
        sep!(),
        "std_msgs/Header\n",
        header_def!(),
        sep!(),
        "sensor_msgs/PointField\n",
        point_field_def!()
    )
);

/// `actionlib_msgs/GoalID`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct GoalId {
    /// When the goal was requested.
    pub stamp: Time,
    /// The goal's unique id.
    pub id: String,
}
ros_message!(
    GoalId,
    "actionlib_msgs/GoalID",
    "302881f31927c1df708a2dbab0e80ee8",
    goal_id_def!()
);

/// `actionlib_msgs/GoalStatus`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct GoalStatus {
    /// Which goal.
    pub goal_id: GoalId,
    /// One of the `GoalStatus::*` constants.
    pub status: u8,
    /// Free text for the user.
    pub text: String,
}
ros_message!(
    GoalStatus,
    "actionlib_msgs/GoalStatus",
    "d388f9b87b3c471f784434d671988d4a",
    concat!(
        goal_status_def!(),
        sep!(),
        "actionlib_msgs/GoalID\n",
        goal_id_def!()
    )
);

impl GoalStatus {
    /// Accepted, not yet processed.
    pub const PENDING: u8 = 0;
    /// Being processed.
    pub const ACTIVE: u8 = 1;
    /// Cancelled after it started.
    pub const PREEMPTED: u8 = 2;
    /// Done.
    pub const SUCCEEDED: u8 = 3;
    /// Failed while processing.
    pub const ABORTED: u8 = 4;
    /// Refused without processing.
    pub const REJECTED: u8 = 5;
    /// Cancelled before it started.
    pub const RECALLED: u8 = 8;
}

/// `actionlib_msgs/GoalStatusArray`: the action server's periodic status.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct GoalStatusArray {
    /// Time of the report.
    pub header: Header,
    /// The goals the server knows about.
    pub status_list: Vec<GoalStatus>,
}
ros_message!(
    GoalStatusArray,
    "actionlib_msgs/GoalStatusArray",
    "8b2b82f13216d0a8ea88bd3af735e619",
    concat!(
        "Header header\nGoalStatus[] status_list\n",
        sep!(),
        "std_msgs/Header\n",
        header_def!(),
        status_sections!()
    )
);

/// `haf_grasping/GraspInput`: a cloud and where and how to search it.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct GraspInput {
    /// The scene's points.
    pub input_pc: PointCloud2,
    /// The frame the caller wants the answer in (see docs/ros.md: no tf here).
    pub goal_frame_id: String,
    /// Centre of the search rectangle, in the cloud's frame (m).
    pub grasp_area_center: Point,
    /// Search box along x in centimetres, haf_grasping's way: the search area plus 14 (32 = 18 cm).
    pub grasp_area_length_x: f32,
    /// Search box along y in centimetres (44 = 30 cm).
    pub grasp_area_length_y: f32,
    /// How long the search may take.
    pub max_calculation_time: Duration,
    /// haf_grasping's early stop once a top grasp is found.
    pub show_only_best_grasp: bool,
    /// Minimum `eval` of an answer.
    pub threshold_grasp_evaluation: i32,
    /// Direction the gripper approaches from.
    pub approach_vector: Vector3,
    /// haf_grasping's pre-gripper opening factor (only 1 is supported).
    pub gripper_opening_width: i32,
}
ros_message!(
    GraspInput,
    "haf_grasping/GraspInput",
    "7fc0ab7dae77f5f03563273dd280b0a3",
    concat!(grasp_input_def!(), cloud_sections!())
);

/// `haf_grasping/GraspOutput`: the best grasp.
#[allow(non_snake_case)]
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct GraspOutput {
    /// Frame and time of the points below.
    pub header: Header,
    /// The grasp's evaluation (haf_grasping: vote sum - 20, at most 99).
    pub eval: i32,
    /// First finger point (m).
    pub graspPoint1: Point,
    /// Second finger point (m).
    pub graspPoint2: Point,
    /// Midpoint of the fingers (m).
    pub averagedGraspPoint: Point,
    /// Approach direction.
    pub approachVector: Vector3,
    /// Gripper roll about the approach (radians).
    pub roll: f32,
}
ros_message!(
    GraspOutput,
    "haf_grasping/GraspOutput",
    "5d81f8c795c680629cc920340e4f0008",
    concat!(
        grasp_output_def!(),
        sep!(),
        "std_msgs/Header\n",
        header_def!(),
        sep!(),
        "geometry_msgs/Point\n",
        point_def!(),
        sep!(),
        "geometry_msgs/Vector3\n",
        point_def!()
    )
);

/// `haf_grasping/CalcGraspPointsServerGoal`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct CalcGraspPointsServerGoal {
    /// The request.
    pub graspinput: GraspInput,
}
ros_message!(
    CalcGraspPointsServerGoal,
    "haf_grasping/CalcGraspPointsServerGoal",
    "8c521947ebce668f8c8bdb6ccc835205",
    concat!(
        "GraspInput graspinput\n",
        sep!(),
        "haf_grasping/GraspInput\n",
        grasp_input_def!(),
        cloud_sections!()
    )
);

/// `haf_grasping/CalcGraspPointsServerResult`.
#[allow(non_snake_case)]
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct CalcGraspPointsServerResult {
    /// The answer.
    pub graspOutput: GraspOutput,
}
ros_message!(
    CalcGraspPointsServerResult,
    "haf_grasping/CalcGraspPointsServerResult",
    "4d60c1e64258adfc60c950e0e4e2bab1",
    concat!(
        "GraspOutput graspOutput\n",
        sep!(),
        "haf_grasping/GraspOutput\n",
        grasp_output_def!(),
        sep!(),
        "std_msgs/Header\n",
        header_def!(),
        sep!(),
        "geometry_msgs/Point\n",
        point_def!(),
        sep!(),
        "geometry_msgs/Vector3\n",
        point_def!()
    )
);

/// `haf_grasping/CalcGraspPointsServerFeedback`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct CalcGraspPointsServerFeedback {
    /// Progress text.
    pub feedback: StringMsg,
}
ros_message!(
    CalcGraspPointsServerFeedback,
    "haf_grasping/CalcGraspPointsServerFeedback",
    "be452bdb25132e643f85b55a53a6b2e3",
    concat!(
        "std_msgs/String feedback\n",
        sep!(),
        "std_msgs/String\n",
        "string data\n"
    )
);

/// `haf_grasping/CalcGraspPointsServerActionGoal`: the goal topic's message.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct CalcGraspPointsServerActionGoal {
    /// Time of the request.
    pub header: Header,
    /// The goal's id.
    pub goal_id: GoalId,
    /// The goal.
    pub goal: CalcGraspPointsServerGoal,
}
ros_message!(
    CalcGraspPointsServerActionGoal,
    "haf_grasping/CalcGraspPointsServerActionGoal",
    "38bb5a53c06a9410f41de298e209e6e5",
    concat!(
        "Header header\nactionlib_msgs/GoalID goal_id\nCalcGraspPointsServerGoal goal\n",
        sep!(),
        "std_msgs/Header\n",
        header_def!(),
        sep!(),
        "actionlib_msgs/GoalID\n",
        goal_id_def!(),
        sep!(),
        "haf_grasping/CalcGraspPointsServerGoal\n",
        "GraspInput graspinput\n",
        sep!(),
        "haf_grasping/GraspInput\n",
        grasp_input_def!(),
        cloud_sections!()
    )
);

/// `haf_grasping/CalcGraspPointsServerActionResult`: the result topic's message.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct CalcGraspPointsServerActionResult {
    /// Time of the answer.
    pub header: Header,
    /// The goal's final status.
    pub status: GoalStatus,
    /// The answer.
    pub result: CalcGraspPointsServerResult,
}
ros_message!(
    CalcGraspPointsServerActionResult,
    "haf_grasping/CalcGraspPointsServerActionResult",
    "34dc84da2bf4ab568a82ae0a853bc4f9",
    concat!(
        "Header header\nactionlib_msgs/GoalStatus status\nCalcGraspPointsServerResult result\n",
        sep!(),
        "std_msgs/Header\n",
        header_def!(),
        status_sections!(),
        sep!(),
        "haf_grasping/CalcGraspPointsServerResult\n",
        "GraspOutput graspOutput\n",
        sep!(),
        "haf_grasping/GraspOutput\n",
        grasp_output_def!(),
        sep!(),
        "geometry_msgs/Point\n",
        point_def!(),
        sep!(),
        "geometry_msgs/Vector3\n",
        point_def!()
    )
);

/// `haf_grasping/CalcGraspPointsServerActionFeedback`: the feedback topic's message.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct CalcGraspPointsServerActionFeedback {
    /// Time of the report.
    pub header: Header,
    /// The goal's status.
    pub status: GoalStatus,
    /// The progress.
    pub feedback: CalcGraspPointsServerFeedback,
}
ros_message!(
    CalcGraspPointsServerActionFeedback,
    "haf_grasping/CalcGraspPointsServerActionFeedback",
    "b4cb210609601317f8a72e91950d4c0b",
    concat!(
        "Header header\nactionlib_msgs/GoalStatus status\nCalcGraspPointsServerFeedback feedback\n",
        sep!(),
        "std_msgs/Header\n",
        header_def!(),
        status_sections!(),
        sep!(),
        "haf_grasping/CalcGraspPointsServerFeedback\n",
        "std_msgs/String feedback\n",
        sep!(),
        "std_msgs/String\n",
        "string data\n"
    )
);

/// The MD5 sum of every `set_*` service's response, `bool result`.
pub const SET_RESPONSE_MD5: &str = "eb13ac1f1354ccecb7941ee8fa2192e8";

/// A haf_grasping `set_*` service: its request and response messages (the response is always
/// `bool result`) and the service type.
macro_rules! haf_service {
    ($srv:ident, $req:ident, $resp:ident, $name:expr, $md5:expr, $req_md5:expr, $req_def:expr,
     { $($(#[$m:meta])* $field:ident : $ty:ty),* }) => {
        #[doc = concat!("Request of `", $name, "`.")]
        #[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
        pub struct $req {
            $($(#[$m])* pub $field: $ty,)*
        }
        ros_message!($req, concat!($name, "Request"), $req_md5, $req_def);
        #[doc = concat!("Response of `", $name, "`.")]
        #[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
        pub struct $resp {
            /// Whether the value was taken.
            pub result: bool,
        }
        ros_message!($resp, concat!($name, "Response"), SET_RESPONSE_MD5, "bool result\n");
        #[doc = concat!("The service `", $name, "`.")]
        #[derive(Debug)]
        pub struct $srv;
        impl RosServiceType for $srv {
            const ROS_SERVICE_NAME: &'static str = $name;
            const MD5SUM: &'static str = $md5;
            type Request = $req;
            type Response = $resp;
        }
    };
}

haf_service!(GraspSearchCenter, GraspSearchCenterRequest, GraspSearchCenterResponse,
    "haf_grasping/GraspSearchCenter",
    "2e7151a3ec270e58847862555bffd4c4", "8ea95ef8571fb59e1b8121fdcd68963c",
    concat!("geometry_msgs/Point graspsearchcenter\n", sep!(), "geometry_msgs/Point\n", point_def!()),
    { /// The new search centre (m, in the clouds' frame).
      graspsearchcenter: Point });
haf_service!(GraspSearchRectangleSize, GraspSearchRectangleSizeRequest,
    GraspSearchRectangleSizeResponse, "haf_grasping/GraspSearchRectangleSize",
    "10248c1006719d0893af769fe3ad61ba", "5e9aa228a0f1d0fd7362424bd5a57ae8",
    "int32 grasp_search_size_x\nint32 grasp_search_size_y\n",
    { /// Search area along x (cm, the area itself: 18 by default).
      grasp_search_size_x: i32,
      /// Search area along y (cm, 30 by default).
      grasp_search_size_y: i32 });
haf_service!(GraspCalculationTimeMax, GraspCalculationTimeMaxRequest,
    GraspCalculationTimeMaxResponse, "haf_grasping/GraspCalculationTimeMax",
    "fe39c4e255168ec5afaa585fcfbd448f", "08b29bcfc2f5ed2f5016420098e04b4c",
    "duration max_calculation_time\n",
    { /// The time limit.
      max_calculation_time: Duration });
haf_service!(GraspApproachVector, GraspApproachVectorRequest, GraspApproachVectorResponse,
    "haf_grasping/GraspApproachVector",
    "bf44c4c96f0e3a32358147d8b8f8d0e4", "f859cdbd92082a08065de5cee9d28337",
    concat!("geometry_msgs/Vector3 approach_vector\n", sep!(), "geometry_msgs/Vector3\n", point_def!()),
    { /// The approach direction.
      approach_vector: Vector3 });
haf_service!(ShowOnlyBestGrasp, ShowOnlyBestGraspRequest, ShowOnlyBestGraspResponse,
    "haf_grasping/ShowOnlyBestGrasp",
    "c13d71448b4276a64c7f5417c0cd390a", "2884e314840573d98e3fd64b18c919d8",
    "bool show_only_best_grasp\n",
    { /// haf_grasping's early stop.
      show_only_best_grasp: bool });
haf_service!(GraspPreGripperOpeningWidth, GraspPreGripperOpeningWidthRequest,
    GraspPreGripperOpeningWidthResponse, "haf_grasping/GraspPreGripperOpeningWidth",
    "01233f977ab6b3bc3035826d00041c09", "d0f2ffb7339463e86d9c2a177592739e",
    "int32 gripper_opening_width\n",
    { /// The opening factor (only 1 is supported).
      gripper_opening_width: i32 });

#[cfg(test)]
mod tests;
