//! `topograsp-ros`: the ROS front ends of topograsp's planner (docs/ros.md). Its own binary so
//! the default `topograsp` binary does not carry a ROS client and an async runtime.

mod model;

use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use topograsp_ros::haf::HafServer;
use topograsp_ros::ros1::{self, Ros1Options};

#[derive(Debug, Parser)]
#[command(
    version,
    about = "ROS front ends of topograsp's grasp planner (see docs/ros.md)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// A drop-in for haf_grasping's ROS 1 action server: offers the action
    /// calc_grasppoints_svm_action_server (haf_grasping/CalcGraspPointsServerAction) and the
    /// /haf_grasping/set_* services, answering with topograsp's planner (or, with
    /// --haf-grasping-compat and haf_grasping's libsvm model, with haf_grasping's own search).
    /// Runs until Ctrl-C.
    Ros1(Ros1Args),
}

#[derive(Debug, clap::Args)]
struct Ros1Args {
    /// The ROS master (default: $ROS_MASTER_URI, else http://127.0.0.1:11311).
    #[arg(long, value_name = "URI")]
    master_uri: Option<String>,
    /// The node's name.
    #[arg(long, default_value = "/topograsp_haf_server")]
    node_name: String,
    /// The action's name (haf_grasping's by default).
    #[arg(long, default_value = ros1::ACTION_NAME)]
    action_name: String,
    /// Answer goals whose goal_frame_id differs from the cloud's frame, in the cloud's frame
    /// (this node has no tf; by default such goals are aborted with an explanation).
    #[arg(long)]
    ignore_goal_frame: bool,
    #[command(flatten)]
    model: model::ModelArgs,
}

fn ros1(a: Ros1Args) -> Result<ExitCode> {
    let master = a
        .master_uri
        .or_else(|| std::env::var("ROS_MASTER_URI").ok())
        .unwrap_or_else(|| "http://127.0.0.1:11311".into());
    // Advertise a loopback address unless the user chose one (ROS_IP / ROS_HOSTNAME), so peers
    // on other machines are not offered this node by default.
    if std::env::var_os("ROS_IP").is_none() && std::env::var_os("ROS_HOSTNAME").is_none() {
        std::env::set_var("ROS_IP", "127.0.0.1");
    }
    let model = a.model.load()?;
    let server = HafServer::new(model, a.model.haf_grasping_compat, a.ignore_goal_frame);
    let opts = Ros1Options {
        master_uri: master,
        node_name: a.node_name,
        action_name: a.action_name,
        service_namespace: ros1::SERVICE_NAMESPACE.into(),
    };
    let rt = tokio::runtime::Runtime::new().context("starting the async runtime")?;
    rt.block_on(ros1::run(server, opts, async {
        let _ = tokio::signal::ctrl_c().await;
    }))?;
    Ok(ExitCode::SUCCESS)
}

/// roslaunch's special arguments: `__name:=N` (the node's name) and `__log:=F` (ignored: the
/// node logs on stderr) are taken out of the command line; a remapping `a:=b` is refused.
fn ros_args(args: Vec<String>) -> Result<(Vec<String>, Option<String>)> {
    let mut name = None;
    let mut rest = Vec::new();
    for a in args {
        match a.split_once(":=") {
            Some(("__name", n)) => name = Some(n.to_string()),
            Some((k, _)) if k.starts_with("__") => {}
            Some(_) => anyhow::bail!("{a}: topic remapping is not supported by topograsp-ros"),
            None => rest.push(a),
        }
    }
    Ok((rest, name))
}

fn main() -> ExitCode {
    let (args, ros_name) = match ros_args(std::env::args().collect()) {
        Ok(v) => v,
        Err(e) => {
            eprintln!("error: {e:#}");
            return ExitCode::from(2);
        }
    };
    let mut cli = Cli::parse_from(args);
    if let (Some(n), Command::Ros1(a)) = (ros_name, &mut cli.command) {
        a.node_name = if n.starts_with('/') {
            n
        } else {
            format!("/{n}")
        };
    }
    let out = match cli.command {
        Command::Ros1(a) => ros1(a),
    };
    match out {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(a: &[&str]) -> Vec<String> {
        a.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn roslaunch_arguments_are_taken_out() {
        let (rest, name) = ros_args(v(&[
            "topograsp-ros",
            "ros1",
            "--ignore-goal-frame",
            "__name:=grasper",
            "__log:=/tmp/x.log",
        ]))
        .unwrap();
        assert_eq!(rest, v(&["topograsp-ros", "ros1", "--ignore-goal-frame"]));
        assert_eq!(name.as_deref(), Some("grasper"));
        let err = ros_args(v(&["topograsp-ros", "ros1", "cloud:=/camera/points"])).unwrap_err();
        assert_eq!(
            err.to_string(),
            "cloud:=/camera/points: topic remapping is not supported by topograsp-ros"
        );
    }
}
