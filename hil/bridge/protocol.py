"""PX4's simulator MAVLink protocol: simulator messages → uORB-style topics, and the reply.

Behaviour follows ``src/modules/simulation/simulator_mavlink/SimulatorMavlink.cpp`` (PX4 main);
the code is this project's own. All published vectors are SI units; body vectors are FRD
(x forward, y right, z down), world vectors are local NED (x north, y east, z down).

**HIL_SENSOR (107)**, one per simulator step. ``fields_updated`` is honoured as PX4 tests it:
a group is taken only when *all* of its bits are set.

=================  =========================  ==========================================
group (bits)       fields (MAVLink units)     topic (units)
=================  =========================  ==========================================
ACCEL 0b111        xacc/yacc/zacc m/s², FRD   ``sensor_accel`` x/y/z m/s² specific force
GYRO 0b111000      xgyro/ygyro/zgyro rad/s    ``sensor_gyro`` x/y/z rad/s about FRD
MAG 0b111000000    xmag/ymag/zmag gauss, FRD  ``sensor_mag`` x/y/z gauss
BARO 0x1A00        abs_pressure hPa,          ``sensor_baro`` pressure Pa (= hPa × 100),
                   pressure_alt m,            temperature °C; pressure_alt is part of the
                   temperature °C             mask but unused (PX4 derives altitude itself)
DIFF_PRESS 1024    diff_pressure hPa          ``differential_pressure`` Pa (= hPa × 100)
=================  =========================  ==========================================

The temperature is remembered from the last BARO update and stamped on every sensor, as PX4
does. Only ``id`` 0 is published (one topic instance per sensor here; PX4 supports 3 IMUs);
others are counted in :attr:`Decoder.ignored_ids`. A group with a non-finite value is dropped
(counted in :attr:`Decoder.rejected`), the rest of the message is used.

**HIL_GPS (113)** → ``sensor_gps``: lat/lon degE7 → deg; alt mm → m (MSL and ellipsoid, as PX4);
eph/epv cm → m (65535 = unknown → NaN); vel, vn/ve/vd cm/s → m/s NED (vel 65535 = unknown →
√(vn²+ve²)); cog cdeg → rad, wrapped to (−π, π] as ``sensor_gps`` documents (PX4 wraps to
[0, 2π)); 65535 = unknown → NaN; fix_type as is; satellites_visible → satellites_used;
time_usec → time_utc_usec (PX4 does the same); s_variance 0.25 m/s as PX4.

**HIL_STATE_QUATERNION (115)** → the ``*_groundtruth`` topics: ``attitude_quaternion`` (w, x, y,
z: body FRD → NED), lat/lon degE7, alt mm, vx/vy/vz cm/s NED. The local frame is NED around the
first position received since start (PX4's ``_global_local_proj_ref``, kept across reconnects),
z = alt0 − alt; ax/ay/az m/s² NED
are the kinematic acceleration R(q)·f_FRD + (0, 0, g) from the latest accelerometer sample (the
message's xacc/yacc/zacc mG are not used: PX4 copies them unscaled into the NED fields).
dist_bottom = −z (the ground is at the first position's altitude).
``vehicle_angular_velocity_groundtruth`` carries the **gyro** (HIL_SENSOR id 0) when the
simulator sends one: PX4 flies on the gyro in every configuration (its ``sensors`` module feeds
``vehicle_angular_velocity``), and the estimator forwards this topic there; HIL_STATE_QUATERNION's
rollspeed/pitchspeed/yawspeed rad/s are used only while no gyro arrives (RotorPy's
``PX4Multirotor`` sends them in FLU, which PX4 never notices because it only logs them).

**DISTANCE_SENSOR (132)** → ``distance_sensor``: distances cm → m, covariance cm² → m²,
signal_quality 0 → −1 else 100·(q−1)/99, orientation as MAV_SENSOR_ORIENTATION.
**HIL_OPTICAL_FLOW (114)** → ``sensor_optical_flow``: integrated_x/y rad, integrated_*gyro rad
(NaN = unavailable), integration_time_us µs, quality, distance m (negative = unknown → NaN).

**HIL_ACTUATOR_CONTROLS (93)**, the reply: ``controls[16]`` are PX4's ``actuator_outputs_sim``
(``PWMSim.cpp``): channel i carries the function of PWM_MAIN_FUNC(i+1); a motor (101..112) its
``actuator_motors`` value through THR_MDL_FAC in [0, 1] ([−1, 1] if reversible, CA_R_REV); a
servo (201..215) its ``actuator_servos`` value in [−1, 1]; NaN (disarmed/stopped), disabled
channels and everything while disarmed → 0. With every PWM_MAIN_FUNCn = 0 the channels are
motors 1..CA_ROTOR_COUNT then servos, as PX4's SITL airframes assign them. ``mode`` =
MAV_MODE_FLAG_CUSTOM_MODE_ENABLED (1) | MAV_MODE_FLAG_SAFETY_ARMED (128) when armed; ``flags``
= HIL_ACTUATOR_CONTROLS_FLAGS_LOCKSTEP (1) in lockstep.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

from pymavlink.dialects.v20 import common as mavlink2

from fcu.geo import MapProjection
from fcu.msg.estimate import (
    VehicleAngularVelocity,
    VehicleAttitude,
    VehicleGlobalPosition,
    VehicleLocalPosition,
)
from fcu.msg.sensors import (
    DifferentialPressure,
    DistanceSensor,
    SensorAccel,
    SensorBaro,
    SensorGps,
    SensorGyro,
    SensorMag,
    SensorOpticalFlow,
)
from fcu.output.mixer import thrust_curve

ACCEL = 0b111
GYRO = 0b111000
MAG = 0b111000000
BARO = 0b1101000000000
DIFF_PRESS = 0b10000000000
"""HIL_SENSOR ``fields_updated`` groups as PX4's SimulatorMavlink tests them."""

MAV_MODE_FLAG_CUSTOM_MODE_ENABLED = 1
MAV_MODE_FLAG_SAFETY_ARMED = 128
HIL_ACTUATOR_CONTROLS_FLAGS_LOCKSTEP = 1
MAV_AUTOPILOT_PX4 = 12
MAV_CMD_SET_MESSAGE_INTERVAL = 511
HIL_STATE_QUATERNION_ID = 115
HIL_STATE_QUATERNION_INTERVAL_US = 5000
"""PX4 asks the simulator for HIL_STATE_QUATERNION every 5 ms (``request_hil_state_quaternion``)."""

NUM_CONTROLS = 16
FUNC_MOTOR1, FUNC_MOTOR_MAX = 101, 112
FUNC_SERVO1, FUNC_SERVO_MAX = 201, 215
UNKNOWN_U16 = 65535
G = 9.80665

DEVICE_ID_IMU = 1310988
"""PX4's simulated IMU device id (DRV_IMU_DEVTYPE_SIM, bus 1, address 1)."""
DEVICE_ID_MAG = 197388
DEVICE_ID_BARO = 6620172
DEVICE_ID_DIFF_PRESS = 1377548
DEVICE_ID_GPS = 11993091

Pairs = list[tuple[str, object]]
"""(topic name, message) pairs, in publication order."""

_NAN = float("nan")
_ZERO16: tuple[float, ...] = (0.0,) * NUM_CONTROLS


def _finite(*values: float) -> bool:
    for v in values:
        if v - v != 0.0:
            return False
    return True


@dataclass(slots=True)
class Decoder:
    """Turns simulator messages into topic messages; keeps PX4's per-connection state.

    Every ``*_messages`` method takes the pymavlink message, the tick time ``now_us`` (the
    ``timestamp_us`` of what it returns) and the sample time ``sample_us`` (the simulator's
    time on the emulator's clock), and returns ``(topic_name, message)`` pairs.

    Attributes:
        temperature: °C from the last BARO update (NaN before).
        rejected: per group name, messages dropped for a non-finite field.
        ignored_ids: messages of a sensor id other than 0.
        last_accel_frd / last_gyro_frd: the latest id-0 samples (None before).
    """

    temperature: float = _NAN
    rejected: dict[str, int] = field(default_factory=dict)
    ignored_ids: int = 0
    last_accel_frd: tuple[float, float, float] | None = None
    last_gyro_frd: tuple[float, float, float] | None = None
    _ref: MapProjection | None = None
    _ref_alt: float = 0.0
    _ref_timestamp_us: int = 0
    _last_gyro_us: int | None = None
    _last_gyro: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def _reject(self, what: str) -> None:
        self.rejected[what] = self.rejected.get(what, 0) + 1

    def reset(self) -> None:
        """Forget the last connection's samples. The local frame's reference stays, as PX4
        initialises its ``_global_local_proj_ref`` once per boot."""
        self.last_accel_frd = self.last_gyro_frd = None
        self._last_gyro_us = None

    # -- HIL_SENSOR -----------------------------------------------------------------------
    def sensor_messages(self, m: mavlink2.MAVLink_hil_sensor_message, now_us: int, sample_us: int) -> Pairs:
        """HIL_SENSOR → sensor_accel/gyro/mag/baro, differential_pressure, and the gyro on
        vehicle_angular_velocity_groundtruth (see the module doc)."""
        if m.id != 0:
            self.ignored_ids += 1
            return []
        bits = m.fields_updated
        out: Pairs = []
        if bits & BARO == BARO and _finite(m.temperature):
            self.temperature = float(m.temperature)
        temp = self.temperature
        if bits & ACCEL == ACCEL:
            if _finite(m.xacc, m.yacc, m.zacc):
                self.last_accel_frd = (float(m.xacc), float(m.yacc), float(m.zacc))
                out.append(("sensor_accel", SensorAccel(now_us, sample_us, DEVICE_ID_IMU,
                                                        *self.last_accel_frd, temp)))
            else:
                self._reject("accel")
        if bits & GYRO == GYRO:
            if _finite(m.xgyro, m.ygyro, m.zgyro):
                w = (float(m.xgyro), float(m.ygyro), float(m.zgyro))
                self.last_gyro_frd = w
                out.append(("sensor_gyro", SensorGyro(now_us, sample_us, DEVICE_ID_IMU, *w, temp)))
                dw = self._derivative(w, sample_us)
                out.append(("vehicle_angular_velocity_groundtruth",
                            VehicleAngularVelocity(now_us, sample_us, w, dw, True)))
            else:
                self._reject("gyro")
        if bits & MAG == MAG:
            if _finite(m.xmag, m.ymag, m.zmag):
                out.append(("sensor_mag", SensorMag(now_us, sample_us, DEVICE_ID_MAG, float(m.xmag),
                                                    float(m.ymag), float(m.zmag), temp)))
            else:
                self._reject("mag")
        if bits & BARO == BARO:
            if _finite(m.abs_pressure) and m.abs_pressure > 0.0:
                out.append(("sensor_baro", SensorBaro(now_us, sample_us, DEVICE_ID_BARO,
                                                      float(m.abs_pressure) * 100.0,
                                                      temp if temp == temp else 15.0)))
            else:
                self._reject("baro")
        if bits & DIFF_PRESS == DIFF_PRESS:
            if _finite(m.diff_pressure):
                out.append(("differential_pressure", DifferentialPressure(
                    now_us, sample_us, DEVICE_ID_DIFF_PRESS, float(m.diff_pressure) * 100.0, temp)))
            else:
                self._reject("diff_pressure")
        return out

    def _derivative(self, w: tuple[float, float, float], t_us: int) -> tuple[float, float, float]:
        last_t, last = self._last_gyro_us, self._last_gyro
        self._last_gyro_us, self._last_gyro = t_us, w
        if last_t is None or t_us <= last_t:
            return (0.0, 0.0, 0.0)
        inv = 1e6 / (t_us - last_t)
        return ((w[0] - last[0]) * inv, (w[1] - last[1]) * inv, (w[2] - last[2]) * inv)

    # -- HIL_GPS --------------------------------------------------------------------------
    def gps_messages(self, m: mavlink2.MAVLink_hil_gps_message, now_us: int, sample_us: int) -> Pairs:
        """HIL_GPS (id 0) → sensor_gps."""
        if m.id != 0:
            self.ignored_ids += 1
            return []
        vn, ve, vd = m.vn / 100.0, m.ve / 100.0, m.vd / 100.0
        vel = math.hypot(vn, ve) if m.vel == UNKNOWN_U16 else m.vel / 100.0
        cog = _NAN if m.cog == UNKNOWN_U16 else math.remainder(math.radians(m.cog / 100.0), 2.0 * math.pi)
        alt = m.alt / 1000.0
        gps = SensorGps(
            now_us, sample_us, DEVICE_ID_GPS, m.lat / 1e7, m.lon / 1e7, alt, alt, int(m.fix_type),
            _NAN if m.eph == UNKNOWN_U16 else m.eph / 100.0,
            _NAN if m.epv == UNKNOWN_U16 else m.epv / 100.0,
            _NAN, _NAN, vel, vn, ve, vd, cog, True, 0.25, int(m.satellites_visible), int(m.time_usec))
        return [("sensor_gps", gps)]

    # -- HIL_STATE_QUATERNION -------------------------------------------------------------
    def groundtruth_messages(self, m: mavlink2.MAVLink_hil_state_quaternion_message,
                             now_us: int, sample_us: int) -> Pairs:
        """HIL_STATE_QUATERNION → vehicle_attitude/local_position/global_position_groundtruth
        (and vehicle_angular_velocity_groundtruth while no gyro has arrived)."""
        w, x, y, z = (float(v) for v in m.attitude_quaternion)
        n = math.sqrt(w * w + x * x + y * y + z * z) if _finite(w, x, y, z) else 0.0
        if not 0.5 < n < 1.5:
            self._reject("hil_state_quaternion")
            return []
        q = (w / n, x / n, y / n, z / n)
        lat, lon, alt = m.lat / 1e7, m.lon / 1e7, m.alt / 1000.0
        if self._ref is None:
            self._ref = MapProjection(lat, lon)
            self._ref_alt = alt
            self._ref_timestamp_us = now_us or 1
        px, py = self._ref.project(lat, lon)
        pz = self._ref_alt - alt
        vx, vy, vz = m.vx / 100.0, m.vy / 100.0, m.vz / 100.0
        ax, ay, az = _kinematic_accel_ned(q, self.last_accel_frd)
        heading = math.atan2(2.0 * (q[0] * q[3] + q[1] * q[2]), 1.0 - 2.0 * (q[2] * q[2] + q[3] * q[3]))
        out: Pairs = []
        if self.last_gyro_frd is None:
            rates = (float(m.rollspeed), float(m.pitchspeed), float(m.yawspeed))
            if _finite(*rates):
                out.append(("vehicle_angular_velocity_groundtruth",
                            VehicleAngularVelocity(now_us, sample_us, rates, (0.0, 0.0, 0.0), True)))
        out.append(("vehicle_attitude_groundtruth", VehicleAttitude(now_us, sample_us, q, True)))
        out.append(("vehicle_local_position_groundtruth", VehicleLocalPosition(
            now_us, sample_us, True, True, True, True, px, py, pz, vx, vy, vz, ax, ay, az,
            heading, True, True, True, self._ref_timestamp_us, self._ref.ref_lat_deg,
            self._ref.ref_lon_deg, self._ref_alt, -pz, True, 0.0, 0.0)))
        out.append(("vehicle_global_position_groundtruth", VehicleGlobalPosition(
            now_us, sample_us, lat, lon, alt, alt, 0.0, 0.0, True, True)))
        return out

    @property
    def reference(self) -> tuple[float, float, float] | None:
        """(lat deg, lon deg, alt m) of the local origin, once HIL_STATE_QUATERNION came."""
        if self._ref is None:
            return None
        return (self._ref.ref_lat_deg, self._ref.ref_lon_deg, self._ref_alt)

    # -- DISTANCE_SENSOR, HIL_OPTICAL_FLOW -------------------------------------------------
    def distance_messages(self, m: mavlink2.MAVLink_distance_sensor_message, now_us: int,
                          sample_us: int) -> Pairs:
        q = int(m.signal_quality) if hasattr(m, "signal_quality") else 0
        quality = -1 if q == 0 else 100 * (q - 1) // 99
        return [("distance_sensor", DistanceSensor(
            now_us, int(m.id), m.min_distance / 100.0, m.max_distance / 100.0,
            m.current_distance / 100.0, m.covariance * 1e-4, quality, int(m.orientation)))]

    def optical_flow_messages(self, m: mavlink2.MAVLink_hil_optical_flow_message,
                              now_us: int, sample_us: int) -> Pairs:
        gyro = (float(m.integrated_xgyro), float(m.integrated_ygyro), float(m.integrated_zgyro))
        if not _finite(*gyro):
            gyro = (_NAN, _NAN, _NAN)
        flow = (float(m.integrated_x), float(m.integrated_y))
        if not _finite(*flow):
            self._reject("optical_flow")
            return []
        dist = float(m.distance)
        return [("sensor_optical_flow", SensorOpticalFlow(
            now_us, sample_us, 0, flow, gyro, int(m.integration_time_us), int(m.quality),
            dist if _finite(dist) and dist >= 0.0 else _NAN))]


def _kinematic_accel_ned(q: tuple[float, float, float, float],
                         f_frd: tuple[float, float, float] | None) -> tuple[float, float, float]:
    """R(q)·f + (0, 0, g): NED acceleration from specific force in FRD (0 if no sample)."""
    if f_frd is None:
        return (0.0, 0.0, 0.0)
    w, x, y, z = q
    fx, fy, fz = f_frd
    ax = (1 - 2 * (y * y + z * z)) * fx + 2 * (x * y - w * z) * fy + 2 * (x * z + w * y) * fz
    ay = 2 * (x * y + w * z) * fx + (1 - 2 * (x * x + z * z)) * fy + 2 * (y * z - w * x) * fz
    az = 2 * (x * z - w * y) * fx + 2 * (y * z + w * x) * fy + (1 - 2 * (x * x + y * y)) * fz
    return (ax, ay, az + G)


def channel_functions(pwm_main_funcs: Sequence[int], rotor_count: int,
                      servo_count: int = 0) -> tuple[int, ...]:
    """The output function of each of the 16 channels: PWM_MAIN_FUNC1..n as set, or, when every
    one is 0, motors 1..rotor_count then servos 1..servo_count (PX4 SITL airframes' layout)."""
    funcs = [int(f) for f in pwm_main_funcs][:NUM_CONTROLS]
    if not any(funcs):
        funcs = [FUNC_MOTOR1 + i for i in range(min(rotor_count, 12))]
        funcs += [FUNC_SERVO1 + i for i in range(min(servo_count, NUM_CONTROLS - len(funcs)))]
    return tuple(funcs + [0] * (NUM_CONTROLS - len(funcs)))


def controls_from_outputs(functions: Sequence[int], motors: Sequence[float] | None,
                          reversible_flags: int, servos: Sequence[float] | None, armed: bool,
                          thr_mdl_fac: float = 0.0) -> tuple[float, ...]:
    """HIL_ACTUATOR_CONTROLS ``controls[16]`` as PX4's actuator_outputs_sim (see module doc)."""
    if not armed:
        return _ZERO16
    out: list[float] = []
    for f in functions:
        v = 0.0
        if FUNC_MOTOR1 <= f <= FUNC_MOTOR_MAX and motors is not None:
            k = f - FUNC_MOTOR1
            if k < len(motors):
                c = thrust_curve(motors[k], thr_mdl_fac)
                if c == c:
                    rev = reversible_flags & (1 << k)
                    lo = -1.0 if rev else 0.0
                    v = lo if c < lo else 1.0 if c > 1.0 else c
        elif FUNC_SERVO1 <= f <= FUNC_SERVO_MAX and servos is not None:
            k = f - FUNC_SERVO1
            if k < len(servos):
                s = servos[k]
                if s == s:
                    v = -1.0 if s < -1.0 else 1.0 if s > 1.0 else s
        out.append(float(v))
    return tuple(out)


def mode_flags(armed: bool) -> int:
    """HIL_ACTUATOR_CONTROLS ``mode``: CUSTOM_MODE_ENABLED, plus SAFETY_ARMED when armed."""
    return MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | (MAV_MODE_FLAG_SAFETY_ARMED if armed else 0)
