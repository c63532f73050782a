"""The layout check's sample, as Unitree's SDK2 encodes it.

One ``SportModeState_`` and one Move ``Request_`` with every field set to
a value of its own (arrays counting, signs mixed), serialised by the
SDK's IDL classes (CycloneDDS's XCDR1, little endian, with the 4-byte
encapsulation header). Run alone it prints them as one JSON line, for
the Rust side to compare with its own encoding byte for byte.
"""

import json

import unitree  # noqa: F401  (the SDK as published, before its modules)
from unitree_sdk2py.idl.default import unitree_go_msg_dds__SportModeState_
from unitree_sdk2py.idl.unitree_api.msg.dds_ import (
    Request_,
    RequestHeader_,
    RequestIdentity_,
    RequestLease_,
    RequestPolicy_,
)


def layout_sample():
    """A state and a Move request with every field set, as the SDK encodes them."""
    s = unitree_go_msg_dds__SportModeState_()
    s.stamp.sec, s.stamp.nanosec = 1234, 567890
    s.error_code = 7
    s.imu_state.quaternion = [1.0, 0.25, -0.5, 0.125]
    s.imu_state.gyroscope = [0.5, -0.25, 2.0]
    s.imu_state.accelerometer = [0.01, -0.02, 9.81]
    s.imu_state.rpy = [0.1, -0.2, 0.3]
    s.imu_state.temperature = 41
    s.mode, s.progress, s.gait_type = 3, 0.5, 1
    s.foot_raise_height = 0.08
    s.position = [1.25, -0.5, 0.02]
    s.body_height = 0.32
    s.velocity = [0.3, -0.1, 0.0]
    s.yaw_speed = 0.2
    s.range_obstacle = [1.0, 2.0, 3.0, 4.0]
    s.foot_force = [120, -5, 300, 42]
    s.foot_position_body = [0.01 * i for i in range(12)]
    s.foot_speed_body = [-0.02 * i for i in range(12)]
    for i, p in enumerate(s.path_point):
        p.t_from_start, p.x, p.y, p.yaw = 0.1 * i, 0.2 * i, -0.3 * i, 0.05 * i
        p.vx, p.vy, p.vyaw = 0.5, -0.5, 0.25
    r = Request_(
        RequestHeader_(RequestIdentity_(987654321, 1008), RequestLease_(0), RequestPolicy_(0, True)),
        json.dumps({"x": 0.25, "y": -0.1, "z": 0.5}),
        [],
    )
    return s.serialize().hex(), r.serialize().hex()


if __name__ == "__main__":
    state_hex, move_hex = layout_sample()
    print(json.dumps({"state_hex": state_hex, "move_hex": move_hex}))
