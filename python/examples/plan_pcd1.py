import topograsp

points = topograsp.read_cloud("../shared/haf/pcd1.pcd")
for grasp in topograsp.Planner().plan(points):
    print(grasp)
