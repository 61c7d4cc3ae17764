//! The ROS 1 node: haf_grasping's action server `calc_grasppoints_svm_action_server` and its
//! `/haf_grasping/set_*` services, over roslibrust's native ROS 1 client (TCPROS + XML-RPC).
//!
//! roslibrust has no actionlib, so this is the actionlib server protocol on plain topics: it
//! subscribes to `<action>/goal` and `<action>/cancel` and publishes `<action>/status` (5 Hz,
//! actionlib's default), `<action>/feedback` and `<action>/result`. Goals are searched one
//! after the other in arrival order ([`HafServer::execute`] on a blocking thread); a goal
//! cancelled before its turn is answered RECALLED; a running search (milliseconds) is not
//! interrupted, but a goal whose search outlasts its `max_calculation_time` is answered ABORTED
//! at the limit ([`HafServer::answer`]).

use std::collections::VecDeque;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use roslibrust_ros1::NodeHandle;

use crate::haf::HafServer;
use crate::msgs::{
    CalcGraspPointsServerActionFeedback, CalcGraspPointsServerActionGoal,
    CalcGraspPointsServerActionResult, CalcGraspPointsServerFeedback, GoalId, GoalStatus,
    GoalStatusArray, GraspApproachVector, GraspApproachVectorResponse, GraspCalculationTimeMax,
    GraspCalculationTimeMaxResponse, GraspPreGripperOpeningWidth,
    GraspPreGripperOpeningWidthResponse, GraspSearchCenter, GraspSearchCenterResponse,
    GraspSearchRectangleSize, GraspSearchRectangleSizeResponse, Header, ShowOnlyBestGrasp,
    ShowOnlyBestGraspResponse, StringMsg, Time,
};

/// haf_grasping's action name.
pub const ACTION_NAME: &str = "/calc_grasppoints_svm_action_server";
/// The namespace of haf_grasping's `set_*` services.
pub const SERVICE_NAMESPACE: &str = "/haf_grasping";
/// How long a finished goal stays in the status list (actionlib's default `status_list_timeout`).
const STATUS_KEEP: Duration = Duration::from_secs(5);

/// What can stop the node.
#[derive(Debug, thiserror::Error)]
pub enum Ros1Error {
    /// The master could not be reached or refused a registration.
    #[error("ROS 1 master {master}: {message}")]
    Master {
        /// `ROS_MASTER_URI`.
        master: String,
        /// roslibrust's error.
        message: String,
    },
}

/// Where the node registers.
#[derive(Debug, Clone)]
pub struct Ros1Options {
    /// The master, e.g. `http://127.0.0.1:11311`.
    pub master_uri: String,
    /// The node's name (global), e.g. `/topograsp_haf_server`.
    pub node_name: String,
    /// The action's name.
    pub action_name: String,
    /// The namespace of the `set_*` services.
    pub service_namespace: String,
}

impl Ros1Options {
    /// haf_grasping's names on `master_uri`.
    pub fn haf_grasping(master_uri: &str) -> Self {
        Self {
            master_uri: master_uri.to_string(),
            node_name: "/topograsp_haf_server".into(),
            action_name: ACTION_NAME.into(),
            service_namespace: SERVICE_NAMESPACE.into(),
        }
    }
}

/// The goals the status topic reports: (status, when it reached it).
type StatusList = Arc<Mutex<VecDeque<(GoalStatus, Instant)>>>;

fn set_status(list: &StatusList, status: GoalStatus) {
    let mut l = list.lock().unwrap_or_else(|e| e.into_inner());
    l.retain(|(s, t)| s.goal_id.id != status.goal_id.id && t.elapsed() < STATUS_KEEP);
    l.push_back((status, Instant::now()));
}

fn header() -> Header {
    Header {
        seq: 0,
        stamp: Time::now(),
        frame_id: String::new(),
    }
}

/// Runs the node until `shutdown` resolves. Each answered goal is logged on stderr with its
/// latency.
pub async fn run(
    server: HafServer,
    opts: Ros1Options,
    shutdown: impl std::future::Future<Output = ()>,
) -> Result<(), Ros1Error> {
    let master = |e: &dyn std::fmt::Display| Ros1Error::Master {
        master: opts.master_uri.clone(),
        message: e.to_string(),
    };
    let nh = NodeHandle::new(&opts.master_uri, &opts.node_name)
        .await
        .map_err(|e| master(&e))?;
    let a = &opts.action_name;
    let status_pub = nh
        .advertise::<GoalStatusArray>(&format!("{a}/status"), 10, false)
        .await
        .map_err(|e| master(&e))?;
    let result_pub = nh
        .advertise::<CalcGraspPointsServerActionResult>(&format!("{a}/result"), 10, false)
        .await
        .map_err(|e| master(&e))?;
    let feedback_pub = nh
        .advertise::<CalcGraspPointsServerActionFeedback>(&format!("{a}/feedback"), 10, false)
        .await
        .map_err(|e| master(&e))?;
    let mut goals = nh
        .subscribe::<CalcGraspPointsServerActionGoal>(&format!("{a}/goal"), 10)
        .await
        .map_err(|e| master(&e))?;
    let mut cancels = nh
        .subscribe::<GoalId>(&format!("{a}/cancel"), 10)
        .await
        .map_err(|e| master(&e))?;
    let _services = advertise_services(&nh, &server, &opts.service_namespace)
        .await
        .map_err(|e| master(&e))?;

    let statuses: StatusList = Arc::default();
    let status_task = {
        let statuses = statuses.clone();
        tokio::spawn(async move {
            let mut tick = tokio::time::interval(Duration::from_millis(200));
            loop {
                tick.tick().await;
                let status_list = {
                    let mut l = statuses.lock().unwrap_or_else(|e| e.into_inner());
                    l.retain(|(s, t)| s.status <= GoalStatus::ACTIVE || t.elapsed() < STATUS_KEEP);
                    l.iter().map(|(s, _)| s.clone()).collect()
                };
                let msg = GoalStatusArray {
                    header: header(),
                    status_list,
                };
                if let Err(e) = status_pub.publish(&msg).await {
                    eprintln!("warning: publishing {ACTION_NAME}/status: {e}");
                }
            }
        })
    };
    // Cancel requests: ids, and "everything stamped up to" times (an empty id).
    let cancelled: Arc<Mutex<(Vec<String>, Option<Time>)>> = Arc::default();
    let cancel_task = {
        let cancelled = cancelled.clone();
        tokio::spawn(async move {
            while let Some(c) = cancels.next().await {
                let Ok(c) = c else { continue };
                let mut g = cancelled.lock().unwrap_or_else(|e| e.into_inner());
                if c.id.is_empty() {
                    g.1 = Some(c.stamp);
                } else {
                    g.0.push(c.id);
                }
            }
        })
    };
    eprintln!(
        "topograsp-ros: action {a} and {}/set_* services up on {} ({})",
        opts.service_namespace,
        opts.master_uri,
        if server.haf_grasping_compat() {
            "haf_grasping compat mode"
        } else {
            "topograsp's planner"
        }
    );

    let serve = async {
        while let Some(goal) = goals.next().await {
            let goal = match goal {
                Ok(g) => g,
                Err(e) => {
                    eprintln!("warning: {a}/goal: a message that does not decode: {e}");
                    continue;
                }
            };
            let id = goal.goal_id.clone();
            let is_cancelled = {
                let c = cancelled.lock().unwrap_or_else(|e| e.into_inner());
                c.0.contains(&id.id)
                    || c.1
                        .is_some_and(|t| (t.secs, t.nsecs) >= (id.stamp.secs, id.stamp.nsecs))
            };
            if is_cancelled {
                let status = GoalStatus {
                    goal_id: id.clone(),
                    status: GoalStatus::RECALLED,
                    text: "cancelled before it started".into(),
                };
                set_status(&statuses, status.clone());
                let result = CalcGraspPointsServerActionResult {
                    header: header(),
                    status,
                    ..Default::default()
                };
                if let Err(e) = result_pub.publish(&result).await {
                    eprintln!("warning: publishing {a}/result: {e}");
                }
                continue;
            }
            let active = GoalStatus {
                goal_id: id.clone(),
                status: GoalStatus::ACTIVE,
                text: String::new(),
            };
            set_status(&statuses, active.clone());
            let n = goal.goal.graspinput.input_pc.width as u64
                * goal.goal.graspinput.input_pc.height as u64;
            let feedback = CalcGraspPointsServerActionFeedback {
                header: header(),
                status: active,
                feedback: CalcGraspPointsServerFeedback {
                    feedback: StringMsg {
                        data: format!("searching a cloud of {n} points"),
                    },
                },
            };
            if let Err(e) = feedback_pub.publish(&feedback).await {
                eprintln!("warning: publishing {a}/feedback: {e}");
            }
            let srv = server.clone();
            let (result, answer) =
                match tokio::task::spawn_blocking(move || srv.execute(&goal)).await {
                    Ok(r) => r,
                    Err(e) => {
                        eprintln!("error: goal {}: the search panicked: {e}", id.id);
                        continue;
                    }
                };
            match &answer {
                Ok(ans) => eprintln!(
                    "goal {}: eval {} from {} points; planner {:.1} ms, goal to answer {:.1} ms",
                    id.id,
                    ans.output.eval,
                    ans.points,
                    ans.planner_seconds * 1e3,
                    ans.total_seconds * 1e3
                ),
                Err(e) => eprintln!("goal {}: aborted: {e}", id.id),
            }
            set_status(&statuses, result.status.clone());
            if let Err(e) = result_pub.publish(&result).await {
                eprintln!("warning: publishing {a}/result: {e}");
            }
        }
    };
    tokio::select! {
        _ = serve => {}
        _ = shutdown => {}
    }
    status_task.abort();
    cancel_task.abort();
    Ok(())
}

/// haf_grasping's six `set_*` services, each answering `result: true` when it took the value
/// and `false` when the value is out of range (then nothing changes).
async fn advertise_services(
    nh: &NodeHandle,
    server: &HafServer,
    ns: &str,
) -> Result<Vec<roslibrust_ros1::ServiceServer>, roslibrust_ros1::NodeError> {
    let d = server.defaults();
    let mut out = Vec::new();
    let dd = d.clone();
    out.push(
        nh.advertise_service::<GraspSearchCenter, _>(&format!("{ns}/set_grasp_center"), move |r| {
            let p = r.graspsearchcenter;
            let ok = [p.x, p.y, p.z].iter().all(|v| v.is_finite());
            if ok {
                dd.lock().unwrap_or_else(|e| e.into_inner()).centre_m = [p.x, p.y, p.z];
            }
            Ok(GraspSearchCenterResponse { result: ok })
        })
        .await?,
    );
    let dd = d.clone();
    out.push(
        nh.advertise_service::<GraspSearchRectangleSize, _>(
            &format!("{ns}/set_grasp_search_area_size"),
            move |r| {
                let ok = r.grasp_search_size_x > 0 && r.grasp_search_size_y > 0;
                if ok {
                    dd.lock().unwrap_or_else(|e| e.into_inner()).area_cm =
                        [r.grasp_search_size_x as f64, r.grasp_search_size_y as f64];
                }
                Ok(GraspSearchRectangleSizeResponse { result: ok })
            },
        )
        .await?,
    );
    let dd = d.clone();
    out.push(
        nh.advertise_service::<GraspCalculationTimeMax, _>(
            &format!("{ns}/set_grasp_calculation_time_max"),
            move |r| {
                let s = r.max_calculation_time.seconds();
                let ok = s > 0.0;
                if ok {
                    dd.lock()
                        .unwrap_or_else(|e| e.into_inner())
                        .max_calculation_s = s;
                }
                Ok(GraspCalculationTimeMaxResponse { result: ok })
            },
        )
        .await?,
    );
    let dd = d.clone();
    out.push(
        nh.advertise_service::<GraspApproachVector, _>(
            &format!("{ns}/set_approach_vector"),
            move |r| {
                let v = r.approach_vector;
                let ok = [v.x, v.y, v.z].iter().all(|c| c.is_finite())
                    && (v.x != 0.0 || v.y != 0.0 || v.z != 0.0);
                if ok {
                    dd.lock().unwrap_or_else(|e| e.into_inner()).approach = [v.x, v.y, v.z];
                }
                Ok(GraspApproachVectorResponse { result: ok })
            },
        )
        .await?,
    );
    let dd = d.clone();
    out.push(
        nh.advertise_service::<ShowOnlyBestGrasp, _>(
            &format!("{ns}/set_show_only_best_grasp"),
            move |r| {
                dd.lock()
                    .unwrap_or_else(|e| e.into_inner())
                    .show_only_best_grasp = r.show_only_best_grasp;
                Ok(ShowOnlyBestGraspResponse { result: true })
            },
        )
        .await?,
    );
    let dd = d;
    out.push(
        nh.advertise_service::<GraspPreGripperOpeningWidth, _>(
            &format!("{ns}/set_gripper_opening_width"),
            move |r| {
                let ok = r.gripper_opening_width == 1;
                if ok {
                    dd.lock()
                        .unwrap_or_else(|e| e.into_inner())
                        .gripper_opening_width = 1;
                }
                Ok(GraspPreGripperOpeningWidthResponse { result: ok })
            },
        )
        .await?,
    );
    Ok(out)
}
