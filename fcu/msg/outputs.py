"""Output-side messages: ``actuator_armed``, ``actuator_outputs``, ``esc_status``
(PX4 ``msg/ActuatorArmed.msg``, ``ActuatorOutputs.msg``, ``EscStatus.msg``, ``EscReport.msg``)."""

from __future__ import annotations

from dataclasses import dataclass

NUM_ACTUATOR_OUTPUTS = 16
CONNECTED_ESC_MAX = 8

ESC_CONNECTION_TYPE_PPM = 0
ESC_CONNECTION_TYPE_SERIAL = 1
ESC_CONNECTION_TYPE_ONESHOT = 2
ESC_CONNECTION_TYPE_I2C = 3
ESC_CONNECTION_TYPE_CAN = 4
ESC_CONNECTION_TYPE_DSHOT = 5

FAILURE_GENERIC = 6
"""EscReport.failures bit set when the ESC node's NodeStatus health is ERROR or CRITICAL."""

_NAN = float("nan")
_ZERO16: tuple[float, ...] = (0.0,) * NUM_ACTUATOR_OUTPUTS


@dataclass(slots=True)
class ActuatorArmed:
    """Arming state as the output drivers see it (topic ``actuator_armed``, published by the
    commander in PX4).

    Attributes:
        armed: outputs live.
        prearmed: functions that allow prearm control (not motors) are live while disarmed.
        ready_to_arm: informational.
        lockdown: forced disabled (emergency, HIL): every output at its disarmed value.
        kill: manual kill switch: every output at its disarmed value, motors stopped.
        termination: flight termination: every output at its failsafe value.
        in_esc_calibration_mode: ESC calibration (not emulated; kept for completeness).
    """

    timestamp_us: int
    armed: bool = False
    prearmed: bool = False
    ready_to_arm: bool = False
    lockdown: bool = False
    kill: bool = False
    termination: bool = False
    in_esc_calibration_mode: bool = False


@dataclass(slots=True)
class ActuatorOutputs:
    """What one output group actually drives (topic ``actuator_outputs``).

    Attributes:
        noutputs: number of valid entries in ``output``.
        output: NUM_ACTUATOR_OUTPUTS values in the group's units: PWM µs for ``PWM_MAIN``,
            DroneCAN raw command for ``UAVCAN_EC`` (65535 = disarmed sentinel, sent as 0),
            UAVCAN_SV units (0..1000) for ``UAVCAN_SV``. Unused entries are 0.
        group: the parameter prefix of the group (``PWM_MAIN``, ``UAVCAN_EC``, ...); PX4 has one
            topic instance per output driver instead.
    """

    timestamp_us: int
    noutputs: int = 0
    output: tuple[float, ...] = _ZERO16
    group: str = ""


@dataclass(slots=True)
class EscReport:
    """One ESC's feedback (PX4 ``EscReport``).

    Attributes:
        timestamp_us: when this ESC's report was last received (emulator time), 0 = never.
        esc_errorcount: error counter from the ESC (resets when the motor restarts).
        esc_rpm: RPM, negative = reverse.
        esc_voltage: V. esc_current: A (negative when regenerating). NaN = unknown.
        esc_temperature: °C (DroneCAN reports kelvin; converted). NaN = unknown.
        esc_address: DroneCAN node ID of the ESC.
        actuator_function: output function of the channel (101 = Motor1, ...), 0 = unknown.
        failures: bitmask of FAILURE_* bits.
        esc_power: % (power_rating_pct).
    """

    timestamp_us: int = 0
    esc_errorcount: int = 0
    esc_rpm: int = 0
    esc_voltage: float = _NAN
    esc_current: float = _NAN
    esc_temperature: float = _NAN
    motor_temperature: float = _NAN
    esc_address: int = 0
    esc_cmdcount: int = 0
    esc_state: int = 0
    actuator_function: int = 0
    failures: int = 0
    esc_power: int = 0


@dataclass(slots=True)
class EscStatus:
    """ESC feedback of all ESCs (topic ``esc_status``), source of MAVLink ESC_INFO/ESC_STATUS.

    Attributes:
        esc_count: number of mapped rotors.
        esc_connectiontype: ESC_CONNECTION_TYPE_*.
        esc_online_flags: bit i = ESC i reported within the last 1200 ms.
        esc_armed_flags: bit i = ESC i is commanded ((1 << esc_count) - 1 as PX4's DroneCAN driver).
        esc: CONNECTED_ESC_MAX reports, indexed by esc_index.
        counter: incremented per publication.
    """

    timestamp_us: int
    counter: int = 0
    esc_count: int = 0
    esc_connectiontype: int = ESC_CONNECTION_TYPE_CAN
    esc_online_flags: int = 0
    esc_armed_flags: int = 0
    esc: tuple[EscReport, ...] = ()


@dataclass(slots=True)
class OutputPrearmStatus:
    """Whether the actuator outputs may arm (topic ``output_prearm_status``, emulator-only: PX4's
    output drivers are always ready). Published by the output module on change and at 1 Hz.

    Attributes:
        reasons: why a real output is not ready (empty = ready), PX4-style health texts.
    """

    timestamp_us: int
    reasons: tuple[str, ...] = ()


ACTUATOR_TEST_RELEASE_CONTROL = 0
ACTUATOR_TEST_DO_CONTROL = 1


@dataclass(slots=True)
class ActuatorTest:
    """Test one output function while disarmed (topic ``actuator_test``; from
    MAV_CMD_ACTUATOR_TEST / MAV_CMD_DO_MOTOR_TEST in PX4's commander).

    Attributes:
        action: ACTUATOR_TEST_DO_CONTROL (enter/keep test mode) or ACTUATOR_TEST_RELEASE_CONTROL.
        function: output function (101 = Motor1 ..., 201 = Servo1 ...).
        value: [-1, 1]: 1 maximum, 0 servo centre / minimum motor thrust, −1 maximum negative
            (NaN on a non-reversible motor); NaN = disarmed.
        timeout_ms: leave test mode after this long; 0 = no timeout.
    Messages older than 100 ms when the output module reads them are ignored (as PX4).
    """

    timestamp_us: int
    action: int = ACTUATOR_TEST_RELEASE_CONTROL
    function: int = 0
    value: float = float("nan")
    timeout_ms: int = 0
