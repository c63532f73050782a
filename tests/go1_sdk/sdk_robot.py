"""A Go1 built on Unitree's official SDK, for `tandem serve --backend go1`.

The robot side of the SDK's own `UDP` class (its server mode: it waits for
a client, answers the address that last sent) takes the HighCmds Tandem
sends and answers each with a HighState that the SDK seals with its own
CRC: plain, or (``--crc encrypted``) put through the SDK's own
``[encryptCRC]``. ``--developer`` switches the SDK's developer mode on
(``[setDeveloper]``), in which it accepts a plain-CRC command with level
flag 0xEE; without it the server class takes plain CRC only with 0x00.

The body is a small kinematic model (first-order velocity lag, integrated
pose, a trot's diagonal foot contacts), enough for every field Tandem
decodes to have a value worth checking. Its IMU's accelerometer carries
noise, as a real one does, so no two states repeat byte for byte.

Standard input takes one command a line: ``crc`` (the next state with a
flipped byte), ``short`` (only 100 bytes), ``head`` (a bad head, CRC
sealed over it), ``mute`` / ``unmute``, ``mark NAME`` (notes how many
commands were taken by then), ``quit``. Standard output carries
one JSON object a line: ``ready`` (with the SDK's check of the state
layout), ``injected``, and at ``quit`` the ``summary``: the SDK's Recv()
codes, every command in order, the marks, and every distinct command decoded field by
field and re-encoded by the SDK's client, byte for byte.
"""

import argparse
import json
import math
import os
import random
import select
import socket
import struct
import sys
import time

import unitree_legged_sdk.robot_interface as sdk

HIGH_CMD_LEN = 129
HIGH_STATE_LEN = 1087

# HighCmd, SDK comm.h (go1, 3.8.x): packed little-endian.
CMD_LAYOUT = "<2sBB2I2IHBBBff2f3f2ffBBBB12B40BII"
assert struct.calcsize(CMD_LAYOUT) == HIGH_CMD_LEN
CMD_FIELDS = (
    ["head", "levelFlag", "frameReserve", "SN0", "SN1", "version0", "version1",
     "bandWidth", "mode", "gaitType", "speedLevel", "footRaiseHeight",
     "bodyHeight", "position0", "position1", "euler0", "euler1", "euler2",
     "velocity0", "velocity1", "yawSpeed", "bms_off", "bms_r0", "bms_r1", "bms_r2"]
    + [f"led{i}" for i in range(12)]
    + [f"wireless{i}" for i in range(40)]
    + ["reserve", "crc"]
)

# Offsets of the HighState fields this robot fills (SDK comm.h).
QUATERNION, GYRO, ACCEL, RPY, IMU_TEMP = 22, 38, 50, 62, 74
MOTOR_STATE, MOTOR_LEN = 75, 38
BMS = 835
FOOT_FORCE, FOOT_FORCE_EST = 869, 877
MODE, PROGRESS, GAIT, FOOT_RAISE = 885, 886, 890, 891
POSITION, BODY_HEIGHT, VELOCITY, YAW_SPEED = 895, 907, 911, 923

LAG_S = 0.1
STANDING_FOOT_FORCE = (142, 151, 147, 139)  # raw sensor units
AIR_FOOT_FORCE = 6
TROT_HZ = 2.0


def decode_cmd(raw):
    values = struct.unpack(CMD_LAYOUT, raw)
    return dict(zip(CMD_FIELDS, values))


class Body:
    """The robot's kinematics: velocity lags the walk command, the pose
    integrates it, the feet trot in diagonal pairs while it walks."""

    def __init__(self, pose):
        self.pose = list(pose)  # x m, y m, yaw rad (world)
        self.velocity = [0.0, 0.0, 0.0]  # vx, vy, yaw rate (body)
        self.target = [0.0, 0.0, 0.0]
        self.mode = 0
        self.gait = 0
        self.body_height = 0.28
        self.level_flag = 0xEE
        self.phase = 0.0
        self.last = None

    def command(self, cmd, now):
        self.level_flag = cmd["levelFlag"]
        self.mode = cmd["mode"]
        walking = cmd["mode"] == 2
        self.gait = cmd["gaitType"] if walking else 0
        self.target = (
            [cmd["velocity0"], cmd["velocity1"], cmd["yawSpeed"]] if walking else [0.0] * 3
        )
        self.body_height = 0.28 + cmd["bodyHeight"]
        self.step(now)

    def step(self, now):
        if self.last is not None:
            dt = min(max(now - self.last, 0.0), 0.1)
            alpha = 1.0 - math.exp(-dt / LAG_S)
            self.velocity = [v + alpha * (t - v) for v, t in zip(self.velocity, self.target)]
            vx, vy, wz = self.velocity
            x, y, yaw = self.pose
            c, s = math.cos(yaw), math.sin(yaw)
            self.pose = [x + (vx * c - vy * s) * dt, y + (vx * s + vy * c) * dt, yaw + wz * dt]
            if self.mode == 2 and any(abs(v) > 1e-3 for v in self.velocity):
                self.phase = (self.phase + TROT_HZ * dt) % 1.0
            else:
                self.phase = 0.0
        self.last = now

    def feet(self):
        """FR, FL, RR, RL: on a trot's half cycle one diagonal pair is up."""
        if self.mode != 2 or self.phase == 0.0:
            return list(STANDING_FOOT_FORCE)
        up = (1, 2) if self.phase < 0.5 else (0, 3)
        return [AIR_FOOT_FORCE if i in up else 2 * f for i, f in enumerate(STANDING_FOOT_FORCE)]

    def state_bytes(self, rng):
        b = bytearray(HIGH_STATE_LEN)
        b[0:2] = b"\xfe\xef"
        b[2] = self.level_flag
        x, y, yaw = self.pose
        vx, vy, wz = self.velocity
        wrapped = math.atan2(math.sin(yaw), math.cos(yaw))
        struct.pack_into("<4f", b, QUATERNION, math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2))
        struct.pack_into("<3f", b, GYRO, 0.0, 0.0, wz)
        noise = [rng.uniform(-0.02, 0.02) for _ in range(3)]
        struct.pack_into("<3f", b, ACCEL, noise[0], noise[1], 9.81 + noise[2])
        struct.pack_into("<3f", b, RPY, 0.0, 0.0, wrapped)
        struct.pack_into("<b", b, IMU_TEMP, 31)
        stand = (0.0, 0.67, -1.3)
        for joint in range(12):
            struct.pack_into("<Bf", b, MOTOR_STATE + joint * MOTOR_LEN, 0x0A, stand[joint % 3])
        # version, status, SOC, current mA, cycle, NTCs, ten cells of mV
        struct.pack_into("<BBBBiH4b10H", b, BMS, 1, 2, 3, 87, -2100, 12, 30, 31, 33, 34, *([4105] * 10))
        feet = self.feet()
        struct.pack_into("<4h", b, FOOT_FORCE, *feet)
        struct.pack_into("<4h", b, FOOT_FORCE_EST, *feet)
        struct.pack_into("<BfBf", b, MODE, self.mode, 0.0, self.gait, 0.08)
        struct.pack_into("<3ff3ff", b, POSITION, x, y, 0.0, self.body_height, vx, vy, 0.0, wz)
        return bytes(b)


def sdk_socket(port):
    """The SDK's own socket (a duplicate of its descriptor), for what the
    SDK will not send itself: a frame spoiled after the SDK sealed it."""
    for name in os.listdir("/proc/self/fd"):
        fd = int(name)
        try:
            s = socket.fromfd(fd, socket.AF_INET, socket.SOCK_DGRAM)
        except OSError:
            continue
        try:
            if s.type == socket.SOCK_DGRAM and s.getsockname()[1] == port:
                return s
        except OSError:
            pass
        s.close()
    raise RuntimeError(f"no SDK socket on port {port}")


class Sealer:
    """The SDK's client class as an encoder: whatever it is given goes out,
    sealed by the SDK, to a local socket that hands the bytes back."""

    def __init__(self, length, encrypted):
        self.sink = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sink.bind(("127.0.0.1", 0))
        self.sink.settimeout(1.0)
        self.encrypted = encrypted
        self.length = length
        port = self.sink.getsockname()[1]
        if length == HIGH_CMD_LEN:
            self.udp = sdk.UDP(0xEE, free_port(), "127.0.0.1", port)
        else:
            self.udp = sdk.UDP(free_port(), "127.0.0.1", port, length, HIGH_CMD_LEN, False,
                               sdk.RecvEnum.nonBlock)

    def seal(self, payload):
        self.udp.SetSend(payload)
        if self.encrypted:
            self.udp.SetSend("[encryptCRC]")
        self.udp.Send()
        data, _ = self.sink.recvfrom(4096)
        return data


def free_port():
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


def layout_check(body):
    """A state this robot writes, sealed by the SDK and decoded by the SDK's
    own client (default mode, or developer mode where it is on): the
    fields the SDK reads must be the ones written."""
    rng = random.Random(7)
    # Encrypted: the form the SDK's client takes in its default mode too.
    packet = Sealer(HIGH_STATE_LEN, True).seal(body.state_bytes(rng))
    # The client takes states from its robot's address only: send from it.
    out = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    out.bind(("127.0.0.1", 0))
    client_port = free_port()
    client = sdk.UDP(0xEE, client_port, "127.0.0.1", out.getsockname()[1])
    out.sendto(packet, ("127.0.0.1", client_port))
    time.sleep(0.01)
    code = client.Recv()
    state = sdk.HighState()
    client.GetRecv(state)
    return {
        "recv": code,
        "mode": state.mode,
        "position": list(state.position),
        "rpy": list(state.imu.rpy),
        "soc": state.bms.SOC,
        "foot_force": list(state.footForce),
        "expected": {"mode": body.mode, "position": [body.pose[0], body.pose[1], 0.0],
                     "yaw": body.pose[2], "soc": 87, "foot_force": body.feet()},
    }


def reencode(cmds):
    """Each distinct command's fields, set on the SDK's own HighCmd and
    encoded by its client: byte-identical or not."""
    sealer = Sealer(HIGH_CMD_LEN, False)
    results = []
    for raw in cmds:
        c = decode_cmd(raw)
        cmd = sdk.HighCmd()
        sealer.udp.InitCmdData(cmd)
        cmd.levelFlag = c["levelFlag"]
        cmd.frameReserve = c["frameReserve"]
        cmd.SN = [c["SN0"], c["SN1"]]
        cmd.version = [c["version0"], c["version1"]]
        cmd.bandWidth = c["bandWidth"]
        cmd.mode = c["mode"]
        cmd.gaitType = c["gaitType"]
        cmd.speedLevel = c["speedLevel"]
        cmd.footRaiseHeight = c["footRaiseHeight"]
        cmd.bodyHeight = c["bodyHeight"]
        cmd.position = [c["position0"], c["position1"]]
        cmd.euler = [c["euler0"], c["euler1"], c["euler2"]]
        cmd.velocity = [c["velocity0"], c["velocity1"]]
        cmd.yawSpeed = c["yawSpeed"]
        cmd.reserve = c["reserve"]
        cmd.wirelessRemote = [c[f"wireless{i}"] for i in range(40)]
        sealer.udp.SetSend(cmd)
        sealer.udp.Send()
        again, _ = sealer.sink.recvfrom(4096)
        fields = {k: c[k] for k in ("levelFlag", "mode", "gaitType", "speedLevel",
                                    "footRaiseHeight", "bodyHeight", "velocity0",
                                    "velocity1", "yawSpeed", "bms_off")}
        fields["euler"] = [c["euler0"], c["euler1"], c["euler2"]]
        fields["nonzero_tail"] = any(c[f"led{i}"] for i in range(12)) or c["bms_r0"] != 0
        results.append({"hex": raw.hex(), "identical": again == raw, "fields": fields})
    return results


def raw_command(udp):
    """The datagram the SDK's server took, read back from the SDK's own copy
    of it (GetRecv copies the received bytes into the struct it is given;
    a HighState's first 129 bytes are head, flags, SN, version, bandWidth,
    the IMU, one motor and part of the next)."""
    s = sdk.HighState()
    udp.GetRecv(s)
    m0, m1 = s.motorState[0], s.motorState[1]
    floats = (list(s.imu.quaternion) + list(s.imu.gyroscope) + list(s.imu.accelerometer)
              + list(s.imu.rpy) + [m0.q, m0.dq, m0.ddq, m0.tauEst, m0.q_raw, m0.dq_raw,
                                   m0.ddq_raw, m1.q, m1.dq, m1.ddq, m1.tauEst])
    if any(math.isnan(f) for f in floats):
        return None  # a NaN's payload may not survive the float round trip
    raw = struct.pack(
        "<2BBB2I2IH4f3f3f3fbB7fb2IB4f",
        *s.head, s.levelFlag, s.frameReserve, *s.SN, *s.version, s.bandWidth,
        *s.imu.quaternion, *s.imu.gyroscope, *s.imu.accelerometer, *s.imu.rpy,
        s.imu.temperature, m0.mode, m0.q, m0.dq, m0.ddq, m0.tauEst, m0.q_raw, m0.dq_raw,
        m0.ddq_raw, m0.temperature, *m0.reserve, m1.mode, m1.q, m1.dq, m1.ddq, m1.tauEst,
    )
    return raw[:HIGH_CMD_LEN]


def emit(obj):
    print(json.dumps(obj), flush=True)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--port", type=int, required=True)
    ap.add_argument("--crc", choices=["plain", "encrypted"], default="plain")
    ap.add_argument("--developer", action="store_true")
    ap.add_argument("--pose", type=float, nargs=3, default=[1.25, -0.5, 0.3])
    args = ap.parse_args()
    encrypted = args.crc == "encrypted"

    udp = sdk.UDP(args.port, HIGH_STATE_LEN, HIGH_CMD_LEN, True, sdk.RecvEnum.nonBlock, False)
    if args.developer:
        udp.SetSend("[setDeveloper]")
    raw_sock = sdk_socket(args.port)
    sealer = Sealer(HIGH_STATE_LEN, encrypted)
    body = Body(args.pose)
    emit({"event": "ready", "layout": layout_check(body)})

    rng = random.Random(1)
    codes = {}
    sequence = []  # [mode, vx, vy, yaw rate] of each accepted command
    distinct = {}
    unreadable = 0
    sent = 0
    injected = []
    marks = {}
    muted = False
    epoch = time.monotonic()
    running = True
    while running:
        ready, _, _ = select.select([raw_sock, sys.stdin], [], [], 0.005)
        now = time.monotonic() - epoch
        if sys.stdin in ready:
            line = sys.stdin.readline().strip()
            if line in ("", "quit"):
                running = False
            elif line == "mute":
                muted = True
            elif line == "unmute":
                muted = False
            elif line.startswith("mark "):
                # Where the commands taken so far end: the driver's
                # moments (a stop's end, an e-stop) in the sequence.
                marks[line[5:]] = len(sequence)
            else:
                injected.append(line)
            emit({"event": "stdin", "line": line})
        if raw_sock not in ready:
            body.step(now)
            continue
        # Who sent it (the SDK answers the same address), without taking it.
        _, peer = raw_sock.recvfrom(4096, socket.MSG_PEEK)
        code = udp.Recv()
        codes[str(code)] = codes.get(str(code), 0) + 1
        if code != 0:
            continue
        raw = raw_command(udp)
        if raw is None:
            unreadable += 1
            continue
        if raw not in distinct and len(distinct) < 20000:
            distinct[raw] = None
        cmd = decode_cmd(raw)
        sequence.append([cmd["mode"], cmd["velocity0"], cmd["velocity1"], cmd["yawSpeed"]])
        body.command(cmd, now)
        if muted:
            continue
        payload = body.state_bytes(rng)
        if injected:
            kind = injected.pop(0)
            packet = bytearray(sealer.seal(payload))
            if kind == "crc":
                packet[HIGH_STATE_LEN // 2] ^= 0x5A
            elif kind == "short":
                packet = packet[:100]
            elif kind == "head":
                packet = bytearray(sealer.seal(b"\x00\x00" + payload[2:]))
            raw_sock.sendto(bytes(packet), peer)
            emit({"event": "injected", "kind": kind})
            continue
        udp.SetSend(payload)
        if encrypted:
            udp.SetSend("[encryptCRC]")
        udp.Send()
        sent += 1

    emit({
        "event": "summary",
        "recv_codes": codes,
        "states_sent": sent,
        "unreadable": unreadable,
        "sequence": sequence,
        "marks": marks,
        "distinct": reencode(list(distinct)),
    })


if __name__ == "__main__":
    main()
