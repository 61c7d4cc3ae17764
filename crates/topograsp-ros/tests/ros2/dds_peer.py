#!/usr/bin/env python3
"""A ROS 2 peer on the wire, without ROS: Eclipse Cyclone DDS (PyPI `cyclonedds`) with ROS 2's
DDS naming, as rclpy over rmw_cyclonedds_cpp puts it on the wire: topics `rt/<name>`, the
service's `rq/<name>Request` / `rr/<name>Reply`, types `<pkg>::msg::dds_::<Type>_`, plain CDR
(XCDR1), and rmw_cyclonedds' request header (client GUID half + sequence number, echoed in the
reply) before the request. With --rmw fastrtps the header is left out (rmw_fastrtps carries the
request id in inline QoS, which this peer cannot write; the node then answers the sample's own
identity, which is what a reply carries when the inline QoS is absent).

Usage:
  dds_peer.py service SCENE.pcd [--rmw cyclonedds|fastrtps] [--bad no-z|truncated|empty]
                                [--centre X Y Z] [--timeout S] [--repeat N]
                                [--calls N]
  dds_peer.py topic SCENE.pcd [--timeout S]
Prints one JSON object on stdout: the response (service) or the first GraspArray and
MarkerArray received (topic), with the round-trip time in seconds. --repeat N sends the scene's
points N times over (a large cloud from a small file); --calls N sends the request N times and
lists each call's time ("seconds": write to reply; "write_seconds": the write call alone, i.e.
Python's CDR serialisation and the hand-off to DDS).
Discovery stays on loopback: Cyclone is told to use 127.0.0.1 without multicast and to look
for peers there (set by this script through CYCLONEDDS_URI unless it is set already).
"""
import json
import os
import struct
import sys
import time
from dataclasses import dataclass, field
from typing import List

os.environ.setdefault(
    "CYCLONEDDS_URI",
    "<CycloneDDS><Domain><General><Interfaces><NetworkInterface address=\"127.0.0.1\"/>"
    "</Interfaces><AllowMulticast>false</AllowMulticast></General>"
    "<Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>30"
    "</MaxAutoParticipantIndex><Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery>"
    "</Domain></CycloneDDS>",
)

from cyclonedds.core import Qos, Policy  # noqa: E402
from cyclonedds.domain import DomainParticipant  # noqa: E402
from cyclonedds.idl import IdlStruct  # noqa: E402
from cyclonedds.idl.types import float32, float64, int32, int64, sequence, uint8, uint32, uint64  # noqa: E402,F401
from cyclonedds.pub import DataWriter  # noqa: E402
from cyclonedds.sub import DataReader  # noqa: E402
from cyclonedds.topic import Topic  # noqa: E402


@dataclass
class Time(IdlStruct, typename="builtin_interfaces::msg::dds_::Time_"):
    sec: int32
    nanosec: uint32


@dataclass
class Duration(IdlStruct, typename="builtin_interfaces::msg::dds_::Duration_"):
    sec: int32
    nanosec: uint32


@dataclass
class Header(IdlStruct, typename="std_msgs::msg::dds_::Header_"):
    stamp: Time
    frame_id: str


@dataclass
class PointField(IdlStruct, typename="sensor_msgs::msg::dds_::PointField_"):
    name: str
    offset: uint32
    datatype: uint8
    count: uint32


@dataclass
class PointCloud2(IdlStruct, typename="sensor_msgs::msg::dds_::PointCloud2_"):
    header: Header
    height: uint32
    width: uint32
    fields: sequence[PointField]
    is_bigendian: bool
    point_step: uint32
    row_step: uint32
    data: sequence[uint8]
    is_dense: bool


@dataclass
class Point(IdlStruct, typename="geometry_msgs::msg::dds_::Point_"):
    x: float64
    y: float64
    z: float64


@dataclass
class Vector3(IdlStruct, typename="geometry_msgs::msg::dds_::Vector3_"):
    x: float64
    y: float64
    z: float64


@dataclass
class Quaternion(IdlStruct, typename="geometry_msgs::msg::dds_::Quaternion_"):
    x: float64
    y: float64
    z: float64
    w: float64


@dataclass
class Pose(IdlStruct, typename="geometry_msgs::msg::dds_::Pose_"):
    position: Point
    orientation: Quaternion


@dataclass
class ColorRGBA(IdlStruct, typename="std_msgs::msg::dds_::ColorRGBA_"):
    r: float32
    g: float32
    b: float32
    a: float32


@dataclass
class CompressedImage(IdlStruct, typename="sensor_msgs::msg::dds_::CompressedImage_"):
    header: Header
    format: str
    data: sequence[uint8]


@dataclass
class UVCoordinate(IdlStruct, typename="visualization_msgs::msg::dds_::UVCoordinate_"):
    u: float32
    v: float32


@dataclass
class MeshFile(IdlStruct, typename="visualization_msgs::msg::dds_::MeshFile_"):
    filename: str
    data: sequence[uint8]


@dataclass
class Marker(IdlStruct, typename="visualization_msgs::msg::dds_::Marker_"):
    header: Header
    ns: str
    id: int32
    type: int32
    action: int32
    pose: Pose
    scale: Vector3
    color: ColorRGBA
    lifetime: Duration
    frame_locked: bool
    points: sequence[Point]
    colors: sequence[ColorRGBA]
    texture_resource: str
    texture: CompressedImage
    uv_coordinates: sequence[UVCoordinate]
    text: str
    mesh_resource: str
    mesh_file: MeshFile
    mesh_use_embedded_materials: bool


@dataclass
class MarkerArray(IdlStruct, typename="visualization_msgs::msg::dds_::MarkerArray_"):
    markers: sequence[Marker]


@dataclass
class Grasp(IdlStruct, typename="topograsp_msgs::msg::dds_::Grasp_"):
    finger1: Point
    finger2: Point
    centre: Point
    approach: Vector3
    roll_rad: float64
    opening_m: float64
    score: float64


@dataclass
class GraspArray(IdlStruct, typename="topograsp_msgs::msg::dds_::GraspArray_"):
    header: Header
    grasps: sequence[Grasp]


REQUEST_FIELDS = """
    cloud: PointCloud2
    use_search_centre: bool
    search_centre: Point
    search_area_x_m: float64
    search_area_y_m: float64
    approach: Vector3
    roll_step_rad: float64
    max_grasps: uint32
    min_score: float64
    opening_m: float64
    max_opening_m: float64
"""
RESPONSE_FIELDS = """
    success: bool
    message: str
    grasps: GraspArray
    points: uint32
    planner_time_s: float64
"""
# rmw_cyclonedds_cpp's cdds_request_header_t, serialised before the request and the reply.
CYCLONE_HEADER = """
    client_guid: uint64
    sequence_number: int64
"""


def service_types(with_header):
    """PlanGrasps_Request_ / _Response_ as rmw_cyclonedds (header first) or without header."""
    head = CYCLONE_HEADER if with_header else ""
    ns = {}
    for name, body in (("PlanGrasps_Request_", REQUEST_FIELDS), ("PlanGrasps_Response_", RESPONSE_FIELDS)):
        src = (f"@dataclass\nclass {name}(IdlStruct, typename=\"topograsp_msgs::srv::dds_::{name}\"):\n"
               + head + body)
        exec(src, globals(), ns)
    return ns["PlanGrasps_Request_"], ns["PlanGrasps_Response_"]


def read_ascii_pcd(path):
    points, data = [], False
    with open(path) as f:
        for line in f:
            if data:
                v = line.split()
                if len(v) >= 3:
                    points.append((float(v[0]), float(v[1]), float(v[2])))
            elif line.startswith("DATA"):
                if line.split()[1] != "ascii":
                    sys.exit(f"{path}: only DATA ascii scenes are read by this peer")
                data = True
    return points


def xyz32_cloud(points, bad=None):
    """A cloud as sensor_msgs_py.point_cloud2.create_cloud_xyz32 builds it, or a broken one."""
    fields = [PointField(n, 4 * k, 7, 1) for k, n in enumerate("xyz")]
    data = b"".join(struct.pack("<fff", *p) for p in points)
    width = len(points)
    if bad == "no-z":
        fields = fields[:2]
    elif bad == "truncated":
        data = data[: len(data) // 2]
    elif bad == "empty":
        width, data = 0, b""
    header = Header(Time(1428580941, 635676000), "base_link")
    return PointCloud2(header, 1, width, fields, False, 12, 12 * width, data, True)


def qos_reliable():
    return Qos(
        Policy.Reliability.Reliable(max_blocking_time=1_000_000_000),
        Policy.Durability.Volatile,
        Policy.History.KeepLast(10),
        Policy.DataRepresentation(use_cdrv0_representation=True),
    )


def wait_matched(entity, what, deadline):
    while time.monotonic() < deadline:
        status = (entity.get_publication_matched_status() if isinstance(entity, DataWriter)
                  else entity.get_subscription_matched_status())
        if status.current_count > 0:
            return
        time.sleep(0.05)
    sys.exit(f"no ROS 2 peer matched {what} in time (is topograsp-ros ros2 running on this domain?)")


def grasp_json(g):
    p = lambda v: [v.x, v.y, v.z]  # noqa: E731
    return {"finger1": p(g.finger1), "finger2": p(g.finger2), "centre": p(g.centre),
            "approach": p(g.approach), "roll_rad": g.roll_rad, "opening_m": g.opening_m,
            "score": g.score}


def header_json(h):
    return {"sec": h.stamp.sec, "nanosec": h.stamp.nanosec, "frame_id": h.frame_id}


def main():
    args = sys.argv[1:]
    mode, scene = args[0], args[1]
    opt = lambda name, default=None: args[args.index(name) + 1] if name in args else default  # noqa: E731
    timeout = float(opt("--timeout", "30"))
    domain = int(os.environ.get("ROS_DOMAIN_ID", "0"))
    dp = DomainParticipant(domain)
    deadline = time.monotonic() + timeout
    points = read_ascii_pcd(scene) * int(opt("--repeat", "1"))
    out = {"points_sent": len(points)}
    if mode == "service":
        rmw = opt("--rmw", "cyclonedds")
        req_t, resp_t = service_types(rmw == "cyclonedds")
        rq = Topic(dp, "rq/plan_graspsRequest", req_t, qos=qos_reliable())
        rr = Topic(dp, "rr/plan_graspsReply", resp_t, qos=qos_reliable())
        writer = DataWriter(dp, rq, qos=qos_reliable())
        reader = DataReader(dp, rr, qos=qos_reliable())
        wait_matched(writer, "rq/plan_graspsRequest", deadline)
        wait_matched(reader, "rr/plan_graspsReply", deadline)
        fields = dict(
            cloud=xyz32_cloud(points, opt("--bad")), use_search_centre=False,
            search_centre=Point(0.0, 0.0, 0.0), search_area_x_m=0.0, search_area_y_m=0.0,
            approach=Vector3(0.0, 0.0, 0.0), roll_step_rad=0.0, max_grasps=0, min_score=0.0,
            opening_m=0.0, max_opening_m=0.0)
        if "--centre" in args:
            k = args.index("--centre")
            fields["use_search_centre"] = True
            fields["search_centre"] = Point(*(float(v) for v in args[k + 1:k + 4]))
        calls = []
        for k in range(int(opt("--calls", "1"))):
            if rmw == "cyclonedds":
                fields.update(client_guid=0x1122334455667788, sequence_number=k + 1)
            request = req_t(**fields)
            t0 = time.monotonic()
            writer.write(request)
            t_written = time.monotonic()
            resp = None
            while resp is None and time.monotonic() < deadline:
                for s in reader.take(N=1):
                    resp = s
                if resp is None:
                    time.sleep(0.0005)
            if resp is None:
                sys.exit("no reply on rr/plan_graspsReply in time")
            calls.append({"seconds": time.monotonic() - t0, "write_seconds": t_written - t0,
                          "planner_time_s": resp.planner_time_s})
        out["seconds"] = calls[0]["seconds"]
        out["calls"] = calls
        if rmw == "cyclonedds":
            out["client_guid"] = resp.client_guid
            out["sequence_number"] = resp.sequence_number
        out.update(success=resp.success, message=resp.message, points=resp.points,
                   planner_time_s=resp.planner_time_s, header=header_json(resp.grasps.header),
                   grasps=[grasp_json(g) for g in resp.grasps.grasps])
    elif mode == "topic":
        be = Qos(Policy.Reliability.BestEffort, Policy.History.KeepLast(1),
                 Policy.DataRepresentation(use_cdrv0_representation=True))
        cloud_w = DataWriter(dp, Topic(dp, "rt/cloud", PointCloud2, qos=be), qos=be)
        grasps_r = DataReader(dp, Topic(dp, "rt/grasps", GraspArray, qos=qos_reliable()), qos=qos_reliable())
        markers_r = DataReader(dp, Topic(dp, "rt/grasp_markers", MarkerArray, qos=qos_reliable()),
                               qos=qos_reliable())
        for e, what in ((cloud_w, "rt/cloud"), (grasps_r, "rt/grasps"), (markers_r, "rt/grasp_markers")):
            wait_matched(e, what, deadline)
        cloud = xyz32_cloud(points)
        grasps = markers = None
        t0 = time.monotonic()
        last = 0.0
        # Best effort: a cloud may be lost, so it is sent again every 2 s until answered.
        while (grasps is None or markers is None) and time.monotonic() < deadline:
            if grasps is None and time.monotonic() - last > 2.0:
                cloud_w.write(cloud)
                last = time.monotonic()
            for s in grasps_r.take(N=1):
                grasps = s
            for s in markers_r.take(N=1):
                markers = s
            time.sleep(0.005)
        if grasps is None or markers is None:
            sys.exit("no GraspArray / MarkerArray in time")
        out["seconds"] = time.monotonic() - t0
        out["header"] = header_json(grasps.header)
        out["grasps"] = [grasp_json(g) for g in grasps.grasps]
        out["markers"] = [{"ns": m.ns, "id": m.id, "type": m.type, "action": m.action,
                           "frame_id": m.header.frame_id,
                           "points": [[p.x, p.y, p.z] for p in m.points]} for m in markers.markers]
    else:
        sys.exit(f"unknown mode {mode!r}: expected service or topic")
    print(json.dumps(out))


if __name__ == "__main__":
    main()
