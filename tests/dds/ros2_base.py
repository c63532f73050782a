"""A ROS 2 mobile base's driver, as CycloneDDS with the standard ROS 2
IDL sees it, for `tandem serve --backend ros2`: it subscribes to its
`geometry_msgs/msg/Twist` command topic (reliable, keep last 10, as a
ROS 2 node's default) and publishes `nav_msgs/msg/Odometry` at 50 Hz
(a first-order lag to the last Twist, integrated pose from ``--pose``,
a stamp that moves). It has no command timeout of its own: it keeps the
last Twist forever, the worst base there is, so only Tandem's zero
Twists stop it.

Standard input, one command a line: ``mute`` / ``unmute`` (stop and
resume the odometry), ``mark NAME`` (answers ``marked`` with how many
Twists came), ``quit`` (answers ``summary``: every Twist in order as
[t, vx, vy, wz], the marks, and the last odometry published).
"""

import argparse
import json
import math
import select
import sys
import threading
import time

from cyclonedds.core import Listener
from cyclonedds.domain import DomainParticipant
from cyclonedds.pub import DataWriter
from cyclonedds.qos import Policy, Qos
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration

import ros2_msgs as m

TAU_S = 0.1
PERIOD_S = 0.02


def say(obj):
    sys.stdout.write(json.dumps(obj) + "\n")
    sys.stdout.flush()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--domain", type=int, default=0)
    ap.add_argument("--cmd-vel", default="rt/cmd_vel")
    ap.add_argument("--odom", default="rt/odom")
    ap.add_argument("--pose", type=float, nargs=3, default=[0.0, 0.0, 0.0])
    args = ap.parse_args()

    dp = DomainParticipant(args.domain)
    default_qos = Qos(Policy.Reliability.Reliable(duration(seconds=1)),
                      Policy.History.KeepLast(10), Policy.Durability.Volatile)
    twists = []
    lock = threading.Lock()
    target = [0.0, 0.0, 0.0]

    def on_twist(reader):
        for t in reader.take(N=100):
            with lock:
                twists.append([time.monotonic(), t.linear.x, t.linear.y, t.angular.z])
                target[:] = [t.linear.x, t.linear.y, t.angular.z]

    # Kept: a reader that is garbage-collected reads nothing.
    cmd_reader = DataReader(dp, Topic(dp, args.cmd_vel, m.Twist), qos=default_qos,
                            listener=Listener(on_data_available=on_twist))
    odom_w = DataWriter(dp, Topic(dp, args.odom, m.Odometry), qos=default_qos)

    muted = threading.Event()
    done = threading.Event()
    last = {}

    def publish():
        v = [0.0, 0.0, 0.0]
        pose = list(args.pose)
        t0 = time.monotonic()
        prev = t0
        while not done.is_set():
            now = time.monotonic()
            dt = now - prev
            prev = now
            a = 1.0 - math.exp(-dt / TAU_S)
            with lock:
                goal = list(target)
            for i in range(3):
                v[i] += a * (goal[i] - v[i])
            c, s = math.cos(pose[2]), math.sin(pose[2])
            pose[0] += dt * (c * v[0] - s * v[1])
            pose[1] += dt * (s * v[0] + c * v[1])
            pose[2] += dt * v[2]
            if not muted.is_set():
                el = now - t0
                half = pose[2] / 2
                o = m.Odometry(
                    header=m.Header(stamp=m.Time(sec=int(el), nanosec=int((el % 1) * 1e9)), frame_id="odom"),
                    child_frame_id="base_link",
                    pose=m.PoseWithCovariance(
                        pose=m.Pose(position=m.Point(x=pose[0], y=pose[1], z=0.0),
                                    orientation=m.Quaternion(x=0.0, y=0.0, z=math.sin(half), w=math.cos(half))),
                        covariance=[0.0] * 36),
                    twist=m.TwistWithCovariance(
                        twist=m.Twist(linear=m.Vector3(x=v[0], y=v[1], z=0.0),
                                      angular=m.Vector3(x=0.0, y=0.0, z=v[2])),
                        covariance=[0.0] * 36),
                )
                odom_w.write(o)
                last.update(position=[pose[0], pose[1]], yaw=pose[2], velocity=list(v))
            time.sleep(PERIOD_S)

    threading.Thread(target=publish, daemon=True).start()
    say({"event": "ready"})
    marks = {}
    while True:
        ready, _, _ = select.select([sys.stdin], [], [], 0.5)
        if not ready:
            continue
        line = sys.stdin.readline()
        if not line:
            break
        line = line.strip()
        if line == "mute":
            muted.set()
        elif line == "unmute":
            muted.clear()
        elif line.startswith("mark "):
            with lock:
                marks[line[5:]] = len(twists)
            say({"event": "marked", "name": line[5:], "last": dict(last)})
        elif line == "quit":
            break
    time.sleep(0.5)
    done.set()
    with lock:
        got = list(twists)
    say({"event": "summary", "twists": got, "marks": marks, "last": dict(last),
         "matched": cmd_reader is not None})


if __name__ == "__main__":
    main()
