"""A Go2 built on Unitree's official SDK2, for `tandem serve --backend go2`.

The sport service as the SDK serves it: its rpc ``Server`` named
``sport`` (api version "1.0.0.1"; BalanceStand, StopMove, StandUp,
StandDown and Move registered as handlers, Move taken without a reply as
the SDK's client sends it), and its ``ChannelPublisher`` writing
``SportModeState_`` on ``rt/sportmodestate`` at 500 Hz. A second reader
on ``rt/api/sport/request`` (the SDK's ``ChannelSubscriber``) keeps every
request as it arrived, header and all, decoded by the SDK's own IDL.

The body is a small kinematic model: a first-order lag to the last Move,
an integrated pose starting at ``--pose``, an IMU with a little noise and
a stamp that moves, so every field Tandem reads has a value worth
checking.

Standard input takes one command a line: ``mute`` / ``unmute`` (stop and
resume the state), ``mark NAME`` (notes how many requests were taken by
then; answers ``marked``), ``quit``. Standard output carries one JSON object a line:
``ready``, ``stdin`` (each line read), ``marked`` (with the last state
published), and at
``quit`` the ``summary``: every request in order (time, id, api id,
noreply, parameter), the marks, the handlers' counts and the last state
published.
"""

import argparse
import json
import math
import random
import select
import sys
import threading
import time

import unitree  # noqa: F401  (the SDK as published, before its modules)
from unitree_sdk2py.core.channel import (
    ChannelFactoryInitialize,
    ChannelPublisher,
    ChannelSubscriber,
)
from unitree_sdk2py.idl.default import (
    unitree_go_msg_dds__SportModeState_,
)
from unitree_sdk2py.idl.unitree_api.msg.dds_ import Request_
from unitree_sdk2py.idl.unitree_go.msg.dds_ import SportModeState_
from unitree_sdk2py.rpc.server import Server

TAU_S = 0.1
PERIOD_S = 0.002


def say(obj):
    sys.stdout.write(json.dumps(obj) + "\n")
    sys.stdout.flush()


class Body:
    def __init__(self, pose):
        self.lock = threading.Lock()
        self.target = [0.0, 0.0, 0.0]
        self.v = [0.0, 0.0, 0.0]
        self.pose = list(pose)
        self.mode = 1
        self.counts = {}

    def handler(self, name, fn=None):
        def handle(parameter):
            with self.lock:
                self.counts[name] = self.counts.get(name, 0) + 1
                if fn is not None:
                    fn(parameter)
            return 0, ""

        return handle

    def on_move(self, parameter):
        p = json.loads(parameter)
        self.target = [float(p["x"]), float(p["y"]), float(p["z"])]
        if self.mode in (0, 1, 3):
            self.mode = 3

    def on_stop(self, _parameter):
        self.target = [0.0, 0.0, 0.0]

    def on_stand(self, _parameter):
        self.target = [0.0, 0.0, 0.0]
        self.mode = 1

    def step(self, dt):
        with self.lock:
            a = 1.0 - math.exp(-dt / TAU_S)
            for i in range(3):
                self.v[i] += a * (self.target[i] - self.v[i])
            c, s = math.cos(self.pose[2]), math.sin(self.pose[2])
            self.pose[0] += dt * (c * self.v[0] - s * self.v[1])
            self.pose[1] += dt * (s * self.v[0] + c * self.v[1])
            self.pose[2] += dt * self.v[2]
            return list(self.v), list(self.pose), self.mode


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--domain", type=int, default=0)
    ap.add_argument("--pose", type=float, nargs=3, default=[0.0, 0.0, 0.0])
    args = ap.parse_args()

    ChannelFactoryInitialize(args.domain)
    body = Body(args.pose)
    requests = []
    req_lock = threading.Lock()

    def keep(r):
        h = r.header
        with req_lock:
            requests.append([time.monotonic(), h.identity.id, h.identity.api_id,
                             bool(h.policy.noreply), r.parameter])

    log = ChannelSubscriber("rt/api/sport/request", Request_)
    log.Init(keep, 4096)
    server = Server("sport")
    server._SetApiVersion("1.0.0.1")
    server._RegistHandler(1002, body.handler("BalanceStand", body.on_stand), False)
    server._RegistHandler(1003, body.handler("StopMove", body.on_stop), False)
    server._RegistHandler(1004, body.handler("StandUp", body.on_stand), False)
    server._RegistHandler(1005, body.handler("StandDown"), False)
    server._RegistHandler(1008, body.handler("Move", body.on_move), False)
    server.Start(False)
    pub = ChannelPublisher("rt/sportmodestate", SportModeState_)
    pub.Init()

    muted = threading.Event()
    done = threading.Event()
    last = {}
    published = [0]

    def publish():
        rng = random.Random(7)
        t0 = time.monotonic()
        next_t = t0
        prev = t0
        while not done.is_set():
            now = time.monotonic()
            v, pose, mode = body.step(now - prev)
            prev = now
            if not muted.is_set():
                s = unitree_go_msg_dds__SportModeState_()
                elapsed = now - t0
                s.stamp.sec, s.stamp.nanosec = int(elapsed), int((elapsed % 1) * 1e9)
                s.mode, s.gait_type = mode, 1 if mode == 3 else 0
                s.position = [pose[0], pose[1], 0.0]
                s.velocity = [v[0], v[1], 0.0]
                s.yaw_speed = v[2]
                s.body_height = 0.32
                s.imu_state.rpy = [0.0, 0.0, pose[2]]
                s.imu_state.accelerometer = [rng.uniform(-0.02, 0.02), rng.uniform(-0.02, 0.02), 9.81]
                s.foot_force = [120, 121, 119, 122]
                pub.Write(s)
                published[0] += 1
                last.update(mode=mode, position=[pose[0], pose[1]], yaw=pose[2],
                            velocity=[v[0], v[1]], yaw_speed=v[2])
            next_t += PERIOD_S
            time.sleep(max(0.0, next_t - time.monotonic()))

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
        say({"event": "stdin", "line": line})
        if line == "mute":
            muted.set()
        elif line == "unmute":
            muted.clear()
        elif line.startswith("mark "):
            with req_lock:
                marks[line[5:]] = len(requests)
            say({"event": "marked", "name": line[5:], "last_state": dict(last)})
        elif line == "quit":
            break
    # Requests still on their way (the last StopMove at exit) land first.
    time.sleep(0.5)
    done.set()
    with req_lock:
        reqs = list(requests)
    with body.lock:
        counts = dict(body.counts)
    say({"event": "summary", "requests": reqs, "marks": marks, "counts": counts,
         "published": published[0], "last_state": last})


if __name__ == "__main__":
    main()
