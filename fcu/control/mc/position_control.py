"""Multicopter position/velocity/acceleration controller (PX4 ``mc_pos_control``).

:class:`PositionControl` is PX4's ``PositionControl`` (P position → PID velocity → acceleration →
thrust vector); :class:`MulticopterPositionControl` is the module around it (setpoint handling,
smooth takeoff, failsafe setpoint). All vectors are local NED, m, m/s, m/s².
"""

from __future__ import annotations

import math

from fcu.bus import Bus
from fcu.control.mc.control_math import (
    ONE_G,
    VelocityDerivative,
    bodyz_to_attitude,
    constrain_xy,
    limit_tilt,
)
from fcu.control.mc.takeoff import TakeoffHandling, TakeoffState
from fcu.msg._types import NAN, NAN3, Quat, Vec3
from fcu.msg.estimate import VehicleLocalPosition
from fcu.msg.offboard import TrajectorySetpoint, VehicleAttitudeSetpoint, VehicleLocalPositionSetpoint
from fcu.msg.status import VehicleControlMode, VehicleLandDetected
from fcu.msg.topics import (
    hover_thrust_estimate,
    trajectory_setpoint,
    vehicle_attitude_setpoint,
    vehicle_control_mode,
    vehicle_land_detected,
    vehicle_local_position,
    vehicle_local_position_setpoint,
)
from fcu.params import Parameters

_isfinite = math.isfinite
_RAMPUP = TakeoffState.RAMPUP
_FLIGHT = TakeoffState.FLIGHT


def _add_if_not_nan(sp: float, add: float) -> float:
    """PX4 ``addIfNotNan``: NaN setpoint takes the addition; a NaN addition changes nothing."""
    if _isfinite(sp):
        return sp + add if _isfinite(add) else sp
    return add


class PositionControl:
    """Cascaded P-position / PID-velocity controller producing a thrust vector.

    Per axis, a NaN setpoint means "not controlled at this level": a position setpoint adds a
    P term to the velocity setpoint (the given velocity is feed-forward), a velocity setpoint adds
    a PID term to the acceleration setpoint (the given acceleration is feed-forward), an
    acceleration alone is used as is. x and y must come in pairs. Thrust: the tilt follows the
    horizontal acceleration (and, with ``decouple`` off, the vertical one too), limited to
    ``tilt_limit``; the vertical thrust is ``a_z·T_h/g − T_h`` projected on the tilted body z,
    at least ``thr_min``. Vertical thrust has priority over horizontal, keeping ``thr_xy_margin``.
    Anti-windup: the z integrator stops while thrust is saturated in the error's direction and
    is limited to ±g; xy uses tracking anti-windup (gain 2/P) on the acceleration that the
    saturated thrust can produce.

    Units: gains as PX4 (m/s per m, m/s² per m/s, ...); thrust normalised, NED (up = −z).
    """

    def __init__(self) -> None:
        self.gain_pos_p: Vec3 = (0.95, 0.95, 1.0)
        self.gain_vel_p: Vec3 = (1.8, 1.8, 4.0)
        self.gain_vel_i: Vec3 = (0.4, 0.4, 2.0)
        self.gain_vel_d: Vec3 = (0.2, 0.2, 0.0)
        self.lim_vel_horizontal = 12.0
        self.lim_vel_up = 3.0
        self.lim_vel_down = 1.5
        self.lim_thr_min = 0.12
        self.lim_thr_max = 1.0
        self.lim_thr_xy_margin = 0.3
        self.lim_tilt = math.radians(45.0)
        self.hover_thrust = 0.5
        self.decouple = True
        self.vel_int = [0.0, 0.0, 0.0]
        self.pos: Vec3 = NAN3
        self.vel: Vec3 = NAN3
        self.vel_dot: Vec3 = NAN3
        self.yaw = 0.0
        self.pos_sp: list[float] = list(NAN3)
        self.vel_sp: list[float] = list(NAN3)
        self.acc_sp: list[float] = list(NAN3)
        self.thr_sp: list[float] = list(NAN3)
        self.yaw_sp = NAN
        self.yawspeed_sp = NAN

    # --- configuration -------------------------------------------------------------------------
    def set_position_gains(self, p: Vec3) -> None:
        self.gain_pos_p = p

    def set_velocity_gains(self, p: Vec3, i: Vec3, d: Vec3) -> None:
        self.gain_vel_p, self.gain_vel_i, self.gain_vel_d = p, i, d

    def set_velocity_limits(self, horizontal: float, up: float, down: float) -> None:
        self.lim_vel_horizontal, self.lim_vel_up, self.lim_vel_down = horizontal, up, down

    def set_thrust_limits(self, thr_min: float, thr_max: float) -> None:
        self.lim_thr_min = max(thr_min, 10e-4)
        self.lim_thr_max = thr_max

    def set_horizontal_thrust_margin(self, margin: float) -> None:
        self.lim_thr_xy_margin = margin

    def set_tilt_limit(self, tilt_rad: float) -> None:
        self.lim_tilt = tilt_rad

    def set_hover_thrust(self, hover_thrust: float) -> None:
        self.hover_thrust = min(max(hover_thrust, 0.05), 0.9)

    def update_hover_thrust(self, hover_thrust_new: float) -> None:
        """PX4 ``updateHoverThrust``: take a new hover thrust and move the z integrator so the
        thrust of the current acceleration setpoint stays the same."""
        previous = self.hover_thrust
        self.set_hover_thrust(hover_thrust_new)
        a = self.acc_sp[2]
        if _isfinite(a):
            self.vel_int[2] += (a - ONE_G) * previous / self.hover_thrust + ONE_G - a

    def reset_integral(self) -> None:
        self.vel_int = [0.0, 0.0, 0.0]

    # --- inputs --------------------------------------------------------------------------------
    def set_state(self, position: Vec3, velocity: Vec3, acceleration: Vec3, yaw: float) -> None:
        """Estimate: position m, velocity m/s, velocity derivative m/s² (NaN = invalid), yaw rad."""
        self.pos, self.vel, self.vel_dot, self.yaw = position, velocity, acceleration, yaw

    def set_input_setpoint(self, position: Vec3, velocity: Vec3, acceleration: Vec3, yaw: float,
                           yawspeed: float) -> None:
        self.pos_sp = list(position)
        self.vel_sp = list(velocity)
        self.acc_sp = list(acceleration)
        self.yaw_sp = yaw
        self.yawspeed_sp = yawspeed

    # --- control -------------------------------------------------------------------------------
    def update(self, dt_s: float) -> bool:
        """Run one step. False if the setpoint is not executable (then the outputs are invalid)."""
        ps, vs, acs = self.pos_sp, self.vel_sp, self.acc_sp
        valid = (_isfinite(ps[0]) == _isfinite(ps[1]) and _isfinite(vs[0]) == _isfinite(vs[1])
                 and _isfinite(acs[0]) == _isfinite(acs[1]))
        self._position_control()
        self._velocity_control(dt_s)
        if not _isfinite(self.yawspeed_sp):
            self.yawspeed_sp = 0.0
        if not _isfinite(self.yaw_sp):
            self.yaw_sp = self.yaw
        return valid and self._update_successful()

    def _position_control(self) -> None:
        ps, vs, pos, kp = self.pos_sp, self.vel_sp, self.pos, self.gain_pos_p
        f = _isfinite
        vp0 = (ps[0] - pos[0]) * kp[0]
        vp1 = (ps[1] - pos[1]) * kp[1]
        vp2 = (ps[2] - pos[2]) * kp[2]
        v0, v1, v2 = vs
        # PX4 addIfNotNan, then a NaN position term counts as 0 below
        if f(vp0):
            v0 = v0 + vp0 if f(v0) else vp0
        else:
            v0 = v0 if f(v0) else vp0
            vp0 = 0.0
        if f(vp1):
            v1 = v1 + vp1 if f(v1) else vp1
        else:
            v1 = v1 if f(v1) else vp1
            vp1 = 0.0
        if f(vp2):
            v2 = v2 + vp2 if f(v2) else vp2
        else:
            v2 = v2 if f(v2) else vp2
        vs[0], vs[1] = constrain_xy((vp0, vp1), (v0 - vp0, v1 - vp1), self.lim_vel_horizontal)
        lo, hi = -self.lim_vel_up, self.lim_vel_down
        vs[2] = lo if v2 < lo else (hi if v2 > hi else v2)

    def _velocity_control(self, dt: float) -> None:
        vs, vel, vel_dot, acs = self.vel_sp, self.vel, self.vel_dot, self.acc_sp
        kp, ki, kd, vi = self.gain_vel_p, self.gain_vel_i, self.gain_vel_d, self.vel_int
        f = _isfinite
        e0 = vs[0] - vel[0]
        e1 = vs[1] - vel[1]
        e2 = vs[2] - vel[2]
        a0 = e0 * kp[0] + vi[0] - vel_dot[0] * kd[0]
        a1 = e1 * kp[1] + vi[1] - vel_dot[1] * kd[1]
        a2 = e2 * kp[2] + vi[2] - vel_dot[2] * kd[2]
        s0, s1, s2 = acs
        if f(s0):
            a0 = s0 + a0 if f(a0) else s0
        if f(s1):
            a1 = s1 + a1 if f(a1) else s1
        if f(s2):
            a2 = s2 + a2 if f(a2) else s2
        acs[0] = a0
        acs[1] = a1
        acs[2] = a2

        self._acceleration_control()
        thr = self.thr_sp
        t0, t1, t2 = thr
        thr_min, thr_max = self.lim_thr_min, self.lim_thr_max
        if (t2 >= -thr_min and e2 >= 0.0) or (t2 <= -thr_max and e2 <= 0.0):
            e2 = 0.0

        thr_xy_norm = math.hypot(t0, t1)
        thr_max_sq = thr_max * thr_max
        margin = self.lim_thr_xy_margin
        alloc_xy = margin if margin < thr_xy_norm else thr_xy_norm
        m = thr_max_sq - alloc_xy * alloc_xy
        m = -math.sqrt(0.0 if 0.0 > m else m)
        if m > t2:
            t2 = m
        thr_max_xy_sq = thr_max_sq - t2 * t2
        thr_max_xy = math.sqrt(thr_max_xy_sq) if thr_max_xy_sq > 0.0 else 0.0
        if thr_xy_norm > thr_max_xy:
            t0 = t0 / thr_xy_norm * thr_max_xy
            t1 = t1 / thr_xy_norm * thr_max_xy
        thr[0] = t0
        thr[1] = t1
        thr[2] = t2

        k = ONE_G / self.hover_thrust
        ax_prod, ay_prod = t0 * k, t1 * k
        if a0 * a0 + a1 * a1 > ax_prod * ax_prod + ay_prod * ay_prod:
            arw = 2.0 / kp[0]
            e0 -= arw * (a0 - ax_prod)
            e1 -= arw * (a1 - ay_prod)

        if f(e0):
            vi[0] += e0 * ki[0] * dt
        if f(e1):
            vi[1] += e1 * ki[1] * dt
        if f(e2):
            vi[2] += e2 * ki[2] * dt
        v = vi[2]
        if -ONE_G > v:
            v = -ONE_G
        vi[2] = ONE_G if ONE_G < v else v

    def _acceleration_control(self) -> None:
        acs = self.acc_sp
        z_specific_force = -ONE_G
        if not self.decouple:
            z_specific_force += acs[2]
        bx, by, bz = -acs[0], -acs[1], -z_specific_force
        n = math.sqrt(bx * bx + by * by + bz * bz)
        if n > 0.0 and _isfinite(n):
            body_z = limit_tilt((bx / n, by / n, bz / n), (0.0, 0.0, 1.0), self.lim_tilt)
        else:
            body_z = (NAN, NAN, NAN)
        h = self.hover_thrust
        thrust_ned_z = acs[2] * (h / ONE_G) - h
        collective = thrust_ned_z / body_z[2]
        if collective > -self.lim_thr_min:
            collective = -self.lim_thr_min
        self.thr_sp = [body_z[0] * collective, body_z[1] * collective, body_z[2] * collective]

    def _update_successful(self) -> bool:
        ps, vs, pos, vel, vd = self.pos_sp, self.vel_sp, self.pos, self.vel, self.vel_dot
        f = _isfinite
        if ((f(ps[0]) and not f(pos[0])) or (f(ps[1]) and not f(pos[1])) or (f(ps[2]) and not f(pos[2]))
                or (f(vs[0]) and not (f(vel[0]) and f(vd[0]))) or (f(vs[1]) and not (f(vel[1]) and f(vd[1])))
                or (f(vs[2]) and not (f(vel[2]) and f(vd[2])))):
            return False
        a, t = self.acc_sp, self.thr_sp
        return f(a[0]) and f(a[1]) and f(a[2]) and f(t[0]) and f(t[1]) and f(t[2])

    # --- outputs -------------------------------------------------------------------------------
    def attitude_setpoint(self) -> tuple[Quat, Vec3, float]:
        """(q_d FRD→NED, thrust_body FRD = (0, 0, −|T|), yaw_sp_move_rate rad/s)."""
        t = self.thr_sp
        q = bodyz_to_attitude((-t[0], -t[1], -t[2]), self.yaw_sp)
        return q, (0.0, 0.0, -math.sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2])), self.yawspeed_sp

    def local_position_setpoint(self, timestamp_us: int) -> VehicleLocalPositionSetpoint:
        ps, vs = self.pos_sp, self.vel_sp
        return VehicleLocalPositionSetpoint(timestamp_us, ps[0], ps[1], ps[2], vs[0], vs[1], vs[2],
                                            tuple(self.acc_sp), tuple(self.thr_sp), self.yaw_sp,
                                            self.yawspeed_sp)


class _Setpoint:
    """The module's working copy of a trajectory setpoint (PX4 keeps one and edits it)."""

    __slots__ = ("timestamp_us", "position", "velocity", "acceleration", "yaw", "yawspeed")

    def __init__(self, timestamp_us: int = 0, position: Vec3 = NAN3, velocity: Vec3 = NAN3,
                 acceleration: Vec3 = NAN3, yaw: float = NAN, yawspeed: float = NAN) -> None:
        self.timestamp_us = timestamp_us
        self.position = position
        self.velocity = velocity
        self.acceleration = acceleration
        self.yaw = yaw
        self.yawspeed = yawspeed

    @classmethod
    def from_msg(cls, m: TrajectorySetpoint) -> _Setpoint:
        return cls(m.timestamp_us, m.position_ned, m.velocity_ned, m.acceleration_ned, m.yaw, m.yawspeed)


class MulticopterPositionControl:
    """Module ``mc_pos_control``: trajectory_setpoint + vehicle_local_position →
    vehicle_attitude_setpoint + vehicle_local_position_setpoint.

    Runs on each new ``vehicle_local_position`` (dt from ``timestamp_sample``, clamped 2–40 ms)
    while ``vehicle_control_mode.flag_multicopter_position_control_enabled``. PX4 behaviour:

    * The last trajectory_setpoint is kept and tracked until a new one arrives; a setpoint does
      not expire here (offboard loss is the commander's job, COM_OF_LOSS_T). A setpoint older than
      the moment position control was enabled is replaced by the failsafe setpoint.
    * If the setpoint is not executable (all NaN, x/y not paired, estimate missing for a
      controlled state) the failsafe setpoint runs instead: zero velocity where the velocity
      estimate is valid ("stop and wait"), else descend at MPC_LAND_SPEED with zero horizontal
      acceleration, or 0.3 m/s² downward acceleration without vertical velocity.
    * Yaw NaN → the current heading (no yaw correction); yawspeed NaN → 0. With
      ``latch_nan_yaw`` the heading at the moment yaw became NaN is held instead (not PX4).
    * Smooth takeoff: until COM_SPOOLUP_TIME after arming, and while landed until a climb is
      wanted (offboard: a setpoint < 1 s old that is above the vehicle, or climbs, or accelerates
      up; other modes: 0.2 m above / 0.3 m/s / 0.3 m/s² up), thrust is held minimal (setpoint
      replaced by 100 m/s² down, integrators reset). Then the climb-speed limit ramps over
      MPC_TKO_RAMP_T from −g/MPC_Z_VEL_P_ACC; the tilt limit is MPC_TILTMAX_LND until flying
      (slewed at 0.2 rad/s); thrust may go to 0 until flying, MPC_THR_MIN after. Flying with
      ground contact also holds minimal thrust (landing).

    Climb-speed limit: MPC_Z_VEL_MAX_UP (PX4's offboard value); outside offboard the takeoff
    ramp ends at MPC_TKO_SPEED (standing in for the flight task's vehicle_constraints).
    Runs while disarmed too (as PX4), publishing the minimal-thrust setpoint.

    Hover thrust: MPC_THR_HOVER at start and whenever not flying; with MPC_USE_HTE each valid
    ``hover_thrust_estimate`` replaces it (integrator compensated, PX4 ``updateHoverThrust``).

    Not emulated: EKF reset deltas, vehicle_constraints from flight tasks, vxy_max/z_deriv of
    the estimate.
    """

    name = "mc_pos_control"

    def __init__(self, bus: Bus, params: Parameters, rate_hz: float = 100.0,
                 latch_nan_yaw: bool = False) -> None:
        self.rate_hz = rate_hz
        self.latch_nan_yaw = latch_nan_yaw
        self._bus = bus
        self._params = params
        self._gen = -1
        self.control = PositionControl()
        self.takeoff = TakeoffHandling()
        self._lpos_sub = bus.subscribe(vehicle_local_position)
        self._traj_sub = bus.subscribe(trajectory_setpoint)
        self._mode_sub = bus.subscribe(vehicle_control_mode)
        self._land_sub = bus.subscribe(vehicle_land_detected)
        self._hte_sub = bus.subscribe(hover_thrust_estimate)
        self._hover_thrust_initialized = False
        self._mode = VehicleControlMode(0)
        self._land = VehicleLandDetected(0)
        self._setpoint = _Setpoint()
        self._time_enabled_us = 0
        self._last_sample_us = 0
        self._deriv = (VelocityDerivative(5.0), VelocityDerivative(5.0), VelocityDerivative(5.0))
        self._tilt_limit = 0.0
        self._latched_yaw = NAN
        self._p: dict[str, float] = {}
        self._p_use_hte = True
        self._tilt_air_rad = self._tilt_lnd_rad = 0.0
        self._thr_min_flying = self._thr_min_ground = 10e-4
        self._vel_dn_max = 0.0
        self._lpos_sp_pub = bus.advertise(vehicle_local_position_setpoint)
        self._att_sp_pub = bus.advertise(vehicle_attitude_setpoint)

    def _update_params(self) -> None:
        prm = self._params
        self._gen = prm.generation
        p = {n: prm[n] for n in (
            "MPC_XY_P", "MPC_Z_P", "MPC_XY_VEL_P_ACC", "MPC_XY_VEL_I_ACC", "MPC_XY_VEL_D_ACC",
            "MPC_Z_VEL_P_ACC", "MPC_Z_VEL_I_ACC", "MPC_Z_VEL_D_ACC", "MPC_THR_HOVER", "MPC_THR_XY_MARG",
            "MPC_THR_MIN", "MPC_THR_MAX", "MPC_ACC_DECOUPLE", "MPC_XY_VEL_MAX", "MPC_Z_VEL_MAX_UP",
            "MPC_Z_VEL_MAX_DN", "MPC_TILTMAX_AIR", "MPC_TILTMAX_LND", "MPC_VELD_LP", "MPC_TKO_RAMP_T",
            "MPC_LAND_SPEED", "MPC_TKO_SPEED")}
        p["MPC_THR_HOVER"] = min(max(p["MPC_THR_HOVER"], p["MPC_THR_MIN"]), p["MPC_THR_MAX"])
        p["MPC_TILTMAX_LND"] = min(p["MPC_TILTMAX_LND"], p["MPC_TILTMAX_AIR"])
        p["MPC_LAND_SPEED"] = min(p["MPC_LAND_SPEED"], p["MPC_Z_VEL_MAX_DN"])
        p["MPC_TKO_SPEED"] = min(p["MPC_TKO_SPEED"], p["MPC_Z_VEL_MAX_UP"])
        self._p = p
        self._p_use_hte = bool(prm["MPC_USE_HTE"])
        self._tilt_air_rad = math.radians(p["MPC_TILTMAX_AIR"])
        self._thr_min_flying = max(p["MPC_THR_MIN"], 10e-4)
        self._thr_min_ground = max(0.0, 10e-4)
        self._vel_dn_max = max(p["MPC_Z_VEL_MAX_DN"], 0.0)
        self._tilt_lnd_rad = math.radians(p["MPC_TILTMAX_LND"])
        c = self.control
        c.set_position_gains((p["MPC_XY_P"], p["MPC_XY_P"], p["MPC_Z_P"]))
        c.set_velocity_gains((p["MPC_XY_VEL_P_ACC"], p["MPC_XY_VEL_P_ACC"], p["MPC_Z_VEL_P_ACC"]),
                             (p["MPC_XY_VEL_I_ACC"], p["MPC_XY_VEL_I_ACC"], p["MPC_Z_VEL_I_ACC"]),
                             (p["MPC_XY_VEL_D_ACC"], p["MPC_XY_VEL_D_ACC"], p["MPC_Z_VEL_D_ACC"]))
        c.set_horizontal_thrust_margin(p["MPC_THR_XY_MARG"])
        if not prm["MPC_USE_HTE"] or not self._hover_thrust_initialized:
            c.set_hover_thrust(p["MPC_THR_HOVER"])
            self._hover_thrust_initialized = True
        c.decouple = bool(p["MPC_ACC_DECOUPLE"])
        for d in self._deriv:
            d.cutoff_hz = p["MPC_VELD_LP"]
        self.takeoff.spoolup_time_s = prm["COM_SPOOLUP_TIME"] if "COM_SPOOLUP_TIME" in prm else 1.0
        self.takeoff.ramp_time_s = p["MPC_TKO_RAMP_T"]
        self.takeoff.generate_initial_ramp_value(p["MPC_Z_VEL_P_ACC"])

    def _states(self, lp: VehicleLocalPosition, dt: float) -> tuple[Vec3, Vec3, Vec3]:
        f = _isfinite
        dx, dy, dz = self._deriv
        if lp.xy_valid and f(lp.x) and f(lp.y):
            px, py = lp.x, lp.y
        else:
            px = py = NAN
        pz = lp.z if lp.z_valid and f(lp.z) else NAN
        if lp.v_xy_valid and f(lp.vx) and f(lp.vy):
            vx, vy = lp.vx, lp.vy
            ax, ay = dx.update(vx, dt), dy.update(vy, dt)
        else:
            vx = vy = ax = ay = NAN
            dx.reset()
            dy.reset()
        if lp.v_z_valid and f(lp.vz):
            vz = lp.vz
            az = dz.update(vz, dt)
        else:
            vz = az = NAN
            dz.reset()
        return (px, py, pz), (vx, vy, vz), (ax, ay, az)

    def _failsafe_setpoint(self, now_us: int, vel: Vec3) -> _Setpoint:
        sp = _Setpoint(now_us)
        vx = vy = vz = NAN
        acc = [NAN, NAN, NAN]
        if _isfinite(vel[0]) and _isfinite(vel[1]):
            vx = vy = 0.0
        else:
            acc[0] = acc[1] = 0.0
            vz = self._p["MPC_LAND_SPEED"]
        if _isfinite(vel[2]):
            if not _isfinite(vz):
                vz = 0.0
        else:
            vz = NAN
            acc[2] = 0.3
        sp.velocity = (vx, vy, vz)
        sp.acceleration = (acc[0], acc[1], acc[2])
        return sp

    def update(self, now_us: int) -> None:
        if self._params.generation != self._gen:
            self._update_params()
        lp = self._lpos_sub.update()
        if lp is None:
            return
        sample_us = lp.timestamp_sample_us or lp.timestamp_us
        dt = (sample_us - self._last_sample_us) * 1e-6
        dt = 0.002 if dt < 0.002 else (0.04 if dt > 0.04 else dt)
        self._last_sample_us = sample_us

        mode = self._mode_sub.update()
        if mode is not None:
            was = self._mode.flag_multicopter_position_control_enabled
            self._mode = mode
            if not was and mode.flag_multicopter_position_control_enabled:
                self._time_enabled_us = mode.timestamp_us
            elif was and not mode.flag_multicopter_position_control_enabled:
                self._setpoint = _Setpoint()
        mode = self._mode
        land = self._land_sub.update()
        if land is not None:
            self._land = land
        if self._p_use_hte:
            hte = self._hte_sub.update()
            if hte is not None and hte.valid:
                self.control.update_hover_thrust(hte.hover_thrust)
        traj = self._traj_sub.update()
        if traj is not None:
            self._setpoint = _Setpoint.from_msg(traj)

        pos, vel, vel_dot = self._states(lp, dt)
        p, c, tk = self._p, self.control, self.takeoff
        armed = mode.flag_armed

        if not mode.flag_multicopter_position_control_enabled:
            tk.update_state(armed, self._land.landed, False, True, sample_us)
            return
        sp = self._setpoint
        if sp.timestamp_us < self._time_enabled_us and sample_us > self._time_enabled_us:
            sp = self._setpoint = self._failsafe_setpoint(sample_us, vel)
        if sp.timestamp_us < self._time_enabled_us:
            return

        if mode.flag_control_offboard_enabled:
            want = armed and sample_us < sp.timestamp_us + 1_000_000 and (
                (_isfinite(sp.position[2]) and sp.position[2] < pos[2])
                or (_isfinite(sp.velocity[2]) and sp.velocity[2] < 0.0)
                or (_isfinite(sp.acceleration[2]) and sp.acceleration[2] < 0.0))
        else:
            want = ((_isfinite(sp.position[2]) and _isfinite(pos[2]) and sp.position[2] < pos[2] - 0.2)
                    or (_isfinite(sp.velocity[2]) and sp.velocity[2] < -0.3)
                    or (_isfinite(sp.acceleration[2]) and sp.acceleration[2] < -0.3))
        state = tk.update_state(armed, self._land.landed, want, False, sample_us)
        not_taken_off = state < _RAMPUP
        flying = state >= _FLIGHT
        if not flying:
            c.set_hover_thrust(p["MPC_THR_HOVER"])
        if state == _RAMPUP and _isfinite(sp.velocity[2]):
            a = sp.acceleration
            sp.acceleration = (a[0], a[1], NAN)
        if not_taken_off or (flying and self._land.ground_contact):
            sp = self._setpoint = _Setpoint(sample_us, acceleration=(0.0, 0.0, 100.0))
            c.reset_integral()

        tilt_target = self._tilt_air_rad if flying else self._tilt_lnd_rad
        step = 0.2 * dt
        d = tilt_target - self._tilt_limit
        self._tilt_limit += step if d > step else (-step if d < -step else d)
        c.lim_tilt = self._tilt_limit

        if mode.flag_control_offboard_enabled or flying:
            speed_up = tk.update_ramp(dt, p["MPC_Z_VEL_MAX_UP"])
        else:
            speed_up = tk.update_ramp(dt, p["MPC_TKO_SPEED"])
        # = c.set_thrust_limits(MPC_THR_MIN if flying else 0, MPC_THR_MAX) and
        # c.set_velocity_limits(MPC_XY_VEL_MAX, min(speed_up, MPC_Z_VEL_MAX_UP), max(MPC_Z_VEL_MAX_DN, 0))
        # with the per-parameter-generation parts precomputed
        c.lim_thr_min = self._thr_min_flying if flying else self._thr_min_ground
        c.lim_thr_max = p["MPC_THR_MAX"]
        c.lim_vel_horizontal = p["MPC_XY_VEL_MAX"]
        c.lim_vel_up = min(speed_up, p["MPC_Z_VEL_MAX_UP"])
        c.lim_vel_down = self._vel_dn_max

        yaw = sp.yaw
        if self.latch_nan_yaw:
            if _isfinite(yaw):
                self._latched_yaw = NAN
            else:
                if not _isfinite(self._latched_yaw):
                    self._latched_yaw = lp.heading
                yaw = self._latched_yaw
        c.set_input_setpoint(sp.position, sp.velocity, sp.acceleration, yaw, sp.yawspeed)
        c.set_state(pos, vel, vel_dot, lp.heading)
        if not c.update(dt):
            fs = self._failsafe_setpoint(sample_us, vel)
            c.set_input_setpoint(fs.position, fs.velocity, fs.acceleration, NAN, NAN)
            c.set_velocity_limits(p["MPC_XY_VEL_MAX"], p["MPC_Z_VEL_MAX_UP"], p["MPC_Z_VEL_MAX_DN"])
            c.update(dt)

        self._lpos_sp_pub.publish(c.local_position_setpoint(now_us))
        q, thrust_body, yaw_rate = c.attitude_setpoint()
        self._att_sp_pub.publish(VehicleAttitudeSetpoint(now_us, q, thrust_body, yaw_rate))

    @property
    def takeoff_state(self) -> TakeoffState:
        return self.takeoff.state
