//! The ROS 2 node over DDS, with ros2-client (pure-Rust RustDDS; no ROS installation): the
//! service `plan_grasps` (`topograsp_msgs/srv/PlanGrasps`) and, with a cloud topic, the topic
//! mode (`sensor_msgs/PointCloud2` in, `topograsp_msgs/GraspArray` and
//! `visualization_msgs/MarkerArray` out). The search is [`GraspService`]'s, on a blocking
//! thread; requests and clouds are answered one after the other.
//!
//! On the wire it is what rclcpp/rclpy put on DDS: topics `rt/<name>`, the service's request
//! and reply topics `rq/<name>Request` and `rr/<name>Reply`, DDS types
//! `<pkg>::msg::dds_::<Type>_` / `<pkg>::srv::dds_::PlanGrasps_Request_`, CDR payloads. How a
//! service request carries its id differs between RMWs: rmw_cyclonedds puts a 16-byte header
//! (client GUID half, sequence number) before the request ([`Rmw::CycloneDds`]), rmw_fastrtps
//! puts it in the sample's inline QoS ([`Rmw::FastRtps`]). The node serves one of them, chosen
//! at start (`--rmw`), as a ROS 2 system uses one RMW.

use std::sync::Arc;

use ros2_client::dds::rustdds::DomainParticipantBuilder;
use ros2_client::qos::{Durability, History, WhenFull};
use ros2_client::{
    Context, MessageTypeName, Name, NodeName, NodeOptions, QosProfile, ServiceMapping,
    ServiceTypeName,
};

use crate::plan_grasps::{grasp_markers, GraspService};
use crate::ros2_msgs::{
    GraspArray, MarkerArray, PlanGraspsRequest, PlanGraspsResponse, PointCloud2,
};

/// The service's default name.
pub const SERVICE_NAME: &str = "plan_grasps";
/// The topic mode's default output topic of grasps.
pub const GRASPS_TOPIC: &str = "grasps";
/// The topic mode's default output topic of RViz markers.
pub const MARKERS_TOPIC: &str = "grasp_markers";

/// Which ROS 2 middleware's service wire format the node speaks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Rmw {
    /// rmw_cyclonedds_cpp: the request id in a header before the request.
    #[value(name = "cyclonedds")]
    CycloneDds,
    /// rmw_fastrtps_cpp (ROS 2's default RMW): the request id in the sample's inline QoS.
    #[value(name = "fastrtps")]
    FastRtps,
}

impl Rmw {
    fn mapping(self) -> ServiceMapping {
        match self {
            Rmw::CycloneDds => ServiceMapping::Cyclone,
            Rmw::FastRtps => ServiceMapping::Enhanced,
        }
    }
}

/// What can stop the node.
#[derive(Debug, thiserror::Error)]
pub enum Ros2Error {
    /// A node, topic or service name is not a valid ROS 2 name.
    #[error("{what} {name:?}: {message}")]
    Name {
        /// `node name`, `service`, `topic`, ...
        what: &'static str,
        /// The name given.
        name: String,
        /// ros2-client's reason.
        message: String,
    },
    /// DDS could not start an entity (a port in use, no network interface, ...).
    #[error("DDS: {0}")]
    Dds(String),
}

/// Where and how the node runs.
#[derive(Debug, Clone)]
pub struct Ros2Options {
    /// `ROS_DOMAIN_ID`.
    pub domain_id: u16,
    /// The node's namespace, e.g. `/`.
    pub namespace: String,
    /// The node's name, e.g. `topograsp`.
    pub node_name: String,
    /// The service's name (relative names are in the node's namespace).
    pub service_name: String,
    /// The service wire format.
    pub rmw: Rmw,
    /// Topic mode: the cloud topic to subscribe to.
    pub cloud_topic: Option<String>,
    /// Topic mode: where the grasps go.
    pub grasps_topic: String,
    /// Topic mode: where the markers go.
    pub markers_topic: String,
    /// Topic mode: the planner parameters of every cloud (its `cloud` field is ignored).
    pub topic_request: PlanGraspsRequest,
    /// Advertise and join multicast on loopback only (127.0.0.1), so peers on other machines
    /// do not discover the node.
    pub loopback_only: bool,
}

impl Ros2Options {
    /// The defaults: domain 0, node `/topograsp`, service `plan_grasps` in rmw_cyclonedds'
    /// format, no topic mode, loopback only.
    pub fn new(rmw: Rmw) -> Self {
        Self {
            domain_id: 0,
            namespace: "/".into(),
            node_name: "topograsp".into(),
            service_name: SERVICE_NAME.into(),
            rmw,
            cloud_topic: None,
            grasps_topic: GRASPS_TOPIC.into(),
            markers_topic: MARKERS_TOPIC.into(),
            topic_request: PlanGraspsRequest::default(),
            loopback_only: true,
        }
    }
}

/// `n` resolved in `namespace` (a relative name gets the namespace in front) and parsed.
/// Resolved here because ros2-client 0.12 turns a relative name in the root namespace into
/// `rq//name` (an extra slash), which no ROS 2 peer would match.
fn name(what: &'static str, namespace: &str, n: &str) -> Result<Name, Ros2Error> {
    let absolute = resolve(namespace, n);
    Name::parse(&absolute).map_err(|e| Ros2Error::Name {
        what,
        name: n.to_string(),
        message: format!("{e:?}"),
    })
}

/// The absolute name of `n` in `namespace`: `/ns/n` (or `n` itself when it starts with `/`).
pub fn resolve(namespace: &str, n: &str) -> String {
    if n.starts_with('/') {
        n.to_string()
    } else {
        format!("{}/{n}", namespace.trim_end_matches('/'))
    }
}

fn dds(e: impl std::fmt::Debug) -> Ros2Error {
    Ros2Error::Dds(format!("{e:?}"))
}

/// Answers requests (and clouds, in topic mode) until `shutdown` completes.
pub async fn run(
    service: GraspService,
    opts: Ros2Options,
    shutdown: impl std::future::Future<Output = ()>,
) -> Result<(), Ros2Error> {
    let mut participant = DomainParticipantBuilder::new(opts.domain_id);
    if opts.loopback_only {
        participant = participant.with_only_networks([std::net::Ipv4Addr::LOCALHOST]);
    }
    let context =
        Context::from_domain_participant(participant.build().map_err(dds)?).map_err(dds)?;
    let node_name =
        NodeName::new(&opts.namespace, &opts.node_name).map_err(|e| Ros2Error::Name {
            what: "node name",
            name: format!("{}/{}", opts.namespace, opts.node_name),
            message: format!("{e:?}"),
        })?;
    let mut node = context
        .new_node(node_name, NodeOptions::new().enable_rosout(false))
        .map_err(dds)?;
    tokio::spawn(node.spinner().map_err(dds)?.spin());

    // rmw's services default: reliable, volatile, keep last 10.
    let service_qos = QosProfile::publisher_default()
        .reliability_reliable(WhenFull::DEFAULT)
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: 10 });
    let server = node
        .create_server::<PlanGraspsRequest, PlanGraspsResponse>(
            opts.rmw.mapping(),
            &name("service", &opts.namespace, &opts.service_name)?,
            &ServiceTypeName::new("topograsp_msgs", "PlanGrasps"),
            service_qos.clone(),
            service_qos.clone(),
        )
        .map_err(dds)?;

    let topics = match &opts.cloud_topic {
        None => None,
        Some(cloud_topic) => {
            // Best effort, newest cloud only: matches cameras' sensor-data publishers and
            // reliable ones alike, and a slow search skips clouds instead of queueing them.
            let cloud_qos = QosProfile::subscription_default()
                .reliability_best_effort()
                .durability(Durability::Volatile)
                .history(History::KeepLast { depth: 1 });
            let topic = node
                .create_topic(
                    &name("cloud topic", &opts.namespace, cloud_topic)?,
                    MessageTypeName::new("sensor_msgs", "PointCloud2"),
                    &cloud_qos,
                )
                .map_err(dds)?;
            let clouds = node
                .create_subscription::<PointCloud2>(&topic, None)
                .map_err(dds)?;
            let out_qos = service_qos.clone();
            let topic = node
                .create_topic(
                    &name("grasps topic", &opts.namespace, &opts.grasps_topic)?,
                    MessageTypeName::new("topograsp_msgs", "GraspArray"),
                    &out_qos,
                )
                .map_err(dds)?;
            let grasps = node
                .create_publisher::<GraspArray>(&topic, None)
                .map_err(dds)?;
            let topic = node
                .create_topic(
                    &name("markers topic", &opts.namespace, &opts.markers_topic)?,
                    MessageTypeName::new("visualization_msgs", "MarkerArray"),
                    &out_qos,
                )
                .map_err(dds)?;
            let markers = node
                .create_publisher::<MarkerArray>(&topic, None)
                .map_err(dds)?;
            Some((clouds, grasps, markers))
        }
    };
    eprintln!(
        "topograsp-ros ros2: node {}, service {} ({:?} wire format), domain {}{}",
        resolve(&opts.namespace, &opts.node_name),
        resolve(&opts.namespace, &opts.service_name),
        opts.rmw,
        opts.domain_id,
        match &opts.cloud_topic {
            Some(t) => format!(
                "; topic mode: {} -> {}, {}",
                resolve(&opts.namespace, t),
                resolve(&opts.namespace, &opts.grasps_topic),
                resolve(&opts.namespace, &opts.markers_topic)
            ),
            None => String::new(),
        }
    );

    let service = Arc::new(service);
    let mut served = 0u64;
    tokio::pin!(shutdown);
    loop {
        let cloud = async {
            match &topics {
                Some((clouds, _, _)) => clouds.async_take().await,
                None => std::future::pending().await,
            }
        };
        tokio::select! {
            _ = &mut shutdown => return Ok(()),
            request = server.async_receive_request() => {
                let (id, req) = match request {
                    Ok(r) => r,
                    Err(e) => {
                        // A request that does not deserialise cannot be answered (its id is in
                        // it); say so and carry on.
                        eprintln!("request dropped: {e:?}");
                        continue;
                    }
                };
                served += 1;
                let s = service.clone();
                let (response, log) = tokio::task::spawn_blocking(move || {
                    let (response, planned) = s.respond(&req);
                    (response, log_line(&planned))
                })
                .await
                .map_err(dds)?;
                eprintln!("request {served}: {log}");
                if let Err(e) = server.async_send_response(id, response).await {
                    eprintln!("request {served}: the response was not sent: {e:?}");
                }
            }
            cloud = cloud => {
                let Some((_, grasps_pub, markers_pub)) = &topics else { continue };
                let cloud = match cloud {
                    Ok((c, _)) => c,
                    Err(e) => {
                        eprintln!("cloud dropped: {e:?}");
                        continue;
                    }
                };
                served += 1;
                let mut req = opts.topic_request.clone();
                req.cloud = cloud;
                let s = service.clone();
                let (planned, log) = tokio::task::spawn_blocking(move || {
                    let planned = s.plan(&req);
                    let log = log_line(&planned);
                    (planned, log)
                })
                .await
                .map_err(dds)?;
                eprintln!("cloud {served}: {log}");
                // A cloud that cannot be searched publishes nothing (the last grasps stay).
                if let Ok(p) = planned {
                    let markers = grasp_markers(&p.grasps);
                    if let Err(e) = grasps_pub.async_publish(p.grasps).await {
                        eprintln!("cloud {served}: grasps not published: {e:?}");
                    }
                    if let Err(e) = markers_pub.async_publish(markers).await {
                        eprintln!("cloud {served}: markers not published: {e:?}");
                    }
                }
            }
        }
    }
}

fn log_line(
    planned: &Result<crate::plan_grasps::Planned, crate::plan_grasps::RequestError>,
) -> String {
    match planned {
        Ok(p) => format!(
            "{} grasps from {} points; planner {:.1} ms, request to answer {:.1} ms",
            p.grasps.grasps.len(),
            p.points,
            p.planner_seconds * 1e3,
            p.total_seconds * 1e3
        ),
        Err(e) => format!("refused: {e}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_resolve_in_the_namespace() {
        assert_eq!(resolve("/", "plan_grasps"), "/plan_grasps");
        assert_eq!(resolve("/arm", "plan_grasps"), "/arm/plan_grasps");
        assert_eq!(resolve("/arm/", "cam/points"), "/arm/cam/points");
        assert_eq!(resolve("/arm", "/plan_grasps"), "/plan_grasps");
        let node = NodeName::new("/", "topograsp").unwrap();
        let n = name("service", "/", "plan_grasps").unwrap();
        assert_eq!(
            n.to_dds_name("rq", &node, "Request"),
            "rq/plan_graspsRequest"
        );
        let n = name("topic", "/arm", "cloud").unwrap();
        assert_eq!(n.to_dds_name("rt", &node, ""), "rt/arm/cloud");
        let err = name("topic", "/", "bad//name").unwrap_err();
        assert!(
            err.to_string().starts_with("topic \"bad//name\": "),
            "{err}"
        );
    }
}
