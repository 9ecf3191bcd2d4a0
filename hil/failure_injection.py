"""The simulator's side of MAV_CMD_INJECT_FAILURE (PX4 SITL: ``SimulatorMavlink::
check_failure_injections`` and the sensor simulators), for the built-in world.

:func:`sensor_failure_handlers` maps PX4's failure units to the sensor models' ``inject_failure``
(:mod:`hil.sensors`): GYRO (0) and ACCEL (1) → the IMU's "gyro" / "accel", MAG (2) → "mag",
BARO (3) → "baro", GPS (4) → "gps". Types OK (0), OFF (1) and STUCK (2) are supported (the models'
"ok" / "off" / "stuck"); WRONG, GARBAGE, SLOW, DELAYED, INTERMITTENT are not (UNSUPPORTED). The
instance is 1-based (0 = all); the built-in world has one sensor of each kind, so only 0 and 1
are accepted. The estimator then loses what the sensor fed it and PX4's reactions follow
(e.g. GPS off: dead reckoning for EKF2_NOAID_TOUT, then no global position → the failsafe's
mode fallback).

Not handled here (UNSUPPORTED): motors (101: the built-in dynamics has no per-motor failure
yet), battery (100), RC signal (104), MAVLink signal (105), servos, airspeed, flow, distance.
"""

from __future__ import annotations

from collections.abc import Iterable

from fcu.commander.failure_injector import (
    FAILURE_TYPE_OFF,
    FAILURE_TYPE_OK,
    FAILURE_TYPE_STUCK,
    FAILURE_UNIT_SENSOR_ACCEL,
    FAILURE_UNIT_SENSOR_BARO,
    FAILURE_UNIT_SENSOR_GPS,
    FAILURE_UNIT_SENSOR_GYRO,
    FAILURE_UNIT_SENSOR_MAG,
    FailureHandler,
)

_MODES = {FAILURE_TYPE_OK: "ok", FAILURE_TYPE_OFF: "off", FAILURE_TYPE_STUCK: "stuck"}
_SENSORS = {
    FAILURE_UNIT_SENSOR_GYRO: "gyro",
    FAILURE_UNIT_SENSOR_ACCEL: "accel",
    FAILURE_UNIT_SENSOR_MAG: "mag",
    FAILURE_UNIT_SENSOR_BARO: "baro",
    FAILURE_UNIT_SENSOR_GPS: "gps",
}


def _handler(module, sensor: str) -> FailureHandler:
    def handle(failure_type: int, instance: int) -> bool:
        mode = _MODES.get(failure_type)
        if mode is None or instance not in (0, 1):
            return False
        module.inject_failure(sensor, mode)
        return True
    return handle


def _has(module, sensor: str) -> bool:
    if not hasattr(module, "inject_failure"):
        return False
    failures = getattr(module, "failures", None)
    if isinstance(failures, dict):
        return sensor in failures
    name = type(module).__name__.lower()
    return name.startswith(sensor)


def sensor_failure_handlers(modules: Iterable[object]) -> dict[int, FailureHandler]:
    """Failure unit → handler for the sensor models among ``modules`` that have the sensor."""
    modules = list(modules)
    out: dict[int, FailureHandler] = {}
    for unit, sensor in _SENSORS.items():
        for m in modules:
            if _has(m, sensor):
                out[unit] = _handler(m, sensor)
                break
    return out
