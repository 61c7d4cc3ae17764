import topograsp

points = topograsp.read_cloud("../shared/haf/pcd1.pcd")
for g in topograsp.Planner().plan(points):
    print(f"{g.score:+.3f} at {g.center[0]:+.3f},{g.center[1]:+.3f},{g.center[2]:+.3f} roll {g.roll_deg:3.0f} deg opening {g.opening_m:.3f} m")
