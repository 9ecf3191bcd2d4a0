"""The pure setpoint decoders (fcu.mavlink.setpoints), without sockets."""

from __future__ import annotations

import math

from fcu.mavlink.setpoints import (
    Rejected,
    decode_attitude_target,
    decode_local_ned,
    thrust_from_scalar,
)

IDENTITY = (1.0, 0.0, 0.0, 0.0)


def test_thrust_mapping_by_mav_type():
    assert thrust_from_scalar(2, 0.5) == (0.0, 0.0, -0.5)  # quad
    assert thrust_from_scalar(13, 0.5) == (0.0, 0.0, -0.5)  # hexa
    assert thrust_from_scalar(1, 0.5) == (0.5, 0.0, 0.0)  # fixed wing
    assert thrust_from_scalar(10, 0.5) == (0.5, 0.0, 0.0)  # rover
    assert thrust_from_scalar(0, 0.5) == (0.0, 0.0, 0.0)  # generic: not set
    assert thrust_from_scalar(22, 0.5, vehicle_type=1) == (0.0, 0.0, -0.5)  # VTOL hovering
    assert thrust_from_scalar(22, 0.5, vehicle_type=2) == (0.5, 0.0, 0.0)  # VTOL in forward flight


def test_attitude_target_yaw_rate_and_thrust_body():
    at = decode_attitude_target(7, IDENTITY, (0.1, 0.2, 0.3), 0.4, (0.0, 0.0, 0.0), 2)
    assert at.use_attitude and not at.use_rates and math.isnan(at.yaw_sp_move_rate)
    at = decode_attitude_target(3, IDENTITY, (0.1, 0.2, 0.3), 0.4, (0.0, 0.0, 0.0), 2)
    assert at.yaw_sp_move_rate == 0.3
    at = decode_attitude_target(7 | 32, IDENTITY, (0, 0, 0), 0.4, (0.1, 0.0, -0.7), 2)
    assert at.thrust_body == (0.1, 0.0, -0.7)
    at = decode_attitude_target(7 | 64, IDENTITY, (0, 0, 0), 0.4, (0.0, 0.0, 0.0), 2)
    assert at.thrust_body == (0.0, 0.0, 0.0)  # throttle ignored
    at = decode_attitude_target(128 | 4, IDENTITY, (0.1, 0.2, 0.3), 0.4, (0, 0, 0), 2)
    assert at.use_rates and math.isnan(at.rates_frd[2]) and at.rates_frd[:2] == (0.1, 0.2)
    assert decode_attitude_target(128 | 2, IDENTITY, (0, 0, 0), 0.4, (0, 0, 0), 2) is None


def test_infinite_component_counts_as_set():
    sp = decode_local_ned(1, 3576, (math.inf, 0.0, 0.0), (0, 0, 0), (0, 0, 0), 0.0, 0.0, IDENTITY)
    assert not isinstance(sp, Rejected) and sp.flags == (True, False, False)


def test_body_ned_partial_acceleration_is_all_nan():
    mask = 7 | 56 | 64 | 3072  # position, velocity, AX and yaw ignored: AY, AZ used
    sp = decode_local_ned(8, mask, (0, 0, 0), (0, 0, 0), (1.0, 2.0, 3.0), 0.0, 0.0, IDENTITY)
    assert isinstance(sp, Rejected) and sp.text == "SET_POSITION_TARGET_LOCAL_NED invalid"
