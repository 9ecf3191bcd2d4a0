"""MAVLink stream encoders: the latest bus topics -> one message payload (PX4 ``streams/*.hpp``).

:class:`StreamEncoder` builds each stream's payload from ``Bus.latest`` values, packed straight
into wire order with precompiled structs (:mod:`fcu.mavlink.wire`; byte-identical to pymavlink,
tested); it returns None while the stream's data is missing (PX4 skips a stream until its topic
has been published). :data:`SPECS` names the message of each stream; rates per profile are in
:data:`PROFILE_RATES_HZ`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

from pymavlink.dialects.v20 import common as mavlink2

from fcu.bus import Bus, Topic
from fcu.mavlink.modes import AUTO_NAV_STATES, custom_mode_of
from fcu.mavlink.wire import ESC_INFO, ESC_STATUS, PROTOCOL_VERSION, MessageSpec, spec
from fcu.msg import topics
from fcu.msg.status import ArmingState, NavState
from fcu.params import Parameters

M = mavlink2
MAV_AUTOPILOT_PX4 = 12
UNLIMITED = -1.0
"""A rate meaning "every time the data updates"."""

SENSOR_GYRO, SENSOR_ACCEL, SENSOR_MAG, SENSOR_BARO, SENSOR_GPS = 0x1, 0x2, 0x4, 0x8, 0x20
SENSOR_ANGULAR_RATE_CONTROL, SENSOR_ATTITUDE_STABILIZATION, SENSOR_YAW_POSITION = 0x400, 0x800, 0x1000
SENSOR_Z_ALTITUDE_CONTROL, SENSOR_XY_POSITION_CONTROL, SENSOR_MOTOR_OUTPUTS = 0x2000, 0x4000, 0x8000
SENSOR_AHRS, SENSOR_BATTERY, SENSOR_PREARM_CHECK = 0x200000, 0x2000000, 0x10000000

PWM_DISARMED_US, PWM_MIN_US, PWM_MAX_US = 900, 1000, 2000
"""SITL's pwm_out_sim values (its disarmed/min/max "magic" constants 900/1000/2000): used for
SERVO_OUTPUT_RAW when no output driver publishes ``actuator_outputs``."""
INT16_MAX = 32767
_PWM_SPAN_US = PWM_MAX_US - PWM_MIN_US
_PWM_FULL_US = round(PWM_MIN_US + _PWM_SPAN_US * 1.0)
_ZERO16 = (0,) * 16

PROFILE_RATES_HZ: dict[str, dict[str, float]] = {
    "normal": {
        "SYS_STATUS": 1.0, "EXTENDED_SYS_STATE": 1.0, "HOME_POSITION": 0.5, "ATTITUDE": 15.0,
        "ATTITUDE_TARGET": 2.0, "LOCAL_POSITION_NED": 1.0, "GLOBAL_POSITION_INT": 5.0,
        "GPS_RAW_INT": 1.0, "GPS_GLOBAL_ORIGIN": 0.1, "BATTERY_STATUS": 0.5, "VFR_HUD": 4.0,
        "ALTITUDE": 1.0, "POSITION_TARGET_LOCAL_NED": 1.5, "SERVO_OUTPUT_RAW": 1.0,
        "RC_CHANNELS": 5.0, "ESC_INFO": 1.0, "ESC_STATUS": 1.0, "SCALED_PRESSURE": 1.0, "GPS2_RAW": 1.0,
    },
    "onboard": {
        "SYS_STATUS": 5.0, "EXTENDED_SYS_STATE": 5.0, "HOME_POSITION": 0.5, "ATTITUDE": 100.0,
        "ATTITUDE_QUATERNION": 50.0, "ATTITUDE_TARGET": 10.0, "LOCAL_POSITION_NED": 30.0,
        "GLOBAL_POSITION_INT": 50.0, "GPS_RAW_INT": UNLIMITED, "GPS_GLOBAL_ORIGIN": 1.0,
        "BATTERY_STATUS": 0.5, "VFR_HUD": 10.0, "ALTITUDE": 10.0, "POSITION_TARGET_LOCAL_NED": 10.0,
        "SERVO_OUTPUT_RAW": 10.0, "TIMESYNC": 10.0, "SYSTEM_TIME": 1.0, "RC_CHANNELS": 20.0,
        "ODOMETRY": 30.0, "HIGHRES_IMU": 50.0, "SCALED_PRESSURE": 1.0, "GPS2_RAW": UNLIMITED,
        "ESC_INFO": 10.0, "ESC_STATUS": 10.0,
    },
}
"""PX4's default stream rates (``mavlink_main.cpp`` configure_streams_to_default), Hz.
HEARTBEAT (1 Hz fixed) is not listed: it is not a configurable stream. ``"radio"`` is PX4's
NORMAL mode on a telemetry radio: the same streams, with the link's data rate defaulting to
PX4 TELEM1's MAV_0_RATE (1200 B/s) so :mod:`fcu.mavlink.link` scales them down."""

PROFILE_RATES_HZ["radio"] = dict(PROFILE_RATES_HZ["normal"])

PROFILE_DATARATE_BPS: dict[str, int] = {"radio": 1200}
"""Default data rate (B/s) per profile; other profiles: half the baud rate on serial links
(PX4's rate 0 = baud / 20), unlimited on network links."""

SITL_GCS_OVERRIDES_HZ: dict[str, float] = {
    "LOCAL_POSITION_NED": 50.0, "GLOBAL_POSITION_INT": 50.0, "ATTITUDE": 50.0,
    "ATTITUDE_QUATERNION": 50.0, "ATTITUDE_TARGET": 50.0, "POSITION_TARGET_LOCAL_NED": 50.0,
    "SERVO_OUTPUT_RAW": 50.0, "RC_CHANNELS": 20.0,
}
"""PX4 SITL's ``px4-rc.mavlink`` raises these on the GCS link."""


@dataclass(frozen=True, slots=True)
class StreamDef:
    """One stream: MAVLink name and id, the encoder method, and the topic whose updates gate
    sending (None = send at the rate whatever happens)."""

    name: str
    msg_id: int
    encoder: str
    on_update: Topic | None = None
    spec: MessageSpec = field(init=False, repr=False, compare=False)
    """The message this stream is framed as."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "spec", spec(self.name))


STREAMS: dict[str, StreamDef] = {s.name: s for s in (
    StreamDef("SYS_STATUS", M.MAVLINK_MSG_ID_SYS_STATUS, "sys_status"),
    StreamDef("EXTENDED_SYS_STATE", M.MAVLINK_MSG_ID_EXTENDED_SYS_STATE, "extended_sys_state"),
    StreamDef("HOME_POSITION", M.MAVLINK_MSG_ID_HOME_POSITION, "home_position"),
    StreamDef("ATTITUDE", M.MAVLINK_MSG_ID_ATTITUDE, "attitude", topics.vehicle_attitude),
    StreamDef("ATTITUDE_QUATERNION", M.MAVLINK_MSG_ID_ATTITUDE_QUATERNION, "attitude_quaternion",
              topics.vehicle_attitude),
    StreamDef("ATTITUDE_TARGET", M.MAVLINK_MSG_ID_ATTITUDE_TARGET, "attitude_target",
              topics.vehicle_attitude_setpoint),
    StreamDef("LOCAL_POSITION_NED", M.MAVLINK_MSG_ID_LOCAL_POSITION_NED, "local_position_ned",
              topics.vehicle_local_position),
    StreamDef("GLOBAL_POSITION_INT", M.MAVLINK_MSG_ID_GLOBAL_POSITION_INT, "global_position_int",
              topics.vehicle_global_position),
    StreamDef("ODOMETRY", M.MAVLINK_MSG_ID_ODOMETRY, "odometry", topics.vehicle_local_position),
    StreamDef("GPS_RAW_INT", M.MAVLINK_MSG_ID_GPS_RAW_INT, "gps_raw_int", topics.sensor_gps),
    StreamDef("GPS2_RAW", M.MAVLINK_MSG_ID_GPS2_RAW, "gps2_raw", topics.sensor_gps),
    StreamDef("GPS_GLOBAL_ORIGIN", M.MAVLINK_MSG_ID_GPS_GLOBAL_ORIGIN, "gps_global_origin"),
    StreamDef("HIGHRES_IMU", M.MAVLINK_MSG_ID_HIGHRES_IMU, "highres_imu", topics.sensor_accel),
    StreamDef("SCALED_IMU", M.MAVLINK_MSG_ID_SCALED_IMU, "scaled_imu", topics.sensor_accel),
    StreamDef("SCALED_PRESSURE", M.MAVLINK_MSG_ID_SCALED_PRESSURE, "scaled_pressure", topics.sensor_baro),
    StreamDef("BATTERY_STATUS", M.MAVLINK_MSG_ID_BATTERY_STATUS, "battery_status"),
    StreamDef("VFR_HUD", M.MAVLINK_MSG_ID_VFR_HUD, "vfr_hud"),
    StreamDef("ALTITUDE", M.MAVLINK_MSG_ID_ALTITUDE, "altitude"),
    StreamDef("POSITION_TARGET_LOCAL_NED", M.MAVLINK_MSG_ID_POSITION_TARGET_LOCAL_NED,
              "position_target_local_ned", topics.vehicle_local_position_setpoint),
    StreamDef("SERVO_OUTPUT_RAW", M.MAVLINK_MSG_ID_SERVO_OUTPUT_RAW, "servo_output_raw"),
    StreamDef("ACTUATOR_OUTPUT_STATUS", M.MAVLINK_MSG_ID_ACTUATOR_OUTPUT_STATUS, "actuator_output_status"),
    StreamDef("ESC_INFO", ESC_INFO.msg_id, "esc_info", topics.esc_status),
    StreamDef("ESC_STATUS", ESC_STATUS.msg_id, "esc_status", topics.esc_status),
    StreamDef("RC_CHANNELS", M.MAVLINK_MSG_ID_RC_CHANNELS, "rc_channels", topics.rc_channels),
    StreamDef("TIMESYNC", M.MAVLINK_MSG_ID_TIMESYNC, "timesync"),
    StreamDef("SYSTEM_TIME", M.MAVLINK_MSG_ID_SYSTEM_TIME, "system_time"),
)}
"""Every configurable stream, by MAVLink name."""

STREAMS_BY_ID: dict[int, StreamDef] = {s.msg_id: s for s in STREAMS.values()}

NO_DATA_STREAMS: frozenset[str] = frozenset({"GPS2_RAW"})
"""Streams whose encoder always returns None here (no second GNSS receiver): the streamer asks
them again only when their gating topic updates, not on every due time."""

_INT32_MAX = 2**31 - 1


def _cdeg(celsius: float) -> int:
    """°C → int16 centi-°C, truncated (PX4 ``static_cast<int16_t>(t * 100.f)``); NaN → INT16_MAX."""
    v = celsius * 100.0
    if v - v != 0.0:
        return INT16_MAX
    v = int(v)
    return -32768 if v < -32768 else INT16_MAX - 1 if v >= INT16_MAX else v


ONE_G = 9.80665


def _t(value: float, hi: int, bad: int = 0) -> int:
    """Truncate toward zero into 0..hi (C's float → unsigned cast as PX4 does); NaN → ``bad``."""
    if value - value != 0.0:
        return bad
    v = int(value)
    return 0 if v < 0 else hi if v > hi else v


def _t16(value: float) -> int:
    """Truncate toward zero into int16 (PX4's ``(int16_t)`` cast); NaN → 0."""
    if value - value != 0.0:
        return 0
    v = int(value)
    return -32768 if v < -32768 else 32767 if v > 32767 else v


def _temp_cdeg(celsius: float) -> int:
    """°C → int16 cdegC rounded; 0 becomes 1 (MAVLink: 0 = unknown); NaN → 0."""
    if celsius - celsius != 0.0:
        return 0
    v = round(celsius * 100.0)
    v = -32768 if v < -32768 else 32767 if v > 32767 else v
    return 1 if v == 0 else v


def _baro_alt(pressure_pa: float) -> float:
    """ISA altitude (m) of a static pressure, QNH 1013.25 hPa (PX4 ``vehicle_air_data``)."""
    if not pressure_pa > 0.0:
        return 0.0
    return 44330.76923 * (1.0 - (pressure_pa / 101325.0) ** 0.190263)


def _i(value: float, lo: int, hi: int, bad: int = 0) -> int:
    """Round and clamp to an integer field; NaN/inf -> ``bad``."""
    if value - value != 0.0:
        return bad
    v = round(value)
    return lo if v < lo else hi if v > hi else v


_HEARTBEAT = spec("HEARTBEAT")
_SYS_STATUS = spec("SYS_STATUS")
_EXTENDED_SYS_STATE = spec("EXTENDED_SYS_STATE")
_HOME_POSITION = spec("HOME_POSITION")
_ATTITUDE = spec("ATTITUDE")
_ATTITUDE_QUATERNION = spec("ATTITUDE_QUATERNION")
_ATTITUDE_TARGET = spec("ATTITUDE_TARGET")
_LOCAL_POSITION_NED = spec("LOCAL_POSITION_NED")
_ODOMETRY = spec("ODOMETRY")
_NAN = float("nan")
_NAN4, _NAN5, _NAN30 = (_NAN,) * 4, (_NAN,) * 5, (_NAN,) * 30
_GLOBAL_POSITION_INT = spec("GLOBAL_POSITION_INT")
_GPS_RAW_INT = spec("GPS_RAW_INT")
_GPS_GLOBAL_ORIGIN = spec("GPS_GLOBAL_ORIGIN")
_HIGHRES_IMU = spec("HIGHRES_IMU")
_SCALED_IMU = spec("SCALED_IMU")
_SCALED_PRESSURE = spec("SCALED_PRESSURE")
_BATTERY_STATUS = spec("BATTERY_STATUS")
_VFR_HUD = spec("VFR_HUD")
_ALTITUDE = spec("ALTITUDE")
_POSITION_TARGET_LOCAL_NED = spec("POSITION_TARGET_LOCAL_NED")
_SERVO_OUTPUT_RAW = spec("SERVO_OUTPUT_RAW")
_ACTUATOR_OUTPUT_STATUS = spec("ACTUATOR_OUTPUT_STATUS")
_RC_CHANNELS = spec("RC_CHANNELS")
_TIMESYNC = spec("TIMESYNC")
_SYSTEM_TIME = spec("SYSTEM_TIME")
_AUTOPILOT_VERSION = spec("AUTOPILOT_VERSION")
_FLIGHT_INFORMATION = spec("FLIGHT_INFORMATION")
_STORAGE_INFORMATION = spec("STORAGE_INFORMATION")

SPECS: dict[str, MessageSpec] = {
    **{name: s.spec for name, s in STREAMS.items()}, "HEARTBEAT": _HEARTBEAT,
    "AUTOPILOT_VERSION": _AUTOPILOT_VERSION, "PROTOCOL_VERSION": PROTOCOL_VERSION,
    "FLIGHT_INFORMATION": _FLIGHT_INFORMATION, "STORAGE_INFORMATION": _STORAGE_INFORMATION,
}
"""Stream / on-request name -> the message it is framed as."""

_PRESENT = (SENSOR_GYRO | SENSOR_ACCEL | SENSOR_MAG | SENSOR_BARO | SENSOR_GPS | SENSOR_AHRS
            | SENSOR_ANGULAR_RATE_CONTROL | SENSOR_ATTITUDE_STABILIZATION | SENSOR_YAW_POSITION
            | SENSOR_Z_ALTITUDE_CONTROL | SENSOR_XY_POSITION_CONTROL | SENSOR_MOTOR_OUTPUTS
            | SENSOR_BATTERY | SENSOR_PREARM_CHECK)
_HEALTH_ALWAYS = (SENSOR_ANGULAR_RATE_CONTROL | SENSOR_ATTITUDE_STABILIZATION | SENSOR_YAW_POSITION
                  | SENSOR_Z_ALTITUDE_CONTROL | SENSOR_XY_POSITION_CONTROL | SENSOR_MOTOR_OUTPUTS)
_ZERO3 = (0.0, 0.0, 0.0)
_atan2 = math.atan2
_asin = math.asin


class StreamEncoder:
    """Builds stream payloads (wire-order, truncated; see :mod:`fcu.mavlink.wire`) from the bus
    (latest values) and parameters. Every method returns ``bytes`` or None (no data yet);
    :data:`SPECS` gives the message each stream name is framed as.

    Args:
        bus: where the topics are read.
        params: MAV_TYPE is read from here (cached per parameter generation).
    """

    def __init__(self, bus: Bus, params: Parameters, codec: object = None) -> None:
        self.bus = bus
        self.params = params
        self._param_gen = -1
        self.mav_type = 2
        self.extra_capabilities = 0
        """MAV_PROTOCOL_CAPABILITY bits of servers attached to the endpoint (FTP: fcu.mavlink.ftp)."""
        self._methods: dict[str, Callable[[int], bytes | None]] = {
            s.name: getattr(self, s.encoder) for s in STREAMS.values()}
        self._methods["HEARTBEAT"] = self.heartbeat
        self._outputs_sub = bus.subscribe(topics.actuator_outputs)
        # bus channels of the topics read (``.latest``: no per-read lookup)
        self._c_actuator_motors = bus.channel(topics.actuator_motors)
        self._c_battery_status = bus.channel(topics.battery_status)
        self._c_esc_status = bus.channel(topics.esc_status)
        self._c_home_position = bus.channel(topics.home_position)
        self._c_rc_channels = bus.channel(topics.rc_channels)
        self._c_vehicle_angular_velocity = bus.channel(topics.vehicle_angular_velocity)
        self._c_vehicle_attitude = bus.channel(topics.vehicle_attitude)
        self._c_vehicle_attitude_setpoint = bus.channel(topics.vehicle_attitude_setpoint)
        self._c_vehicle_control_mode = bus.channel(topics.vehicle_control_mode)
        self._c_actuator_armed = bus.channel(topics.actuator_armed)
        self._c_vehicle_global_position = bus.channel(topics.vehicle_global_position)
        self._c_vehicle_land_detected = bus.channel(topics.vehicle_land_detected)
        self._c_vehicle_local_position = bus.channel(topics.vehicle_local_position)
        self._c_airspeed_validated = bus.channel(topics.airspeed_validated)
        self._c_vehicle_local_position_setpoint = bus.channel(topics.vehicle_local_position_setpoint)
        self._c_vehicle_rates_setpoint = bus.channel(topics.vehicle_rates_setpoint)
        self._c_vehicle_status = bus.channel(topics.vehicle_status)
        self._outputs_by_group: dict[str, object] = {}
        self._c_sensor_accel = bus.channel(topics.sensor_accel)
        self._c_sensor_gyro = bus.channel(topics.sensor_gyro)
        self._c_sensor_mag = bus.channel(topics.sensor_mag)
        self._c_sensor_baro = bus.channel(topics.sensor_baro)
        self._c_sensor_gps = bus.channel(topics.sensor_gps)
        self._highres_mag_gen = 0
        self._highres_baro_gen = 0

    def _refresh(self) -> None:
        if self.params.generation != self._param_gen:
            self._param_gen = self.params.generation
            self.mav_type = int(self.params["MAV_TYPE"]) if "MAV_TYPE" in self.params else 2

    def encode(self, name: str, now_us: int) -> bytes | None:
        """The payload of stream ``name`` (``"HEARTBEAT"`` too), None if no data / no stream."""
        fn = self._methods.get(name)
        return None if fn is None else fn(now_us)

    def has(self, name: str) -> bool:
        return name in self._methods

    # --- streams -------------------------------------------------------------------------

    def heartbeat(self, now_us: int) -> bytes:
        """type MAV_TYPE, autopilot PX4, base_mode/custom_mode/system_status from the
        commander's vehicle_status and vehicle_control_mode (UNINIT before they exist)."""
        self._refresh()
        st = self._c_vehicle_status.latest
        base_mode = M.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
        if st is None:
            return _HEARTBEAT.pack(0, self.mav_type, MAV_AUTOPILOT_PX4, base_mode, M.MAV_STATE_UNINIT, 3)
        nav = st.nav_state
        armed = st.arming_state == ArmingState.ARMED
        if armed:
            base_mode |= M.MAV_MODE_FLAG_SAFETY_ARMED
        if st.hil_state:
            base_mode |= M.MAV_MODE_FLAG_HIL_ENABLED
        cm = self._c_vehicle_control_mode.latest
        if cm is not None:
            if cm.flag_control_manual_enabled:
                base_mode |= M.MAV_MODE_FLAG_MANUAL_INPUT_ENABLED
            if cm.flag_control_attitude_enabled:
                base_mode |= M.MAV_MODE_FLAG_STABILIZE_ENABLED
        if nav in AUTO_NAV_STATES:
            base_mode |= (M.MAV_MODE_FLAG_AUTO_ENABLED | M.MAV_MODE_FLAG_GUIDED_ENABLED
                          | M.MAV_MODE_FLAG_STABILIZE_ENABLED)
        aa = self._c_actuator_armed.latest
        if nav == NavState.TERMINATION or (aa is not None and (aa.kill or aa.lockdown or aa.termination)):
            status = M.MAV_STATE_FLIGHT_TERMINATION
        elif armed:
            status = M.MAV_STATE_CRITICAL if st.failsafe else M.MAV_STATE_ACTIVE
        else:
            status = M.MAV_STATE_STANDBY
        return _HEARTBEAT.pack(custom_mode_of(nav), self.mav_type, MAV_AUTOPILOT_PX4, base_mode, status, 3)

    def sys_status(self, now_us: int) -> bytes:
        """Sensor bits: gyro/accel/mag/baro/AHRS healthy once an attitude estimate exists, GPS
        healthy while the global position is valid, pre-arm check bit = pre_flight_checks_pass;
        battery from battery_status (unknown: UINT16_MAX / −1 / −1)."""
        health = _HEALTH_ALWAYS
        att = self._c_vehicle_attitude.latest
        if att is not None and att.valid:
            health |= SENSOR_GYRO | SENSOR_ACCEL | SENSOR_MAG | SENSOR_BARO | SENSOR_AHRS
        gpos = self._c_vehicle_global_position.latest
        if gpos is not None and gpos.lat_lon_valid:
            health |= SENSOR_GPS
        st = self._c_vehicle_status.latest
        if st is not None and st.pre_flight_checks_pass:
            health |= SENSOR_PREARM_CHECK
        bat = self._c_battery_status.latest
        if bat is not None and bat.connected:
            health |= SENSOR_BATTERY if bat.warning == 0 else 0
            voltage = _i(bat.voltage_v * 1000.0, 0, 65534, 65535)
            current = _i(bat.current_a * 100.0, -1, 32767, -1)
            remaining = _i(bat.remaining * 100.0, -1, 100, -1)
        else:
            voltage, current, remaining = 65535, -1, -1
        return _SYS_STATUS.pack(_PRESENT, _PRESENT, health, 0, voltage, current, 0, 0, 0, 0, 0, 0,
                                remaining, 0, 0, 0)

    def extended_sys_state(self, now_us: int) -> bytes:
        """landed_state ON_GROUND/IN_AIR from vehicle_land_detected, TAKEOFF/LANDING in the auto
        takeoff/land modes while in the air; UNDEFINED before the land detector publishes."""
        ld = self._c_vehicle_land_detected.latest
        if ld is None:
            landed = M.MAV_LANDED_STATE_UNDEFINED
        elif ld.landed:
            landed = M.MAV_LANDED_STATE_ON_GROUND
        else:
            landed = M.MAV_LANDED_STATE_IN_AIR
            st = self._c_vehicle_status.latest
            if st is not None:
                if st.nav_state == NavState.AUTO_TAKEOFF:
                    landed = M.MAV_LANDED_STATE_TAKEOFF
                elif st.nav_state in (NavState.AUTO_LAND, NavState.DESCEND, NavState.AUTO_PRECLAND):
                    landed = M.MAV_LANDED_STATE_LANDING
        return _EXTENDED_SYS_STATE.pack(M.MAV_VTOL_STATE_UNDEFINED, landed)

    def home_position(self, now_us: int) -> bytes | None:
        """Only once home is set (valid_hpos)."""
        h = self._c_home_position.latest
        if h is None or not h.valid_hpos:
            return None
        half = 0.5 * h.yaw
        big = _INT32_MAX
        return _HOME_POSITION.pack(
            _i(h.lat * 1e7, -big, big), _i(h.lon * 1e7, -big, big), _i(h.alt * 1000.0, -big, big),
            h.x, h.y, h.z, math.cos(half), 0.0, 0.0, math.sin(half), 0.0, 0.0, 0.0, h.timestamp_us)

    def attitude(self, now_us: int) -> bytes | None:
        att = self._c_vehicle_attitude.latest
        if att is None:
            return None
        w, x, y, z = att.q
        roll = _atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
        s = 2.0 * (w * y - z * x)
        pitch = _asin(-1.0 if s < -1.0 else 1.0 if s > 1.0 else s)
        yaw = _atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
        av = self._c_vehicle_angular_velocity.latest
        p, q, r = av.xyz if av is not None else _ZERO3
        return _ATTITUDE.pack((att.timestamp_us // 1000) & 0xFFFFFFFF, roll, pitch, yaw, p, q, r)

    def attitude_quaternion(self, now_us: int) -> bytes | None:
        att = self._c_vehicle_attitude.latest
        if att is None:
            return None
        av = self._c_vehicle_angular_velocity.latest
        p, q, r = av.xyz if av is not None else _ZERO3
        w, x, y, z = att.q
        return _ATTITUDE_QUATERNION.pack((att.timestamp_us // 1000) & 0xFFFFFFFF, w, x, y, z, p, q, r,
                                         0.0, 0.0, 0.0, 0.0)

    def attitude_target(self, now_us: int) -> bytes | None:
        """q_d and thrust (|thrust_body|) of vehicle_attitude_setpoint, body rates of
        vehicle_rates_setpoint; type_mask 0."""
        sp = self._c_vehicle_attitude_setpoint.latest
        if sp is None:
            return None
        rs = self._c_vehicle_rates_setpoint.latest
        rr, pr, yr = (rs.roll, rs.pitch, rs.yaw) if rs is not None else _ZERO3
        tx, ty, tz = sp.thrust_body
        w, x, y, z = sp.q_d
        return _ATTITUDE_TARGET.pack((sp.timestamp_us // 1000) & 0xFFFFFFFF, w, x, y, z, rr, pr, yr,
                                     math.sqrt(tx * tx + ty * ty + tz * tz), 0)

    def local_position_ned(self, now_us: int) -> bytes | None:
        lp = self._c_vehicle_local_position.latest
        if lp is None:
            return None
        return _LOCAL_POSITION_NED.pack((lp.timestamp_us // 1000) & 0xFFFFFFFF,
                                        lp.x, lp.y, lp.z, lp.vx, lp.vy, lp.vz)

    def odometry(self, now_us: int) -> bytes | None:
        """PX4's ODOMETRY from ekf2's vehicle_odometry: pose in LOCAL_NED, velocity in LOCAL_NED
        (ekf2's velocity frame), body rates, diagonal variances (eph², epv²), estimator type
        AUTOPILOT; other covariance entries NaN."""
        lp = self._c_vehicle_local_position.latest
        att = self._c_vehicle_attitude.latest
        if lp is None or att is None:
            return None
        av = self._c_vehicle_angular_velocity.latest
        p, q, r = av.xyz if av is not None else _ZERO3
        w, x, y, z = att.q
        hvar, vvar = lp.eph * lp.eph, lp.epv * lp.epv
        # pose_covariance (upper triangle, 21): x-x, y-y hvar at 0 and 6, z-z vvar at 11; then
        # velocity_covariance (21): all NaN
        return _ODOMETRY.pack(lp.timestamp_sample_us or lp.timestamp_us, lp.x, lp.y, lp.z, w, x, y, z,
                              lp.vx, lp.vy, lp.vz, p, q, r, hvar, *_NAN5, hvar, *_NAN4, vvar, *_NAN30,
                              M.MAV_FRAME_LOCAL_NED, M.MAV_FRAME_LOCAL_NED, 0,
                              M.MAV_ESTIMATOR_TYPE_AUTOPILOT, 0)

    def global_position_int(self, now_us: int) -> bytes | None:
        """relative_alt = alt − home alt (mm) when home altitude is valid, else −local z."""
        gp = self._c_vehicle_global_position.latest
        if gp is None:
            return None
        lp = self._c_vehicle_local_position.latest
        home = self._c_home_position.latest
        if home is not None and home.valid_alt:
            rel = gp.alt - home.alt
        else:
            rel = -lp.z if lp is not None else 0.0
        if lp is not None:
            vx, vy, vz, hdg = lp.vx, lp.vy, lp.vz, lp.heading
        else:
            vx, vy, vz, hdg = 0.0, 0.0, 0.0, math.nan
        hdg_cdeg = 65535 if hdg != hdg else _i(math.degrees(hdg) % 360.0 * 100.0, 0, 35999)
        big = _INT32_MAX
        return _GLOBAL_POSITION_INT.pack(
            (gp.timestamp_us // 1000) & 0xFFFFFFFF, _i(gp.lat * 1e7, -big, big), _i(gp.lon * 1e7, -big, big),
            _i(gp.alt * 1000.0, -big, big), _i(rel * 1000.0, -big, big),
            _i(vx * 100.0, -32767, 32767), _i(vy * 100.0, -32767, 32767), _i(vz * 100.0, -32767, 32767),
            hdg_cdeg)

    def gps_raw_int(self, now_us: int) -> bytes | None:
        """PX4 ``GPS_RAW_INT.hpp``, one message per ``sensor_gps`` sample: lat/lon degE7 and
        alt/alt_ellipsoid mm rounded, eph/epv = hdop/vdop × 100 (PX4 puts the DOPs there; the
        metres go to h_acc/v_acc in mm), vel cm/s, cog cdeg (0..36000), satellites_visible =
        satellites_used, vel_acc mm/s, all truncated as PX4's casts; time_usec = time_utc_usec if
        known, else the sample's timestamp. Nothing without a receiver (as PX4). PX4's NO_GPS
        message once a second after a receiver went silent is not sent."""
        gps = self._c_sensor_gps.latest
        if gps is None:
            return None
        big = _INT32_MAX
        return _GPS_RAW_INT.pack(
            gps.time_utc_usec if gps.time_utc_usec > 0 else gps.timestamp_us,
            _i(gps.latitude_deg * 1e7, -big, big), _i(gps.longitude_deg * 1e7, -big, big),
            _i(gps.altitude_msl_m * 1e3, -big, big), _t(gps.hdop * 100.0, 65535),
            _t(gps.vdop * 100.0, 65535), _t(gps.vel_m_s * 100.0, 65535, 65535),
            _t(math.degrees(gps.cog_rad % (2.0 * math.pi)) * 100.0, 65535),
            int(gps.fix_type) & 0xFF, int(gps.satellites_used) & 0xFF,
            _i(gps.altitude_ellipsoid_m * 1e3, -big, big), _t(gps.eph * 1e3, 2**32 - 1),
            _t(gps.epv * 1e3, 2**32 - 1), _t(gps.s_variance_m_s * 1e3, 2**32 - 1), 0, 0)

    def gps2_raw(self, now_us: int) -> bytes | None:
        """PX4 sends GPS2_RAW from ``sensor_gps`` instance 1 only; this bus carries one receiver
        (instance 0), so, as PX4 with one GPS, nothing is sent."""
        return None

    def highres_imu(self, now_us: int) -> bytes | None:
        """PX4 ``HIGHRES_IMU.hpp``: accel m/s² and gyro rad/s (FRD) of the latest IMU sample,
        mag gauss, abs_pressure **Pa** (PX4 fills the hPa field with Pa), pressure_alt m (ISA),
        temperature °C of the barometer, diff_pressure 0 (no airspeed sensor); fields_updated
        bits 0-5 always, 6-8 when a new mag sample came since the last message, 9/11/12 for a new
        baro sample; time_usec = the IMU sample time. PX4 subtracts ekf2's estimated sensor
        biases; no estimator_sensor_bias is published here, so the values are the raw ones."""
        acc = self._c_sensor_accel.latest
        gyr = self._c_sensor_gyro.latest
        if acc is None or gyr is None:
            return None
        fields = 0b111111
        mch, bch = self._c_sensor_mag, self._c_sensor_baro
        mag, baro = mch.latest, bch.latest
        if mag is not None and mch.generation != self._highres_mag_gen:
            self._highres_mag_gen = mch.generation
            fields |= 0b111000000
        if baro is not None and bch.generation != self._highres_baro_gen:
            self._highres_baro_gen = bch.generation
            fields |= 0b1101000000000
        mx, my, mz = (mag.x, mag.y, mag.z) if mag is not None else _ZERO3
        if baro is not None:
            pressure, alt, temp = baro.pressure, _baro_alt(baro.pressure), baro.temperature
        else:
            pressure, alt, temp = 0.0, 0.0, 0.0
        return _HIGHRES_IMU.pack(acc.timestamp_sample_us or acc.timestamp_us, acc.x, acc.y, acc.z,
                                 gyr.x, gyr.y, gyr.z, mx, my, mz, pressure, 0.0, alt, temp, fields, 0)

    def scaled_imu(self, now_us: int) -> bytes | None:
        """PX4 ``SCALED_IMU.hpp`` (not streamed by default outside PX4's USB config mode; on
        request): accel mG, gyro mrad/s, mag mgauss, each truncated to int16; temperature cdegC
        (0 sent as 1; unknown: 0); time_boot_ms of the IMU sample."""
        acc = self._c_sensor_accel.latest
        gyr = self._c_sensor_gyro.latest
        mag = self._c_sensor_mag.latest
        if acc is None and mag is None:
            return None
        t_ms = 0
        ax = ay = az = gx = gy = gz = 0
        temp = math.nan
        if acc is not None:
            t_ms = (acc.timestamp_us // 1000) & 0xFFFFFFFF
            k = 1000.0 / ONE_G
            ax, ay, az = _t16(acc.x * k), _t16(acc.y * k), _t16(acc.z * k)
            temp = acc.temperature
        if gyr is not None:
            gx, gy, gz = _t16(gyr.x * 1000.0), _t16(gyr.y * 1000.0), _t16(gyr.z * 1000.0)
            if temp != temp:
                temp = gyr.temperature
        mx = my = mz = 0
        if mag is not None:
            if t_ms == 0:
                t_ms = (mag.timestamp_us // 1000) & 0xFFFFFFFF
            mx, my, mz = _t16(mag.x * 1000.0), _t16(mag.y * 1000.0), _t16(mag.z * 1000.0)
            if temp != temp:
                temp = mag.temperature
        return _SCALED_IMU.pack(t_ms, ax, ay, az, gx, gy, gz, mx, my, mz, _temp_cdeg(temp))

    def scaled_pressure(self, now_us: int) -> bytes | None:
        """PX4 ``SCALED_PRESSURE.hpp`` from ``sensor_baro``: press_abs hPa, press_diff 0 hPa (no
        airspeed sensor), temperature cdegC (0 sent as 1), temperature_press_diff 0."""
        baro = self._c_sensor_baro.latest
        if baro is None:
            return None
        return _SCALED_PRESSURE.pack((baro.timestamp_us // 1000) & 0xFFFFFFFF, baro.pressure * 0.01, 0.0,
                                     _temp_cdeg(baro.temperature), 0)

    def gps_global_origin(self, now_us: int) -> bytes | None:
        lp = self._c_vehicle_local_position.latest
        if lp is None or not lp.xy_global:
            return None
        big = _INT32_MAX
        return _GPS_GLOBAL_ORIGIN.pack(_i(lp.ref_lat * 1e7, -big, big), _i(lp.ref_lon * 1e7, -big, big),
                                       _i(lp.ref_alt * 1000.0, -big, big), lp.ref_timestamp_us)

    def battery_status(self, now_us: int) -> bytes | None:
        bat = self._c_battery_status.latest
        if bat is None:
            return None
        cells = max(1, int(bat.cell_count)) if bat.cell_count else 1
        cell_mv = _i(bat.voltage_v * 1000.0 / cells, 0, 65534, 65535)
        n = min(cells, 10)
        voltages = (cell_mv,) * n + (65535,) * (10 - n)
        return _BATTERY_STATUS.pack(
            -1, -1, 32767, *voltages, _i(bat.current_a * 100.0, -1, 32767, -1), 0,
            M.MAV_BATTERY_FUNCTION_ALL, M.MAV_BATTERY_TYPE_LIPO, _i(bat.remaining * 100.0, -1, 100, -1),
            0, 0, 0, 0, 0, 0, 0, 0)

    def vfr_hud(self, now_us: int) -> bytes | None:
        """airspeed: airspeed_validated's CAS as PX4 (NaN while the selector has no source);
        the ground speed where no airspeed selector runs (multicopter)."""
        lp = self._c_vehicle_local_position.latest
        if lp is None:
            return None
        gp = self._c_vehicle_global_position.latest
        speed = math.hypot(lp.vx, lp.vy)
        heading = _i(math.degrees(lp.heading) % 360.0, 0, 359)
        motors = self._c_actuator_motors.latest
        throttle = 0
        if motors is not None:
            vals = [c for c in motors.control if c == c]
            if vals:
                throttle = _i(100.0 * sum(vals) / len(vals), 0, 100)
        alt = gp.alt if gp is not None else -lp.z
        aspd = self._c_airspeed_validated.latest
        airspeed = aspd.calibrated_airspeed_m_s if aspd is not None else speed
        return _VFR_HUD.pack(airspeed, speed, alt, -lp.vz, heading, throttle)

    def altitude(self, now_us: int) -> bytes | None:
        lp = self._c_vehicle_local_position.latest
        if lp is None:
            return None
        gp = self._c_vehicle_global_position.latest
        home = self._c_home_position.latest
        amsl = gp.alt if gp is not None else math.nan
        local = -lp.z
        rel = local - (-home.z) if home is not None and home.valid_lpos else math.nan
        clearance = lp.dist_bottom if lp.dist_bottom_valid else math.nan
        return _ALTITUDE.pack(lp.timestamp_us, local + (lp.ref_alt if lp.z_global else 0.0),
                              amsl, local, rel, math.nan, clearance)

    def position_target_local_ned(self, now_us: int) -> bytes | None:
        """vehicle_local_position_setpoint in LOCAL_NED; the ignore bit of every NaN field set."""
        sp = self._c_vehicle_local_position_setpoint.latest
        if sp is None:
            return None
        ax, ay, az = sp.acceleration
        vals = (sp.x, sp.y, sp.z, sp.vx, sp.vy, sp.vz, ax, ay, az)
        mask = 0
        bit = 1
        for v in vals:
            if v != v:
                mask |= bit
            bit <<= 1
        if sp.yaw != sp.yaw:
            mask |= 1024
        if sp.yawspeed != sp.yawspeed:
            mask |= 2048
        return _POSITION_TARGET_LOCAL_NED.pack((sp.timestamp_us // 1000) & 0xFFFFFFFF, *vals, sp.yaw,
                                               sp.yawspeed, mask, M.MAV_FRAME_LOCAL_NED)

    def _primary_outputs(self):
        """The ``actuator_outputs`` SERVO_OUTPUT_RAW port 0 shows (PX4: instance 0): the PWM_MAIN
        group if a driver drives it, else the first group published; None without outputs."""
        sub = self._outputs_sub
        groups = self._outputs_by_group
        if sub.updated():
            while (o := sub.update()) is not None:
                groups[o.group] = o
        if not groups:
            return None
        return groups.get("PWM_MAIN") or next(iter(groups.values()))

    def servo_output_raw(self, now_us: int) -> bytes | None:
        """Port 0: the raw output values of the primary output group (PWM µs, DroneCAN raw
        command, ...; see :meth:`_primary_outputs`) rounded half up as the drivers put them on the wire
        (PX4 v1.14's output_limit rounds the same way), 0 beyond ``noutputs``. With no output driver
        it reflects the motors as PX4 SITL's pwm_out_sim does: actuator_motors [0, 1] →
        1000..2000 µs, NaN / negative (stopped) → 900 (pwm_out_sim's disarmed value)."""
        outs = self._primary_outputs()
        if outs is not None:
            n = min(16, int(outs.noutputs))
            vals = [_i((v + 0.5) // 1.0, 0, 65535) for v in outs.output[:n]] + [0] * (16 - n)
            return _SERVO_OUTPUT_RAW.pack(outs.timestamp_us & 0xFFFFFFFF, *vals[:8], 0, *vals[8:])
        motors = self._c_actuator_motors.latest
        if motors is None:
            return None
        out = [PWM_DISARMED_US if c != c or c < 0.0 else round(PWM_MIN_US + _PWM_SPAN_US * c) if c < 1.0
               else _PWM_FULL_US for c in motors.control[:16]]
        out += _ZERO16[len(out):]
        out.insert(8, 0)
        return _SERVO_OUTPUT_RAW.pack(motors.timestamp_us & 0xFFFFFFFF, *out)

    def actuator_output_status(self, now_us: int) -> bytes | None:
        """The primary output group's values (as SERVO_OUTPUT_RAW, unrounded); ``active`` =
        ``noutputs`` (PX4 ``ACTUATOR_OUTPUT_STATUS.hpp`` sends the count, not the bitmask the
        MAVLink spec describes); nothing without an output driver."""
        outs = self._primary_outputs()
        if outs is None:
            return None
        n = min(16, int(outs.noutputs))
        vals = tuple(float(v) for v in outs.output[:n]) + (0.0,) * (32 - n)
        return _ACTUATOR_OUTPUT_STATUS.pack(outs.timestamp_us, n, *vals)

    def _esc_batch(self) -> tuple | None:
        st = self._c_esc_status.latest
        if st is None:
            return None
        reports = tuple(st.esc[:4])
        return st, reports + (None,) * (4 - len(reports))

    def esc_info(self, now_us: int) -> bytes | None:
        """ESC_INFO for ESCs 0..3 from esc_status (PX4 ``ESC_INFO.hpp``): counter, count,
        connection type, online bitmask, failure flags, error counts, temperature in cdegC
        (truncated as PX4's cast; NaN → INT16_MAX, the spec's "unknown"). PX4 sends one message
        per batch of 4 ESCs; here only the first batch (ESCs 0..3) is sent."""
        batch = self._esc_batch()
        if batch is None:
            return None
        st, reps = batch
        fails = tuple(r.failures & 0xFFFF if r is not None else 0 for r in reps)
        errors = tuple(r.esc_errorcount & 0xFFFFFFFF if r is not None else 0 for r in reps)
        temps = tuple(_cdeg(r.esc_temperature) if r is not None else INT16_MAX for r in reps)
        return ESC_INFO.pack(st.timestamp_us, *errors, st.counter & 0xFFFF, *fails, *temps, 0,
                             min(255, st.esc_count), st.esc_connectiontype & 0xFF, st.esc_online_flags & 0xFF)

    def esc_status(self, now_us: int) -> bytes | None:
        """ESC_STATUS for ESCs 0..3 from esc_status (PX4 ``ESC_STATUS.hpp``): rpm, voltage,
        current (NaN when the ESC does not report them)."""
        batch = self._esc_batch()
        if batch is None:
            return None
        st, reps = batch
        rpm = tuple(_i(r.esc_rpm, -_INT32_MAX, _INT32_MAX) if r is not None else 0 for r in reps)
        volt = tuple(r.esc_voltage if r is not None else 0.0 for r in reps)
        amp = tuple(r.esc_current if r is not None else 0.0 for r in reps)
        return ESC_STATUS.pack(st.timestamp_us, *rpm, *volt, *amp, 0)

    def rc_channels(self, now_us: int) -> bytes | None:
        """rc_channels' raw µs values (UINT16_MAX beyond channel_count), chancount, rssi
        (UINT8_MAX = unknown); nothing until rc_update has published."""
        rc = self._c_rc_channels.latest
        if rc is None:
            return None
        n = max(0, min(18, int(rc.channel_count)))
        raw = tuple(int(v) & 0xFFFF for v in rc.raw_us[:n]) + (0xFFFF,) * (18 - n)
        rssi = 255 if rc.rssi < 0 else min(int(rc.rssi), 254)
        return _RC_CHANNELS.pack((rc.timestamp_us // 1000) & 0xFFFFFFFF, *raw, n, rssi)

    def timesync(self, now_us: int) -> bytes:
        """A TIMESYNC request (tc1 = 0, ts1 = our time in ns)."""
        return _TIMESYNC.pack(0, now_us * 1000)

    def system_time(self, now_us: int) -> bytes:
        """time_boot_ms from the run's clock; no real-time clock, so time_unix_usec = 0."""
        return _SYSTEM_TIME.pack(0, (now_us // 1000) & 0xFFFFFFFF)

    # --- on request only ------------------------------------------------------------------

    def autopilot_version(self, sysid: int) -> bytes:
        """AUTOPILOT_VERSION as PX4 v1.15.0 (release) with PX4's capability set; FTP only when a
        MAVLink FTP server is attached (``extra_capabilities``, set by :class:`fcu.mavlink.ftp.MavlinkFtp`):
        QGC/MAVSDK would wait on one that is advertised and does not answer."""
        caps = (M.MAV_PROTOCOL_CAPABILITY_MISSION_FLOAT | M.MAV_PROTOCOL_CAPABILITY_PARAM_FLOAT
                | M.MAV_PROTOCOL_CAPABILITY_MISSION_INT | M.MAV_PROTOCOL_CAPABILITY_COMMAND_INT
                | M.MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_BYTEWISE
                | M.MAV_PROTOCOL_CAPABILITY_SET_ATTITUDE_TARGET
                | M.MAV_PROTOCOL_CAPABILITY_SET_POSITION_TARGET_LOCAL_NED
                | M.MAV_PROTOCOL_CAPABILITY_FLIGHT_TERMINATION | M.MAV_PROTOCOL_CAPABILITY_MAVLINK2
                | M.MAV_PROTOCOL_CAPABILITY_MISSION_FENCE | M.MAV_PROTOCOL_CAPABILITY_MISSION_RALLY
                | self.extra_capabilities)
        git = tuple(b"fcuemu00")
        return _AUTOPILOT_VERSION.pack(caps, UID_BASE + sysid - 1, FLIGHT_SW_VERSION, FLIGHT_SW_VERSION,
                                       0, 0, 0, 0, *git, *git, *(0,) * 8, *(0,) * 18)

    def protocol_version(self) -> bytes:
        """PROTOCOL_VERSION (id 300): version 200, min 100, max 200."""
        return PROTOCOL_VERSION.pack(200, 100, 200, bytes(8), bytes(8))

    def flight_information(self, now_us: int) -> bytes:
        st = self._c_vehicle_status.latest
        armed_us = st.armed_time_us if st is not None else 0
        takeoff_us = st.takeoff_time_us if st is not None else 0
        return _FLIGHT_INFORMATION.pack(armed_us, takeoff_us, 0, (now_us // 1000) & 0xFFFFFFFF, 0)

    def storage_information(self, now_us: int) -> bytes:
        """No storage is emulated: one storage, status NOT_SUPPORTED."""
        return _STORAGE_INFORMATION.pack((now_us // 1000) & 0xFFFFFFFF, 0.0, 0.0, 0.0, 0.0, 0.0, 1, 1,
                                         M.STORAGE_STATUS_NOT_SUPPORTED, 0, b"", 0)


FLIGHT_SW_VERSION = (1 << 24) | (15 << 16) | (0 << 8) | 255
"""1.15.0, FIRMWARE_VERSION_TYPE_OFFICIAL (255): PX4's major.minor.patch.type byte layout."""
UID_BASE = 0x0001_0000_0000_0001
"""uid of system 1; PX4 SITL offsets it by sysid − 1."""
