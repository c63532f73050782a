"""Unitree's own SportClient (SDK2) against `tandem fake-go2`.

What a Go2 program does first: the api version, BalanceStand, StopMove;
then Move at 50 Hz for ``--walk-s`` seconds, then nothing (the stand-in
drops to zero after its Move timeout), then StopMove again, and one api
the stand-in does not serve. The state is read with the SDK's own
``ChannelSubscriber`` all along. Prints one JSON object: each call's code,
how many Moves were sent, the state's rate, the velocity at the end of the
walk and after the silence, and Move → first state showing it (ms).
"""

import argparse
import json
import threading
import time

import unitree  # noqa: F401  (the SDK as published, before its modules)
from unitree_sdk2py.core.channel import ChannelFactoryInitialize, ChannelSubscriber
from unitree_sdk2py.go2.sport.sport_client import SportClient
from unitree_sdk2py.idl.unitree_go.msg.dds_ import SportModeState_


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--domain", type=int, default=0)
    ap.add_argument("--walk-s", type=float, default=1.0)
    ap.add_argument("--silence-s", type=float, default=1.0)
    args = ap.parse_args()

    ChannelFactoryInitialize(args.domain)
    lock = threading.Lock()
    states = []

    def on_state(s):
        with lock:
            states.append((time.monotonic(), s.velocity[0], s.yaw_speed, s.mode, s.position[0]))

    sub = ChannelSubscriber("rt/sportmodestate", SportModeState_)
    sub.Init(on_state, 10)
    client = SportClient()
    client.SetTimeout(1.0)
    client.Init()
    end = time.monotonic() + 10
    while time.monotonic() < end:
        with lock:
            if states:
                break
        time.sleep(0.05)

    out = {}
    out["version"] = list(client._CallBase(1, "{}"))
    out["balance_stand"] = client.BalanceStand()
    out["stop_move"] = client.StopMove()
    with lock:
        n0, t0 = len(states), time.monotonic()
    time.sleep(1.0)
    with lock:
        out["state_hz"] = (len(states) - n0) / (time.monotonic() - t0)

    sent = 0
    first_move_at = time.monotonic()
    walk_end = first_move_at + args.walk_s
    while time.monotonic() < walk_end:
        if client.Move(0.3, 0.0, 0.2) == 0:
            sent += 1
        time.sleep(0.02)
    out["moves_sent"] = sent
    with lock:
        out["walking"] = {"vx": states[-1][1], "wz": states[-1][2], "mode": states[-1][3],
                          "x": states[-1][4]}
        shown = [t for (t, vx, _, _, _) in states if t >= first_move_at and vx > 1e-4]
    out["move_to_state_ms"] = (shown[0] - first_move_at) * 1e3 if shown else None
    time.sleep(args.silence_s)
    with lock:
        out["after_silence"] = {"vx": states[-1][1], "wz": states[-1][2]}
    out["stop_move_again"] = client.StopMove()
    out["front_flip"] = client.FrontFlip()
    print(json.dumps(out), flush=True)


if __name__ == "__main__":
    main()
