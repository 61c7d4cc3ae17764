//! `topograsp-ros ros2`'s bad options: exit status 2 and a message naming the option, before
//! any DDS traffic.

use std::process::Command;

fn run(args: &[&str], env: &[(&str, &str)]) -> (i32, String) {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_topograsp-ros"));
    cmd.arg("ros2").args(args).env_remove("ROS_DOMAIN_ID");
    for (k, v) in env {
        cmd.env(k, v);
    }
    let out = cmd.output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn bad_options_are_errors_naming_them() {
    let (code, err) = run(&["--haf-grasping-compat"], &[]);
    assert_eq!(code, 2);
    assert_eq!(
        err.trim(),
        "error: --haf-grasping-compat is for the ROS 1 drop-in (topograsp-ros ros1); the ROS 2 \
         node answers with topograsp's planner and any topograsp or libsvm model"
    );
    let (code, err) = run(&[], &[("ROS_DOMAIN_ID", "seven")]);
    assert_eq!(code, 2);
    assert!(
        err.starts_with("error: $ROS_DOMAIN_ID \"seven\": expected a domain number (0..=232)"),
        "{err}"
    );
    let (code, err) = run(&["--domain-id", "500"], &[]);
    assert_eq!(code, 2);
    assert_eq!(
        err.trim(),
        "error: domain 500: expected a ROS 2 domain id in 0..=232"
    );
    let (code, err) = run(&["--area", "18"], &[]);
    assert_eq!(code, 2);
    assert_eq!(
        err.trim(),
        "error: --area \"18\": expected XxY in centimetres, e.g. 18x30"
    );
    let (code, err) = run(&["--area", "0x30"], &[]);
    assert_eq!(code, 2);
    assert_eq!(
        err.trim(),
        "error: --area \"0x30\": \"0\" is not a positive, finite number of centimetres"
    );
    let (code, err) = run(&["--model", "/nonexistent/model.tgm"], &[]);
    assert_eq!(code, 2);
    // printed as the topograsp CLI prints errors: each cause once, on a line of its own
    let reason = std::fs::File::open("/nonexistent/model.tgm").unwrap_err();
    assert_eq!(
        err.trim(),
        format!("error: reading /nonexistent/model.tgm\n  caused by: {reason}")
    );
    let (code, err) = run(&["--ros-args", "-r", "cloud:=/camera"], &[]);
    assert_eq!(code, 2);
    assert!(err.contains("topic remapping is not supported"), "{err}");
}
