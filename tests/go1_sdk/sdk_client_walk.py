"""A short Go1 drive through Unitree's official SDK client.

Written from the SDK's documented high-level API (``UDP``, ``HighCmd``,
``HighState``, ``InitCmdData``, ``Recv`` / ``GetRecv``, ``SetSend`` /
``Send``), as a program written for a real Go1 would drive it, and pointed
at whatever answers on ``--robot`` (``tandem fake-go1`` in the tests). The
timeline is a robot's first drive, compressed to a few seconds at the
SDK's 2 ms period:

1. idle (mode 0) while the first state arrives;
2. force stand (mode 1): lean (roll), bow (pitch), look aside (yaw), then
   crouch (body height) with a combined pose;
3. walk (mode 2, trot) forward, then with a higher foot raise;
4. turn: walk an arc, then turn on the spot (yawSpeed);
5. stop (mode 0) and stand idle.

``--developer`` switches the SDK's developer mode on (``[setDeveloper]``,
process-wide), in which its client also accepts plain-CRC states; without
it the client runs as every Unitree example does.

Standard output carries one JSON object a tick: ``tick``, ``t`` (s since
start), ``phase``, ``recv`` (what ``Recv()`` returned), ``state`` (the
HighState fields the SDK decoded after ``GetRecv``: the last state it
accepted, whatever this tick's code) and ``cmd`` (the HighCmd fields as
the SDK holds them after ``SetSend``, read back from its own struct, so
they are the f32 values it sent). A last line ``{"summary": …}`` counts
the Recv codes.
"""

import argparse
import json
import time

import unitree_legged_sdk.robot_interface as sdk

HIGHLEVEL = 0xEE
PERIOD_S = 0.002

# (until s, phase, mode, gait, euler, body height, velocity, yaw speed,
# foot raise height): each row holds until its time.
TIMELINE = [
    (0.30, "idle", 0, 0, (0.0, 0.0, 0.0), 0.0, (0.0, 0.0), 0.0, 0.0),
    (0.55, "lean", 1, 0, (0.3, 0.0, 0.0), 0.0, (0.0, 0.0), 0.0, 0.0),
    (0.80, "bow", 1, 0, (0.0, -0.25, 0.0), 0.0, (0.0, 0.0), 0.0, 0.0),
    (1.05, "look", 1, 0, (0.0, 0.0, 0.4), 0.0, (0.0, 0.0), 0.0, 0.0),
    (1.40, "crouch", 1, 0, (-0.1, 0.15, -0.2), -0.08, (0.0, 0.0), 0.0, 0.0),
    (1.80, "walk", 2, 1, (0.0, 0.0, 0.0), 0.0, (0.4, 0.0), 0.0, 0.0),
    (2.10, "high-step", 2, 1, (0.0, 0.0, 0.0), 0.0, (0.3, 0.05), 0.0, 0.02),
    (2.40, "arc", 2, 1, (0.0, 0.0, 0.0), 0.0, (0.25, 0.0), 0.8, 0.0),
    (2.70, "spin", 2, 1, (0.0, 0.0, 0.0), 0.0, (0.0, 0.0), -1.2, 0.0),
    (3.10, "stop", 0, 0, (0.0, 0.0, 0.0), 0.0, (0.0, 0.0), 0.0, 0.0),
]


def decoded(state):
    """The HighState fields a program would read, as the SDK decoded them."""
    return {
        "mode": state.mode,
        "gait": state.gaitType,
        "position": list(state.position),
        "velocity": list(state.velocity),
        "yaw_speed": state.yawSpeed,
        "rpy": list(state.imu.rpy),
        "quaternion": list(state.imu.quaternion),
        "accelerometer": list(state.imu.accelerometer),
        "body_height": state.bodyHeight,
        "foot_raise_height": state.footRaiseHeight,
        "foot_force": list(state.footForce),
        "foot_force_est": list(state.footForceEst),
        "q": [state.motorState[i].q for i in range(12)],
        "motor_mode": [state.motorState[i].mode for i in range(12)],
        "motor_temperature": [state.motorState[i].temperature for i in range(12)],
        "soc": state.bms.SOC,
        "cell_mv": list(state.bms.cell_vol),
    }


def sent(cmd):
    """The HighCmd fields as the SDK holds them (f32 values)."""
    return {
        "level_flag": cmd.levelFlag,
        "mode": cmd.mode,
        "gait": cmd.gaitType,
        "speed_level": cmd.speedLevel,
        "foot_raise_height": cmd.footRaiseHeight,
        "body_height": cmd.bodyHeight,
        "euler": list(cmd.euler),
        "velocity": list(cmd.velocity),
        "yaw_speed": cmd.yawSpeed,
    }


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--robot", required=True, help="HOST:PORT of the robot")
    ap.add_argument("--local-port", type=int, required=True)
    ap.add_argument("--developer", action="store_true")
    args = ap.parse_args()
    host, port = args.robot.rsplit(":", 1)

    udp = sdk.UDP(HIGHLEVEL, args.local_port, host, int(port))
    if args.developer:
        udp.SetSend("[setDeveloper]")
    cmd = sdk.HighCmd()
    state = sdk.HighState()
    udp.InitCmdData(cmd)

    codes = {}
    start = time.monotonic()
    tick = 0
    for until, phase, mode, gait, euler, height, velocity, yaw_speed, foot in TIMELINE:
        while tick * PERIOD_S < until:
            # Absolute deadlines: a late tick does not push the rest back.
            delay = start + tick * PERIOD_S - time.monotonic()
            if delay > 0:
                time.sleep(delay)
            code = udp.Recv()
            codes[str(code)] = codes.get(str(code), 0) + 1
            udp.GetRecv(state)

            cmd.mode = mode
            cmd.gaitType = gait
            cmd.speedLevel = 0
            cmd.footRaiseHeight = foot
            cmd.bodyHeight = height
            cmd.euler = list(euler)
            cmd.velocity = list(velocity)
            cmd.yawSpeed = yaw_speed
            cmd.reserve = 0
            udp.SetSend(cmd)
            udp.Send()

            print(json.dumps({
                "tick": tick,
                "t": time.monotonic() - start,
                "phase": phase,
                "recv": code,
                "state": decoded(state),
                "cmd": sent(cmd),
            }))
            tick += 1
    print(json.dumps({"summary": {"ticks": tick, "recv_codes": codes}}), flush=True)


if __name__ == "__main__":
    main()
