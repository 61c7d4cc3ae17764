//! The message types' MD5 sums, computed from their definition text as ROS does, against the
//! sums of haf_grasping's own generated types in ../shared/haf/README.md.

use super::*;
use roslibrust_common::md5sum::from_message_definition;

fn readme() -> String {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/haf/README.md");
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// The README's `| haf_grasping/Type | md5 |` rows, and its service row pairs.
fn readme_sums() -> Vec<(String, String)> {
    let text = readme();
    let mut out = Vec::new();
    for line in text.lines() {
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        if cells.len() < 3 {
            continue;
        }
        if let Some(name) = cells[1].strip_prefix("service ") {
            let names: Vec<&str> = name.split(" / ").collect();
            let sums: Vec<&str> = cells[2].split(" / ").collect();
            assert_eq!(names.len(), sums.len(), "{line}");
            for (n, s) in names.iter().zip(sums) {
                out.push((format!("haf_grasping/{n}"), s.to_string()));
            }
        } else if cells[1].starts_with("haf_grasping/") {
            out.push((cells[1].to_string(), cells[2].to_string()));
        }
    }
    out
}

fn computed<T: RosMessageType>() -> (String, String) {
    let d = T::DESCRIPTION;
    let sum = from_message_definition(d.ros_type_name, d.definition)
        .unwrap_or_else(|e| panic!("{}: {e}", d.ros_type_name));
    assert_eq!(
        sum, d.md5sum,
        "{}: the declared sum is not its definition's",
        d.ros_type_name
    );
    (d.ros_type_name.to_string(), sum)
}

/// A message's MD5 text as genmsg builds it: comments and blank lines dropped, each field of a
/// message type written with that type's sum instead of its name. Enough for the `set_*`
/// services' one-line requests (no constants, nested types only geometry_msgs).
fn md5_text(root: &str) -> String {
    let nested = |t: &str| match t {
        "geometry_msgs/Point" => Some(Point::DESCRIPTION.md5sum),
        "geometry_msgs/Vector3" => Some(Vector3::DESCRIPTION.md5sum),
        _ => None,
    };
    let mut lines = Vec::new();
    for line in root.split("\n=====").next().unwrap().lines() {
        let line = line.split('#').next().unwrap().trim();
        if line.is_empty() {
            continue;
        }
        let (ty, name) = line.split_once(char::is_whitespace).unwrap();
        let ty = nested(ty).unwrap_or(ty);
        lines.push(format!("{ty} {}", name.trim()));
    }
    lines.join("\n")
}

/// A service's sum as genmsg computes it: the MD5 of the request's MD5 text directly followed
/// by the response's.
fn computed_service<S: RosServiceType>() -> (String, String) {
    computed::<S::Request>();
    computed::<S::Response>();
    let text = md5_text(S::Request::DESCRIPTION.definition)
        + &md5_text(S::Response::DESCRIPTION.definition);
    let sum = format!("{:x}", md5::compute(text.as_bytes()));
    assert_eq!(sum, S::MD5SUM, "{}", S::ROS_SERVICE_NAME);
    (S::ROS_SERVICE_NAME.to_string(), sum)
}

#[test]
fn every_haf_grasping_type_has_haf_graspings_md5_sum() {
    let ours = [
        computed::<GraspInput>(),
        computed::<GraspOutput>(),
        computed::<CalcGraspPointsServerGoal>(),
        computed::<CalcGraspPointsServerResult>(),
        computed::<CalcGraspPointsServerFeedback>(),
        computed::<CalcGraspPointsServerActionGoal>(),
        computed::<CalcGraspPointsServerActionResult>(),
        computed::<CalcGraspPointsServerActionFeedback>(),
        computed_service::<GraspSearchCenter>(),
        computed_service::<GraspSearchRectangleSize>(),
        computed_service::<GraspCalculationTimeMax>(),
        computed_service::<GraspApproachVector>(),
        computed_service::<ShowOnlyBestGrasp>(),
        computed_service::<GraspPreGripperOpeningWidth>(),
    ];
    let theirs = readme_sums();
    // The README lists 9 message types and 6 services; the action type itself
    // (CalcGraspPointsServerAction) is never sent on the wire, so it has no Rust type.
    assert_eq!(theirs.len(), 15, "{theirs:?}");
    for (name, sum) in &ours {
        let want = theirs
            .iter()
            .find(|(n, _)| n == name)
            .unwrap_or_else(|| panic!("{name} is not in the README"));
        assert_eq!(sum, &want.1, "{name}");
    }
    assert!(theirs
        .iter()
        .any(|(n, _)| n == "haf_grasping/CalcGraspPointsServerAction"));
}

#[test]
fn standard_types_have_their_well_known_sums() {
    // The sums of Debian's ROS 1 packages (python3-sensor-msgs, ... `_md5sum`).
    for (name, sum) in [
        computed::<Header>(),
        computed::<StringMsg>(),
        computed::<Point>(),
        computed::<Vector3>(),
        computed::<PointField>(),
        computed::<PointCloud2>(),
        computed::<GoalId>(),
        computed::<GoalStatus>(),
        computed::<GoalStatusArray>(),
    ] {
        let want = match name.as_str() {
            "std_msgs/Header" => "2176decaecbce78abc3b96ef049fabed",
            "std_msgs/String" => "992ce8a1687cec8c8bd883ec73ca41d1",
            "geometry_msgs/Point" | "geometry_msgs/Vector3" => "4a842b65f413084dc2b10fb484ea7f17",
            "sensor_msgs/PointField" => "268eacb2962780ceac86cbd17e328150",
            "sensor_msgs/PointCloud2" => "1158d486dd51d683ce2f1be655c3c181",
            "actionlib_msgs/GoalID" => "302881f31927c1df708a2dbab0e80ee8",
            "actionlib_msgs/GoalStatus" => "d388f9b87b3c471f784434d671988d4a",
            "actionlib_msgs/GoalStatusArray" => "8b2b82f13216d0a8ea88bd3af735e619",
            other => panic!("{other}"),
        };
        assert_eq!(sum, want, "{name}");
    }
}

#[test]
fn definitions_shipped_for_clients_are_the_ones_compiled_in() {
    // The action file's three parts are the goal, result and feedback types' own text.
    let action = include_str!("../../ros1/haf_grasping/action/CalcGraspPointsServer.action");
    let parts: Vec<&str> = action.split("\n---\n").collect();
    assert_eq!(parts.len(), 3);
    let body = |t: &str| -> String {
        t.lines()
            .filter(|l| !l.trim_start().starts_with('#') && !l.trim().is_empty())
            .collect::<Vec<_>>()
            .join("\n")
    };
    let first = |d: &str| body(d.split("\n=====").next().unwrap());
    assert_eq!(
        body(parts[0]),
        first(CalcGraspPointsServerGoal::DESCRIPTION.definition)
    );
    assert_eq!(
        body(parts[1]),
        first(CalcGraspPointsServerResult::DESCRIPTION.definition)
    );
    assert_eq!(
        body(parts[2]),
        first(CalcGraspPointsServerFeedback::DESCRIPTION.definition)
    );
}
