#!/usr/bin/env python3
"""Generate Python classes for haf_grasping's messages from topograsp's ROS 1 definitions.

Usage: gen_haf_py.py DEFS_DIR OUT_DIR

DEFS_DIR is crates/topograsp-ros/ros1 (holding haf_grasping/{msg,srv,action}). The action is expanded
into its seven messages as actionlib's genaction does, the dependency packages' .msg files are written
from the installed Debian ROS message modules, and genpy builds the haf_grasping package into OUT_DIR,
so `import haf_grasping.msg` works with OUT_DIR on sys.path. Prints every generated type's md5sum.
"""
import os
import subprocess
import sys

DEPS = {
    "std_msgs": ["Header", "String"],
    "geometry_msgs": ["Point", "Vector3"],
    "sensor_msgs": ["PointCloud2", "PointField"],
    "actionlib_msgs": ["GoalID", "GoalStatus"],
}
SEP = "=" * 80 + "\n"


def write(path, text):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        f.write(text)


def dep_msgs(root):
    """Each dependency's own definition: the first section of its installed _full_text."""
    for pkg, names in DEPS.items():
        mod = __import__(pkg + ".msg", fromlist=names)
        for name in names:
            text = getattr(mod, name)._full_text.split(SEP)[0]
            write(os.path.join(root, pkg, "msg", name + ".msg"), text)


def expand_action(action_path, msg_dir):
    name = os.path.basename(action_path)[: -len(".action")]
    with open(action_path) as f:
        parts = f.read().split("\n---\n")
    if len(parts) != 3:
        sys.exit(f"{action_path}: expected goal, result and feedback separated by '---'")
    for part, suffix in zip(parts, ["Goal", "Result", "Feedback"]):
        write(os.path.join(msg_dir, name + suffix + ".msg"), part.strip("\n") + "\n")
    write(os.path.join(msg_dir, name + "ActionGoal.msg"),
          f"Header header\nactionlib_msgs/GoalID goal_id\n{name}Goal goal\n")
    write(os.path.join(msg_dir, name + "ActionResult.msg"),
          f"Header header\nactionlib_msgs/GoalStatus status\n{name}Result result\n")
    write(os.path.join(msg_dir, name + "ActionFeedback.msg"),
          f"Header header\nactionlib_msgs/GoalStatus status\n{name}Feedback feedback\n")
    write(os.path.join(msg_dir, name + "Action.msg"),
          f"{name}ActionGoal action_goal\n{name}ActionResult action_result\n"
          f"{name}ActionFeedback action_feedback\n")
    return [name + s for s in ["Goal", "Result", "Feedback", "ActionGoal", "ActionResult",
                               "ActionFeedback", "Action"]]


def genpy(kind, pkg, files, search, out):
    cmd = [sys.executable, "/usr/lib/genpy/" + ("genmsg_py.py" if kind == "msg" else "gensrv_py.py"),
           "-p", pkg, "-o", out]
    for p, d in search.items():
        cmd += ["-I", f"{p}:{d}"]
    for f in files:
        subprocess.run(cmd + [f], check=True)
    subprocess.run([sys.executable, "/usr/lib/genpy/" + ("genmsg_py.py" if kind == "msg" else "gensrv_py.py"),
                    "--initpy", "-p", pkg, "-o", out], check=True)


def main():
    defs, out = sys.argv[1], sys.argv[2]
    work = os.path.join(out, "defs")
    dep_msgs(work)
    haf = os.path.join(defs, "haf_grasping")
    msg_dir = os.path.join(work, "haf_grasping", "msg")
    for f in sorted(os.listdir(os.path.join(haf, "msg"))):
        with open(os.path.join(haf, "msg", f)) as src:
            write(os.path.join(msg_dir, f), src.read())
    for f in sorted(os.listdir(os.path.join(haf, "action"))):
        expand_action(os.path.join(haf, "action", f), msg_dir)
    search = {p: os.path.join(work, p, "msg") for p in list(DEPS) + ["haf_grasping"]}
    pkg_out = os.path.join(out, "haf_grasping")
    msgs = sorted(os.path.join(msg_dir, f) for f in os.listdir(msg_dir))
    genpy("msg", "haf_grasping", msgs, search, os.path.join(pkg_out, "msg"))
    srv_dir = os.path.join(haf, "srv")
    srvs = sorted(os.path.join(srv_dir, f) for f in os.listdir(srv_dir))
    genpy("srv", "haf_grasping", srvs, search, os.path.join(pkg_out, "srv"))
    write(os.path.join(pkg_out, "__init__.py"), "")
    sys.path.insert(0, out)
    import haf_grasping.msg as m
    import haf_grasping.srv as s
    for f in msgs:
        n = os.path.basename(f)[:-4]
        print(f"haf_grasping/{n} {getattr(m, n)._md5sum}")
    for f in srvs:
        n = os.path.basename(f)[:-4]
        print(f"haf_grasping/{n} {getattr(s, n)._md5sum}")


if __name__ == "__main__":
    main()
