"""A ROS 2 node's view of Tandem, as CycloneDDS sees it with the standard
ROS 2 IDL (ros2_msgs.py): reads Tandem's topics, reports the type and
reliability each matched writer announced, summarises what it received, and
writes the e-stop and stop topics when told. Driven by the e2e test
(tests/e2e/ros2/): one command a line on stdin, one JSON object a line on
stdout.

Commands:
  matched SECONDS      wait until every topic has a writer; report each
  collect SECONDS      read for SECONDS; summarise each topic
  estop_rtt TEXT       write TEXT on estop; time until /diagnostics shows
                       the e-stop (ERROR, source ros2)
  publish NAME TEXT    write std_msgs/String TEXT on NAME (estop, stop, and
                       reset and start, which Tandem must never read)
  quit
"""

import argparse
import json
import math
import sys
import time

from cyclonedds.domain import DomainParticipant
from cyclonedds.pub import DataWriter
from cyclonedds.qos import Policy, Qos
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration

import ros2_msgs as m

parser = argparse.ArgumentParser()
parser.add_argument("--domain", type=int, default=0)
parser.add_argument("--namespace", default="/tandem")
args = parser.parse_args()
ns = args.namespace.rstrip("/")

# What a ROS 2 node would subscribe to, by the DDS names rmw uses.
TOPICS = {
    "wrench": (f"rt{ns}/wrench", m.WrenchStamped),
    "cmd_vel": (f"rt{ns}/cmd_vel", m.TwistStamped),
    "tf": ("rt/tf", m.TFMessage),
    "diagnostics": ("rt/diagnostics", m.DiagnosticArray),
    "telemetry": (f"rt{ns}/telemetry", m.Telemetry),
}

dp = DomainParticipant(args.domain)
# Best effort readers match every writer, whatever its reliability, so the
# writer's own QoS can be read off the match.
any_writer = Qos(Policy.Reliability.BestEffort, Policy.History.KeepLast(1000))
readers = {
    key: DataReader(dp, Topic(dp, name, cls), qos=any_writer)
    for key, (name, cls) in TOPICS.items()
}
reliable = Qos(
    Policy.Reliability.Reliable(duration(seconds=1)),
    Policy.History.KeepLast(10),
    Policy.Durability.Volatile,
)
writers = {
    name: DataWriter(dp, Topic(dp, f"rt{ns}/{name}", m.String), qos=reliable)
    for name in ("estop", "stop", "reset", "start")
}


def out(obj):
    sys.stdout.write(json.dumps(obj) + "\n")
    sys.stdout.flush()




def describe(qos):
    """The reliability and durability a writer announced (discovery does
    not carry its history: that is the writer's own business)."""
    rel = dur = None
    for p in qos:
        text = repr(p)
        if text.startswith("Policy.Reliability."):
            rel = "reliable" if text.startswith("Policy.Reliability.Reliable") else "best_effort"
        if text.startswith("Policy.Durability."):
            dur = text[len("Policy.Durability."):].lower()
    return {"reliability": rel, "durability": dur}


def matched(seconds):
    end = time.monotonic() + seconds
    report = {}
    while time.monotonic() < end:
        report = {}
        for key, r in readers.items():
            handles = r.get_matched_publications()
            if handles:
                ep = r.get_matched_publication_data(handles[0])
                report[key] = {"topic": ep.topic_name, "type": ep.type_name, "writers": len(handles)}
                report[key].update(describe(ep.qos))
        if len(report) == len(readers):
            break
        time.sleep(0.05)
    out({"matched": report})


def absmax(values):
    return max((abs(v) for v in values), default=0.0)


def collect(seconds):
    # Only what arrives from now on: the readers keep what came before.
    for r in readers.values():
        while r.take(N=1000):
            pass
    got = {key: [] for key in readers}
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        for key, r in readers.items():
            # An invalid sample marks a writer gone (Tandem stopping).
            got[key].extend(x for x in r.take(N=1000) if type(x).__name__ != "InvalidSample")
        time.sleep(0.01)
    w, c, tf, d, t = (got[k] for k in ("wrench", "cmd_vel", "tf", "diagnostics", "telemetry"))
    last_d = d[-1].status[0] if d else None
    last_t = t[-1] if t else None
    stamps = [x.header.stamp.sec + 1e-9 * x.header.stamp.nanosec for x in w]
    out({
        "seconds": seconds,
        "wrench": {
            "count": len(w),
            "frame_id": w[-1].header.frame_id if w else None,
            "max_force_x": absmax(x.wrench.force.x for x in w),
            "max_force_y": absmax(x.wrench.force.y for x in w),
            "max_torque_z": absmax(x.wrench.torque.z for x in w),
            "stamp_span_s": (max(stamps) - min(stamps)) if stamps else 0.0,
            "unix_lag_s": (time.time() - max(stamps)) if stamps else None,
        },
        "cmd_vel": {
            "count": len(c),
            "max_linear_x": absmax(x.twist.linear.x for x in c),
            "max_linear_y": absmax(x.twist.linear.y for x in c),
            "max_angular_z": absmax(x.twist.angular.z for x in c),
        },
        "tf": {
            "count": len(tf),
            "frames": sorted({f"{x.header.frame_id}->{x.child_frame_id}"
                              for msg in tf for x in msg.transforms}),
            "max_base_x": absmax(x.transform.translation.x for msg in tf
                                 for x in msg.transforms if x.child_frame_id == "base_link"),
        },
        "diagnostics": {
            "count": len(d),
            "level": last_d.level if last_d else None,
            "name": last_d.name if last_d else None,
            "message": last_d.message if last_d else None,
            "values": {kv.key: kv.value for kv in last_d.values} if last_d else {},
        },
        "telemetry": {
            "count": len(t),
            "control": last_t.control if last_t else None,
            "max_u_h_x": absmax(x.u_h[0] for x in t),
            "seq_span": (t[-1].seq - t[0].seq) if t else 0,
            "estop_source": last_t.estop_source if last_t else None,
            "finite_v": all(math.isfinite(v) for x in t for v in x.v),
        },
    })


def publish(name, text):
    w = writers[name]
    # Give Tandem's reader, if it has one, up to 3 s to match, then a
    # moment for it to match this writer back (the match is one-sided).
    end = time.monotonic() + 3.0
    while time.monotonic() < end and not w.get_matched_subscriptions():
        time.sleep(0.05)
    n = len(w.get_matched_subscriptions())
    if n:
        time.sleep(0.3)
    w.write(m.String(data=text))
    out({"published": name, "matched_readers": n})


def estop_rtt(text):
    """The e-stop's round trip as a ROS 2 node sees it: from the write to
    the first /diagnostics sample that shows it latched from ROS 2."""
    w = writers["estop"]
    end = time.monotonic() + 3.0
    while time.monotonic() < end and not w.get_matched_subscriptions():
        time.sleep(0.05)
    time.sleep(0.3)
    d = readers["diagnostics"]
    while d.take(N=1000):
        pass
    sent = time.monotonic()
    w.write(m.String(data=text))
    while time.monotonic() < sent + 5.0:
        for x in d.take(N=100):
            if type(x).__name__ == "InvalidSample":
                continue
            s = x.status[0]
            values = {kv.key: kv.value for kv in s.values}
            if s.level == 2 and values.get("estop_source") == "ros2":
                out({"estop_rtt_ms": (time.monotonic() - sent) * 1e3})
                return
        time.sleep(0.0005)
    out({"estop_rtt_ms": None})


out({"ready": True})
for line in sys.stdin:
    cmd = line.split(maxsplit=2)
    if not cmd:
        continue
    if cmd[0] == "matched":
        matched(float(cmd[1]))
    elif cmd[0] == "collect":
        collect(float(cmd[1]))
    elif cmd[0] == "estop_rtt":
        estop_rtt(line.split(maxsplit=1)[1].strip() if len(cmd) > 1 else "")
    elif cmd[0] == "publish":
        publish(cmd[1], cmd[2].strip() if len(cmd) > 2 else "")
    elif cmd[0] == "quit":
        break
