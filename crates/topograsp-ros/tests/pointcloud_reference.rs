//! PointCloud2 messages built and serialised by ROS 1's own Python library
//! (`sensor_msgs.point_cloud2`, genpy; tests/ros1/reference_clouds.py) decode, through our
//! message type and `decode_xyz`, to exactly the points that library reads back from them.
//! Needs Debian's python3-sensor-msgs (scripts/apt-packages.txt): without it this FAILS.

use std::process::Command;

use topograsp_ros::msgs::PointCloud2;
use topograsp_ros::pointcloud::decode_xyz;

fn hex(s: &str) -> Vec<u8> {
    (0..s.len())
        .step_by(2)
        .map(|i| u8::from_str_radix(&s[i..i + 2], 16).unwrap())
        .collect()
}

#[test]
fn clouds_built_by_ros_point_cloud2_decode_to_its_points() {
    let script = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/ros1/reference_clouds.py"
    );
    let out = Command::new("/usr/bin/python3")
        .arg(script)
        .output()
        .unwrap_or_else(|e| panic!("/usr/bin/python3: {e}: install python3-sensor-msgs"));
    assert!(
        out.status.success(),
        "{script} failed (install Debian's python3-sensor-msgs python3-std-msgs python3-genpy, \
         listed in scripts/apt-packages.txt): {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let mut names = Vec::new();
    for line in text.lines() {
        let v: serde_json::Value = serde_json::from_str(line).unwrap();
        let name = v["name"].as_str().unwrap().to_string();
        let bytes = hex(v["hex"].as_str().unwrap());
        let msg: PointCloud2 =
            roslibrust_serde_rosmsg::from_slice_known_length(&bytes, bytes.len() as u32)
                .unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(msg.header.frame_id, "camera_depth_optical_frame", "{name}");
        assert_eq!(msg.header.seq, 3, "{name}");
        let want: Vec<[f32; 3]> = v["xyz"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| {
                let p: [f64; 3] = serde_json::from_value(p.clone()).unwrap();
                [p[0] as f32, p[1] as f32, p[2] as f32]
            })
            .collect();
        let got = decode_xyz(&msg).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(got.points, want, "{name}");
        let nan = if name == "xyzrgb_padded_nan" { 1 } else { 0 };
        assert_eq!(got.dropped_non_finite, nan, "{name}");
        // Our serialiser writes the same bytes back (the message type's field order is ROS's).
        let mut again = roslibrust_serde_rosmsg::to_vec(&msg).unwrap();
        again.drain(..4); // its 4-byte length prefix
        assert_eq!(again, bytes, "{name}");
        names.push(name);
    }
    assert_eq!(names, ["xyz32", "xyzrgb_padded_nan", "float64_organised"]);
}
