#!/usr/bin/env python3
"""PointCloud2 messages built by ROS 1's own Python library (sensor_msgs.point_cloud2, genpy's
serialiser), each printed as a JSON line: the serialised message (hex) and the x, y, z that
point_cloud2.read_points(skip_nans=True) reads back from it."""
import io
import json
import math

from sensor_msgs import point_cloud2
from sensor_msgs.msg import PointField
from std_msgs.msg import Header

F = PointField


def emit(name, cloud):
    buf = io.BytesIO()
    cloud.serialize(buf)
    # read_points yields the named fields in the cloud's field order: put them as x, y, z.
    order = [f.name for f in cloud.fields if f.name in ("x", "y", "z")]
    xyz = [[p[order.index(n)] for n in ("x", "y", "z")]
           for p in point_cloud2.read_points(cloud, ("x", "y", "z"), skip_nans=True)]
    print(json.dumps({"name": name, "hex": buf.getvalue().hex(), "xyz": xyz}))


header = Header(seq=3, frame_id="camera_depth_optical_frame")
pts = [(0.1 * k, -0.05 * k, 0.7 + 0.01 * k) for k in range(6)]

emit("xyz32", point_cloud2.create_cloud_xyz32(header, pts))

# PCL's PointXYZRGB layout: x y z at 0/4/8, rgb at 16, 32-byte points (padding around them).
fields = [F("x", 0, F.FLOAT32, 1), F("y", 4, F.FLOAT32, 1), F("z", 8, F.FLOAT32, 1),
          F("rgb", 16, F.FLOAT32, 1), F("pad", 28, F.UINT32, 1)]
rows = [(x, y, z, 0.5, 0) for (x, y, z) in pts]
rows[2] = (math.nan, math.nan, math.nan, 0.5, 0)
c = point_cloud2.create_cloud(header, fields, rows)
c.is_dense = False
emit("xyzrgb_padded_nan", c)

# float64 channels in another order, an intensity between them; organised 2 x 3.
fields = [F("z", 0, F.FLOAT64, 1), F("intensity", 8, F.UINT16, 1), F("x", 10, F.FLOAT64, 1),
          F("y", 18, F.FLOAT64, 1)]
c = point_cloud2.create_cloud(header, fields, [(z, 7, x, y) for (x, y, z) in pts])
c.height, c.width, c.row_step = 2, 3, 3 * c.point_step
emit("float64_organised", c)
