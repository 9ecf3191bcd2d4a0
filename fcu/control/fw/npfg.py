"""Nonlinear path-following guidance (PX4 ``src/lib/npfg``, v1.15) with the path helpers of PX4
v1.15's ``FixedwingPositionControl`` (waypoint, line, loiter, path tangent, bearing).

NPFG turns the geometry of a path (closest point, unit tangent, curvature) and the ground/wind
velocity into a bearing to fly, an air-velocity reference (the wind triangle solved for that
bearing, with PX4's excess-wind handling) and a lateral acceleration; the roll setpoint is
``atan(a_lat / g)`` limited to FW_R_LIM. Gains follow from NPFG_PERIOD / NPFG_DAMPING, the period
adapted to the roll time constant and the path curvature (NPFG_LB_PERIOD / NPFG_UB_PERIOD).

All vectors are local (north, east) tuples: positions m, velocities m/s, accelerations m/s².
A pure class with plain floats (runs at the position controller's 50 Hz).
"""

from __future__ import annotations

import math

ONE_G = 9.80665
NPFG_EPSILON = 1.0e-6
MIN_RADIUS = 0.5
"""m: smallest loiter radius / curvature radius NPFG accepts."""
NTE_FRACTION = 0.5
"""Normalised track error below which the track-keeping ground speed is ramped out."""
AIRSPEED_BUFFER = 1.5
"""m/s: airspeed margin over the cross wind for a bearing to count as fully feasible."""
EVH_FACTOR_COURSE_VALID = 3.0
EVH_FACTOR_COURSE_INVALID = 2.0
COS_HEADING_TRACK_NOT_PUSHED_BACK = 0.09
COS_HEADING_TRACK_PUSHED_BACK = 0.0

Vec2 = tuple[float, float]
_sqrt, _sin, _cos, _atan2 = math.sqrt, math.sin, math.cos, math.atan2


def _clamp(v: float, lo: float, hi: float) -> float:
    return lo if v < lo else (hi if v > hi else v)


def _unit(x: float, y: float) -> Vec2:
    n = _sqrt(x * x + y * y)
    return (x / n, y / n) if n > 0.0 else (0.0, 0.0)


class NPFG:
    """PX4's NPFG guidance law.

    Configuration (PX4 parameter in brackets): ``period`` s [NPFG_PERIOD], ``damping``
    [NPFG_DAMPING], ``en_period_lb`` / ``en_period_ub`` [NPFG_LB_PERIOD / NPFG_UB_PERIOD],
    ``en_track_keeping`` [NPFG_TRACK_KEEP], ``en_min_ground_speed`` [NPFG_EN_MIN_GSP],
    ``en_wind_excess_regulation`` [NPFG_WIND_REG], ``min_gsp_desired`` m/s [FW_GND_SPD_MIN],
    ``min_gsp_track_keeping_max`` m/s [NPFG_GSP_MAX_TK], ``roll_time_const`` s [NPFG_ROLL_TC],
    ``switch_distance_multiplier`` [NPFG_SW_DST_MLT], ``roll_lim_rad`` [FW_R_LIM],
    ``period_safety_factor`` [NPFG_PERIOD_SF]; per call ``airspeed_nom`` / ``airspeed_max``
    (true airspeed, m/s).

    Outputs after :meth:`guide_to_path` (or one of the ``navigate_*`` helpers):
    ``roll_setpoint`` rad, ``airspeed_ref`` m/s (TAS), ``lateral_accel`` m/s²,
    ``lateral_accel_ff``, ``bearing_vec`` (unit, north/east), ``signed_track_error`` m,
    ``track_error_bound`` m, ``adapted_period`` s, ``p_gain``, ``time_const``, ``feas`` and
    ``feas_on_track`` (0..1), ``min_ground_speed_ref`` m/s; the helpers also set
    ``closest_point_on_path`` (north, east) and ``target_bearing`` rad.
    """

    def __init__(self) -> None:
        self.period = 10.0
        self.damping = 0.7
        self.en_period_lb = True
        self.en_period_ub = True
        self.en_track_keeping = True
        self.en_min_ground_speed = True
        self.en_wind_excess_regulation = True
        self.min_gsp_desired = 5.0
        self.min_gsp_track_keeping_max = 5.0
        self.roll_time_const = 0.5
        self.switch_distance_multiplier = 0.32
        self.roll_lim_rad = math.radians(50.0)
        self.period_safety_factor = 1.5
        self.airspeed_nom = 15.0
        self.airspeed_max = 20.0
        self.roll_setpoint = 0.0
        self.airspeed_ref = 15.0
        self.lateral_accel = 0.0
        self.lateral_accel_ff = 0.0
        self.bearing_vec: Vec2 = (1.0, 0.0)
        self.signed_track_error = 0.0
        self.track_error_bound = 1.0
        self.track_proximity = 0.0
        self.adapted_period = self.period
        self.p_gain = 4.0 * math.pi * self.damping / self.period
        self.time_const = self.period * self.damping
        self.feas = 1.0
        self.feas_on_track = 1.0
        self.min_ground_speed_ref = 0.0
        self.air_vel_ref: Vec2 = (0.0, 0.0)
        self.closest_point_on_path: Vec2 = (math.nan, math.nan)
        self.target_bearing = 0.0

    # --- interface -----------------------------------------------------------------------------

    @property
    def bearing(self) -> float:
        """rad: direction of ``bearing_vec`` from north."""
        return _atan2(self.bearing_vec[1], self.bearing_vec[0])

    def switch_distance(self, wp_radius: float) -> float:
        """m: waypoint switch distance, ``min(wp_radius, NPFG_SW_DST_MLT · track_error_bound)``."""
        return min(wp_radius, self.track_error_bound * self.switch_distance_multiplier)

    @staticmethod
    def can_run(vel_ne: Vec2, evh: float, heading: float, wind_valid: bool) -> float:
        """0..1 trust in the guidance output without a wind estimate: the ground speed must
        exceed 2–3 × the velocity standard deviation ``evh`` (m/s) and the track must not point
        backwards from the heading (rad)."""
        if wind_valid:
            return 1.0
        vx, vy = vel_ne
        gs = _sqrt(vx * vx + vy * vy)
        if evh > 0.0:
            low_gs = _clamp((gs - EVH_FACTOR_COURSE_INVALID * evh)
                            / ((EVH_FACTOR_COURSE_VALID - EVH_FACTOR_COURSE_INVALID) * evh), 0.0, 1.0)
        else:
            low_gs = 1.0 if gs > 0.0 else 0.0
        if gs <= 0.0:
            return 0.0
        cos_ht = (_cos(heading) * vx + _sin(heading) * vy) / gs
        forward = _clamp((cos_ht - COS_HEADING_TRACK_PUSHED_BACK)
                         / (COS_HEADING_TRACK_NOT_PUSHED_BACK - COS_HEADING_TRACK_PUSHED_BACK), 0.0, 1.0)
        return forward * low_gs

    def guide_to_path(self, pos_ne: Vec2, ground_vel_ne: Vec2, wind_ne: Vec2, unit_path_tangent: Vec2,
                      position_on_path: Vec2, path_curvature: float) -> None:
        """One guidance step towards the path through ``position_on_path`` (m) with tangent
        ``unit_path_tangent`` and signed ``path_curvature`` (1/m, + = clockwise seen from above)."""
        gvx, gvy = ground_vel_ne
        wx, wy = wind_ne
        tx, ty = unit_path_tangent
        ground_speed = _sqrt(gvx * gvx + gvy * gvy)
        avx, avy = gvx - wx, gvy - wy
        airspeed = _sqrt(avx * avx + avy * avy)
        wind_speed = _sqrt(wx * wx + wy * wy)
        dx, dy = pos_ne[0] - position_on_path[0], pos_ne[1] - position_on_path[1]
        ste = tx * dy - ty * dx
        self.signed_track_error = ste
        wind_cross_upt = wx * ty - wy * tx
        wind_dot_upt = wx * tx + wy * ty
        self.feas_on_track = self._bearing_feasibility(wind_cross_upt, wind_dot_upt, airspeed, wind_speed)
        track_error = abs(ste)
        self.adapted_period = self._adapt_period(ground_speed, airspeed, wind_speed, track_error,
                                                 path_curvature, self.feas_on_track)
        self.p_gain = 4.0 * math.pi * self.damping / self.adapted_period
        self.time_const = self.adapted_period * self.damping
        self.track_error_bound = self._track_error_bound(ground_speed, self.time_const)
        nte = _clamp(track_error / self.track_error_bound, 0.0, 1.0)
        look_ahead = 0.5 * math.pi * (nte - 1.0) * (nte - 1.0)
        s_la = _sin(look_ahead)
        self.track_proximity = s_la * s_la
        sign = -1.0 if ste < 0.0 else 1.0
        c_la = _cos(look_ahead)
        bx = c_la * (-sign * -ty) + s_la * tx
        by = c_la * (-sign * tx) + s_la * ty
        self.bearing_vec = (bx, by)
        wind_cross_b = wx * by - wy * bx
        wind_dot_b = wx * bx + wy * by
        self.feas = self._bearing_feasibility(wind_cross_b, wind_dot_b, airspeed, wind_speed)
        feas_combined = self.feas * self.feas_on_track
        self.min_ground_speed_ref = self._min_ground_speed(nte, feas_combined)
        ref = self._ref_air_velocity(wind_ne, (bx, by), wind_cross_b, wind_dot_b, wind_speed,
                                     self.min_ground_speed_ref)
        self.air_vel_ref = ref
        self.airspeed_ref = _sqrt(ref[0] * ref[0] + ref[1] * ref[1])
        lat = self._lateral_accel(avx, avy, ref, airspeed)
        self.lateral_accel_ff = self._lateral_accel_ff(unit_path_tangent, ground_vel_ne, wind_dot_upt,
                                                       wind_cross_upt, airspeed, ste, path_curvature)
        self.lateral_accel = lat + feas_combined * self.track_proximity * self.lateral_accel_ff
        roll = math.atan(self.lateral_accel / ONE_G)
        roll = _clamp(roll, -self.roll_lim_rad, self.roll_lim_rad)
        if math.isfinite(roll):
            self.roll_setpoint = roll

    # --- path helpers (PX4 v1.15 FixedwingPositionControl::navigate*) -----------------------------

    def navigate_waypoints(self, start: Vec2, end: Vec2, pos: Vec2, vel: Vec2, wind: Vec2) -> None:
        """Follow the segment ``start`` → ``end``: fly to ``start`` first while in front of it and
        farther than the switch distance, back to ``end`` once past it."""
        sex, sey = end[0] - start[0], end[1] - start[1]
        svx, svy = pos[0] - start[0], pos[1] - start[1]
        if _sqrt(sex * sex + sey * sey) < NPFG_EPSILON:
            self.navigate_waypoint(end, pos, vel, wind)
            return
        in_front = sex * svx + sey * svy < -NPFG_EPSILON
        if in_front and _sqrt(svx * svx + svy * svy) > self.switch_distance(500.0):
            self.navigate_waypoint(start, pos, vel, wind)
            return
        if sex * (pos[0] - end[0]) + sey * (pos[1] - end[1]) > NPFG_EPSILON:
            self.navigate_waypoint(end, pos, vel, wind)
            return
        self.navigate_line(start, end, pos, vel, wind)

    def navigate_waypoint(self, waypoint: Vec2, pos: Vec2, vel: Vec2, wind: Vec2) -> None:
        """Fly straight at a point (on top of it: keep the last command)."""
        dx, dy = waypoint[0] - pos[0], waypoint[1] - pos[1]
        if _sqrt(dx * dx + dy * dy) < NPFG_EPSILON:
            return
        t = _unit(dx, dy)
        self.closest_point_on_path = waypoint
        self.guide_to_path(pos, vel, wind, t, waypoint, 0.0)
        self.target_bearing = _atan2(t[1], t[0])

    def navigate_line(self, p1: Vec2, p2: Vec2, pos: Vec2, vel: Vec2, wind: Vec2) -> None:
        """Follow the infinite line through ``p1`` and ``p2`` in the direction p1 → p2."""
        lx, ly = p2[0] - p1[0], p2[1] - p1[1]
        if _sqrt(lx * lx + ly * ly) <= NPFG_EPSILON:
            return
        self._line(p1, _unit(lx, ly), pos, vel, wind)

    def navigate_line_bearing(self, point: Vec2, bearing: float, pos: Vec2, vel: Vec2, wind: Vec2) -> None:
        """Follow the line through ``point`` with direction ``bearing`` (rad from north)."""
        self._line(point, (_cos(bearing), _sin(bearing)), pos, vel, wind)
        self.target_bearing = bearing

    def _line(self, point: Vec2, t: Vec2, pos: Vec2, vel: Vec2, wind: Vec2) -> None:
        along = (pos[0] - point[0]) * t[0] + (pos[1] - point[1]) * t[1]
        closest = (point[0] + along * t[0], point[1] + along * t[1])
        self.closest_point_on_path = closest
        self.guide_to_path(pos, vel, wind, t, closest, 0.0)
        self.target_bearing = _atan2(t[1], t[0])

    def navigate_loiter(self, center: Vec2, pos: Vec2, radius: float, counter_clockwise: bool,
                        vel: Vec2, wind: Vec2) -> None:
        """Circle ``center`` at ``radius`` m, clockwise seen from above unless ``counter_clockwise``."""
        mult = -1.0 if counter_clockwise else 1.0
        cx, cy = pos[0] - center[0], pos[1] - center[1]
        if _sqrt(cx * cx + cy * cy) < 0.1:
            if _sqrt(vel[0] * vel[0] + vel[1] * vel[1]) < 0.1:
                ux, uy = 1.0, 0.0
            else:
                ux, uy = _unit(vel[0], vel[1])
        else:
            ux, uy = _unit(cx, cy)
        t = (mult * -uy, mult * ux)
        self.target_bearing = _atan2(t[1], t[0])
        closest = (center[0] + ux * radius, center[1] + uy * radius)
        self.closest_point_on_path = closest
        self.guide_to_path(pos, vel, wind, t, closest, mult / radius)

    def navigate_path_tangent(self, pos: Vec2, position_setpoint: Vec2, tangent: Vec2, vel: Vec2,
                              wind: Vec2, curvature: float) -> None:
        """Follow the path through ``position_setpoint`` with direction ``tangent`` (any length)."""
        if _sqrt(tangent[0] * tangent[0] + tangent[1] * tangent[1]) <= NPFG_EPSILON:
            return
        t = _unit(tangent[0], tangent[1])
        self.target_bearing = _atan2(t[1], t[0])
        self.closest_point_on_path = position_setpoint
        self.guide_to_path(pos, vel, wind, t, position_setpoint, curvature)

    def navigate_bearing(self, pos: Vec2, bearing: float, vel: Vec2, wind: Vec2) -> None:
        """Hold a ground course ``bearing`` (rad from north), no position."""
        t = (_cos(bearing), _sin(bearing))
        self.target_bearing = _atan2(t[1], t[0])
        self.closest_point_on_path = pos
        self.guide_to_path(pos, vel, wind, t, pos, 0.0)

    # --- the law -------------------------------------------------------------------------------

    def _adapt_period(self, ground_speed: float, airspeed: float, wind_speed: float, track_error: float,
                      path_curvature: float, feas_on_track: float) -> float:
        period = self.period
        air_turn_rate = abs(path_curvature * airspeed)
        wind_factor = self._wind_factor(airspeed, wind_speed)
        if self.en_period_lb and self.roll_time_const > NPFG_EPSILON:
            sf = self.period_safety_factor
            lb_zero = self._period_lower_bound(0.0, wind_factor, feas_on_track) * sf
            lb = self._period_lower_bound(air_turn_rate, wind_factor, feas_on_track) * sf
            tc = lb_zero * self.damping
            bound = self._track_error_bound(ground_speed, tc)
            nte = _clamp(track_error / bound, 0.0, 1.0)
            s = _sin(0.5 * math.pi * (nte - 1.0) * (nte - 1.0))
            proximity = s * s
            lb = lb * proximity + (1.0 - proximity) * lb_zero
            period = max(lb, period)
            if self.en_period_ub:
                ub = self._period_upper_bound(air_turn_rate, wind_factor, feas_on_track)
                if math.isfinite(ub) and period > ub:
                    period = max(lb, ub) * proximity + (1.0 - proximity) * period
        return period

    @staticmethod
    def _wind_factor(airspeed: float, wind_speed: float) -> float:
        if wind_speed > airspeed or airspeed < NPFG_EPSILON:
            return 2.0
        return 2.0 * (1.0 - _sqrt(1.0 - min(1.0, wind_speed / airspeed)))

    def _period_upper_bound(self, air_turn_rate: float, wind_factor: float, feas_on_track: float) -> float:
        den = air_turn_rate * wind_factor * feas_on_track
        if air_turn_rate * wind_factor > NPFG_EPSILON and den > 0.0:
            return 4.0 * math.pi * self.damping / den
        return math.inf

    def _period_lower_bound(self, air_turn_rate: float, wind_factor: float, feas_on_track: float) -> float:
        lb = math.pi * self.roll_time_const / self.damping
        if air_turn_rate * wind_factor < NPFG_EPSILON or self.damping < 0.5:
            return lb
        curved = 4.0 * math.pi * self.roll_time_const * self.damping
        return curved * feas_on_track + (1.0 - feas_on_track) * lb

    @staticmethod
    def _track_error_bound(ground_speed: float, time_const: float) -> float:
        if ground_speed > 1.0:
            return ground_speed * time_const
        return 0.5 * time_const * (ground_speed * ground_speed + 1.0)

    def _min_ground_speed(self, nte: float, feas: float) -> float:
        tk = 0.0
        if self.en_track_keeping and self.en_wind_excess_regulation:
            tk = (1.0 - feas) * self.min_gsp_track_keeping_max * _clamp(nte / NTE_FRACTION, 0.0, 1.0)
        desired = self.min_gsp_desired if self.en_min_ground_speed and self.en_wind_excess_regulation else 0.0
        return max(tk, desired)

    @staticmethod
    def _bearing_is_feasible(wind_cross_b: float, wind_dot_b: float, airspeed: float,
                             wind_speed: float) -> bool:
        return abs(wind_cross_b) < airspeed and (wind_dot_b > 0.0 or wind_speed < airspeed)

    @staticmethod
    def _project_airspeed_on_bearing(airspeed: float, wind_cross_b: float) -> float:
        return _sqrt(max(airspeed * airspeed - wind_cross_b * wind_cross_b, 0.0))

    @staticmethod
    def _solve_wind_triangle(wind_cross_b: float, airsp_dot_b: float, b: Vec2) -> Vec2:
        return (airsp_dot_b * b[0] - wind_cross_b * b[1], wind_cross_b * b[0] + airsp_dot_b * b[1])

    @staticmethod
    def _infeasible_air_vel_ref(wind: Vec2, b: Vec2, wind_speed: float, airspeed: float) -> Vec2:
        k = _sqrt(max(wind_speed * wind_speed - airspeed * airspeed, 0.0))
        ux, uy = _unit(k * b[0] - wind[0], k * b[1] - wind[1])
        return (ux * airspeed, uy * airspeed)

    def _ref_air_velocity(self, wind: Vec2, b: Vec2, wcb: float, wdb: float, wind_speed: float,
                          min_gs: float) -> Vec2:
        nom, mx = self.airspeed_nom, self.airspeed_max
        feasible, proj = self._bearing_is_feasible, self._project_airspeed_on_bearing
        solve = self._solve_wind_triangle
        reg = self.en_wind_excess_regulation
        if min_gs > wdb and (self.en_min_ground_speed or self.en_track_keeping) and reg:
            airspeed_min = _sqrt((min_gs - wdb) * (min_gs - wdb) + wcb * wcb)
            if airspeed_min > mx:
                if feasible(wcb, wdb, mx, wind_speed):
                    return solve(wcb, proj(mx, wcb), b)
                return self._infeasible_air_vel_ref(wind, b, wind_speed, mx)
            if airspeed_min > nom:
                return solve(wcb, proj(airspeed_min, wcb), b)
            return solve(wcb, proj(nom, wcb), b)
        if feasible(wcb, wdb, nom, wind_speed):
            return solve(wcb, proj(nom, wcb), b)
        if feasible(wcb, wdb, mx, wind_speed) and reg:
            if wdb <= 0.0:
                return wind
            return solve(wcb, 0.0, b)
        return self._infeasible_air_vel_ref(wind, b, wind_speed, mx if reg else nom)

    @staticmethod
    def _bearing_feasibility(wind_cross_b: float, wind_dot_b: float, airspeed: float,
                             wind_speed: float) -> float:
        wcb = wind_speed if wind_dot_b < 0.0 else abs(wind_cross_b)
        s = _sin(0.5 * math.pi * _clamp((airspeed - wcb) / AIRSPEED_BUFFER, 0.0, 1.0))
        return s * s

    def _lateral_accel_ff(self, t: Vec2, ground_vel: Vec2, wind_dot_upt: float, wind_cross_upt: float,
                          airspeed: float, ste: float, path_curvature: float) -> float:
        den = max(1.0 - path_curvature * ste, path_curvature * MIN_RADIUS)
        if den == 0.0:
            return 0.0
        frame_curv = path_curvature / den
        tangent_gs = max(ground_vel[0] * t[0] + ground_vel[1] * t[1], 0.0)
        rate = frame_curv * tangent_gs
        speed_ratio = 1.0 + wind_dot_upt / max(self._project_airspeed_on_bearing(airspeed, wind_cross_upt),
                                               NPFG_EPSILON)
        return airspeed * speed_ratio * rate

    def _lateral_accel(self, avx: float, avy: float, ref: Vec2, airspeed: float) -> float:
        dot = avx * ref[0] + avy * ref[1]
        cross = avx * ref[1] - avy * ref[0]
        if dot < 0.0:
            return self.p_gain * (-airspeed if cross < 0.0 else airspeed)
        return self.p_gain * cross / self.airspeed_ref if self.airspeed_ref > 0.0 else 0.0
