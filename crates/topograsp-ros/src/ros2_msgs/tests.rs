//! The Rust types against their definitions: topograsp_msgs' `.msg`/`.srv` files in
//! `ros/topograsp_msgs/` are parsed, the standard types against their ROS 2 (Jazzy) field
//! lists, and each struct's serde layout (traced with serde-reflection: field names, order and
//! wire types) must be exactly that list.

use std::collections::BTreeMap;

use serde_reflection::{ContainerFormat, Format, Samples, Tracer, TracerConfig};

use super::*;

/// The standard types' definitions (ROS 2 Jazzy, comments and constants left out).
const STANDARD: &[(&str, &str)] = &[
    ("builtin_interfaces/Time", "int32 sec\nuint32 nanosec"),
    ("builtin_interfaces/Duration", "int32 sec\nuint32 nanosec"),
    (
        "std_msgs/Header",
        "builtin_interfaces/Time stamp\nstring frame_id",
    ),
    ("geometry_msgs/Point", "float64 x\nfloat64 y\nfloat64 z"),
    ("geometry_msgs/Vector3", "float64 x\nfloat64 y\nfloat64 z"),
    (
        "geometry_msgs/Quaternion",
        "float64 x\nfloat64 y\nfloat64 z\nfloat64 w",
    ),
    (
        "geometry_msgs/Pose",
        "geometry_msgs/Point position\ngeometry_msgs/Quaternion orientation",
    ),
    (
        "std_msgs/ColorRGBA",
        "float32 r\nfloat32 g\nfloat32 b\nfloat32 a",
    ),
    (
        "sensor_msgs/PointField",
        "string name\nuint32 offset\nuint8 datatype\nuint32 count",
    ),
    (
        "sensor_msgs/PointCloud2",
        "std_msgs/Header header\nuint32 height\nuint32 width\nsensor_msgs/PointField[] fields\n\
         bool is_bigendian\nuint32 point_step\nuint32 row_step\nuint8[] data\nbool is_dense",
    ),
    (
        "sensor_msgs/CompressedImage",
        "std_msgs/Header header\nstring format\nuint8[] data",
    ),
    ("visualization_msgs/UVCoordinate", "float32 u\nfloat32 v"),
    (
        "visualization_msgs/MeshFile",
        "string filename\nuint8[] data",
    ),
    (
        "visualization_msgs/Marker",
        "std_msgs/Header header\nstring ns\nint32 id\nint32 type\nint32 action\n\
         geometry_msgs/Pose pose\ngeometry_msgs/Vector3 scale\nstd_msgs/ColorRGBA color\n\
         builtin_interfaces/Duration lifetime\nbool frame_locked\ngeometry_msgs/Point[] points\n\
         std_msgs/ColorRGBA[] colors\nstring texture_resource\n\
         sensor_msgs/CompressedImage texture\nvisualization_msgs/UVCoordinate[] uv_coordinates\n\
         string text\nstring mesh_resource\nvisualization_msgs/MeshFile mesh_file\n\
         bool mesh_use_embedded_materials",
    ),
    (
        "visualization_msgs/MarkerArray",
        "visualization_msgs/Marker[] markers",
    ),
];

/// ROS type -> the Rust struct that serde-reflection names.
const RUST_NAME: &[(&str, &str)] = &[
    ("builtin_interfaces/Time", "Time"),
    ("builtin_interfaces/Duration", "Duration"),
    ("std_msgs/Header", "Header"),
    ("geometry_msgs/Point", "Point"),
    ("geometry_msgs/Vector3", "Vector3"),
    ("geometry_msgs/Quaternion", "Quaternion"),
    ("geometry_msgs/Pose", "Pose"),
    ("std_msgs/ColorRGBA", "ColorRGBA"),
    ("sensor_msgs/PointField", "PointField"),
    ("sensor_msgs/PointCloud2", "PointCloud2"),
    ("sensor_msgs/CompressedImage", "CompressedImage"),
    ("visualization_msgs/UVCoordinate", "UvCoordinate"),
    ("visualization_msgs/MeshFile", "MeshFile"),
    ("visualization_msgs/Marker", "Marker"),
    ("visualization_msgs/MarkerArray", "MarkerArray"),
    ("topograsp_msgs/Grasp", "Grasp"),
    ("topograsp_msgs/GraspArray", "GraspArray"),
    ("topograsp_msgs/PlanGrasps_Request", "PlanGraspsRequest"),
    ("topograsp_msgs/PlanGrasps_Response", "PlanGraspsResponse"),
];

/// (type, name) of each field of a `.msg` text: comments, blank lines and constants
/// (`TYPE NAME=VALUE`) skipped; a type without a package is `package`'s.
fn parse_msg(text: &str, package: &str) -> Vec<(String, String)> {
    text.lines()
        .map(|l| l.split('#').next().unwrap().trim())
        .filter(|l| !l.is_empty() && !l.contains('='))
        .map(|l| {
            let mut it = l.split_whitespace();
            let (ty, name) = (it.next().unwrap(), it.next().unwrap());
            assert!(
                it.next().is_none(),
                "{l:?}: a default value is not expected"
            );
            let (base, array) = match ty.strip_suffix("[]") {
                Some(b) => (b, "[]"),
                None => (ty, ""),
            };
            let base = if base.contains('/') || is_primitive(base) {
                base.to_string()
            } else {
                format!("{package}/{base}")
            };
            (format!("{base}{array}"), name.to_string())
        })
        .collect()
}

fn is_primitive(t: &str) -> bool {
    matches!(
        t,
        "bool"
            | "byte"
            | "char"
            | "int8"
            | "uint8"
            | "int16"
            | "uint16"
            | "int32"
            | "uint32"
            | "int64"
            | "uint64"
            | "float32"
            | "float64"
            | "string"
    )
}

/// The serde format a ROS field type must have.
fn format_of(ty: &str) -> Format {
    if ty == "uint8[]" {
        // serde_bytes: one length and the bytes, as CDR's sequence<octet>.
        return Format::Bytes;
    }
    if let Some(inner) = ty.strip_suffix("[]") {
        return Format::Seq(Box::new(format_of(inner)));
    }
    match ty {
        "bool" => Format::Bool,
        "int8" => Format::I8,
        "uint8" => Format::U8,
        "int16" => Format::I16,
        "uint16" => Format::U16,
        "int32" => Format::I32,
        "uint32" => Format::U32,
        "int64" => Format::I64,
        "uint64" => Format::U64,
        "float32" => Format::F32,
        "float64" => Format::F64,
        "string" => Format::Str,
        t => Format::TypeName(
            RUST_NAME
                .iter()
                .find(|(r, _)| *r == t)
                .unwrap_or_else(|| panic!("no Rust type for {t}"))
                .1
                .to_string(),
        ),
    }
}

fn registry() -> BTreeMap<String, ContainerFormat> {
    let mut tracer = Tracer::new(TracerConfig::default());
    let samples = Samples::new();
    tracer.trace_type::<PlanGraspsRequest>(&samples).unwrap();
    tracer.trace_type::<PlanGraspsResponse>(&samples).unwrap();
    tracer.trace_type::<MarkerArray>(&samples).unwrap();
    tracer.registry().unwrap()
}

fn check(
    registry: &BTreeMap<String, ContainerFormat>,
    ros_type: &str,
    fields: &[(String, String)],
) {
    let rust = RUST_NAME.iter().find(|(r, _)| *r == ros_type).unwrap().1;
    let Some(ContainerFormat::Struct(got)) = registry.get(rust) else {
        panic!(
            "{rust} ({ros_type}) is not a traced struct: {:?}",
            registry.get(rust)
        );
    };
    let got: Vec<(String, Format)> = got
        .iter()
        .map(|n| (n.name.clone(), n.value.clone()))
        .collect();
    let want: Vec<(String, Format)> = fields
        .iter()
        .map(|(ty, name)| (name.clone(), format_of(ty)))
        .collect();
    assert_eq!(got, want, "{rust} against {ros_type}");
}

fn package_file(rel: &str) -> String {
    let path = format!(
        "{}/../../ros/topograsp_msgs/{rel}",
        env!("CARGO_MANIFEST_DIR")
    );
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

#[test]
fn topograsp_msgs_files_match_the_rust_types() {
    let reg = registry();
    let grasp = parse_msg(&package_file("msg/Grasp.msg"), "topograsp_msgs");
    assert_eq!(grasp.len(), 7);
    check(&reg, "topograsp_msgs/Grasp", &grasp);
    let array = parse_msg(&package_file("msg/GraspArray.msg"), "topograsp_msgs");
    assert_eq!(
        array,
        [
            ("std_msgs/Header".to_string(), "header".to_string()),
            ("topograsp_msgs/Grasp[]".into(), "grasps".into())
        ]
    );
    check(&reg, "topograsp_msgs/GraspArray", &array);
    let srv = package_file("srv/PlanGrasps.srv");
    let parts: Vec<&str> = srv.split("\n---\n").collect();
    assert_eq!(parts.len(), 2, "one --- line between request and response");
    let request = parse_msg(parts[0], "topograsp_msgs");
    assert_eq!(
        request[0],
        ("sensor_msgs/PointCloud2".into(), "cloud".into())
    );
    check(&reg, "topograsp_msgs/PlanGrasps_Request", &request);
    check(
        &reg,
        "topograsp_msgs/PlanGrasps_Response",
        &parse_msg(parts[1], "topograsp_msgs"),
    );
}

#[test]
fn standard_types_match_their_ros2_definitions() {
    let reg = registry();
    for (ros_type, def) in STANDARD {
        let package = ros_type.split('/').next().unwrap();
        check(&reg, ros_type, &parse_msg(def, package));
    }
}

#[test]
fn the_interface_package_lists_its_files_and_dependencies() {
    let cmake = package_file("CMakeLists.txt");
    for f in [
        "\"msg/Grasp.msg\"",
        "\"msg/GraspArray.msg\"",
        "\"srv/PlanGrasps.srv\"",
    ] {
        assert!(cmake.contains(f), "CMakeLists.txt lacks {f}");
    }
    assert!(cmake.contains("DEPENDENCIES geometry_msgs sensor_msgs std_msgs"));
    let xml = package_file("package.xml");
    assert!(xml.contains("<name>topograsp_msgs</name>"));
    assert!(xml.contains("<member_of_group>rosidl_interface_packages</member_of_group>"));
    for d in ["geometry_msgs", "sensor_msgs", "std_msgs"] {
        assert!(
            xml.contains(&format!("<depend>{d}</depend>")),
            "package.xml lacks {d}"
        );
    }
}

#[test]
fn parse_msg_reads_types_arrays_packages_and_skips_comments_and_constants() {
    let got = parse_msg(
        "# a comment\n\nint32 KIND=3\nGrasp[] grasps  # trailing\nuint8[] data\nstd_msgs/Header header\n",
        "topograsp_msgs",
    );
    assert_eq!(
        got,
        [
            ("topograsp_msgs/Grasp[]".to_string(), "grasps".to_string()),
            ("uint8[]".into(), "data".into()),
            ("std_msgs/Header".into(), "header".into()),
        ]
    );
}
