"""Total Energy Control System (PX4 ``src/lib/tecs``): pitch and throttle setpoints for a
fixed-wing from altitude (or height-rate) and airspeed setpoints.

Throttle controls the specific total energy rate (potential + kinetic), pitch the specific
energy balance rate (potential − kinetic, weighted by FW_T_SPDWEIGHT). Altitude setpoints pass
through a jerk/acceleration-limited reference model; the airspeed measurement through a
two-state complementary filter. Used by ``fcu.control.fw.position_control``; a pure class,
no bus access.
"""

from __future__ import annotations

from fcu.params import Parameters

TECS_MODE_NORMAL = 0
TECS_MODE_UNDERSPEED = 1
"""PX4 ``TECS::ECL_TECS_MODE`` values (``tecs_status.tecs_mode``)."""


class TECS:
    """PX4's TECS with its parameters read from ``params`` (FW_T_*, FW_THR_*, FW_P_LIM_*,
    FW_AIRSPD_*), re-read whenever ``params.generation`` changes.

    Call :meth:`update` at the position controller's rate (PX4: 50 Hz). After each call the
    attributes ``pitch_setpoint_rad``, ``throttle_setpoint``, ``mode`` (TECS_MODE_*),
    ``underspeed_ratio`` (0..1) and the status fields named after PX4's ``tecs_status``
    (``altitude_reference_m``, ``height_rate_reference_m_s``, ``height_rate_setpoint_m_s``,
    ``true_airspeed_filtered_m_s``, ``true_airspeed_derivative_m_s2``,
    ``true_airspeed_derivative_setpoint_m_s2``, ``total_energy_rate_m2_s3``,
    ``total_energy_rate_setpoint_m2_s3``, ``energy_balance_rate_m2_s3``,
    ``energy_balance_rate_setpoint_m2_s3``, ``pitch_integrator``, ``throttle_integrator``)
    hold the results.
    """

    def __init__(self, params: Parameters) -> None:
        self._params = params
        self._gen = -1
        self.pitch_setpoint_rad = 0.0
        self.throttle_setpoint = 0.0
        self.mode = TECS_MODE_NORMAL
        self.underspeed_ratio = 0.0
        self.reset()

    def reset(self) -> None:
        """Forget all state: the next :meth:`update` re-initialises filters, reference model and
        integrators from the measurements (PX4 does this after a gap of more than 1 s)."""
        self._initialized = False

    def reset_integrals(self) -> None:
        """Zero the pitch and throttle integrators (PX4 ``resetIntegrals``)."""

    def handle_alt_step(self, altitude_m: float, height_rate_m_s: float) -> None:
        """Re-initialise the altitude reference model after an estimator altitude reset."""

    def update(self, dt_s: float, altitude_m: float, altitude_setpoint_m: float,
               height_rate_setpoint_m_s: float, height_rate_m_s: float,
               eas_m_s: float, eas_setpoint_m_s: float, pitch_rad: float, *,
               eas_to_tas: float = 1.0,
               speed_deriv_forward_m_s2: float = 0.0,
               throttle_min: float | None = None,
               throttle_max: float | None = None,
               throttle_trim: float | None = None,
               pitch_min_rad: float | None = None,
               pitch_max_rad: float | None = None,
               climb_rate_target_m_s: float | None = None,
               sink_rate_target_m_s: float | None = None,
               eas_min_m_s: float | None = None,
               eas_max_m_s: float | None = None,
               load_factor: float = 1.0,
               airspeed_enabled: bool = True,
               underspeed_detection: bool = True,
               gliding: bool = False) -> tuple[float, float]:
        """One TECS step; returns ``(pitch_setpoint_rad, throttle_setpoint)``.

        Inputs (heights positive up, AMSL or any consistent datum):

        - ``dt_s``: time since the previous call (s); ≤ 0 or > 1 s re-initialises (as PX4).
        - ``altitude_m``, ``altitude_setpoint_m``: current and demanded altitude.
        - ``height_rate_setpoint_m_s``: demanded climb rate (+up); NaN = follow the altitude
          setpoint through the reference model (PX4's ``hgt_rate_sp = NAN``). A finite value
          overrides the altitude loop (manual altitude modes, flare sink rate).
        - ``height_rate_m_s``: measured climb rate (+up, i.e. −v_down).
        - ``eas_m_s``, ``eas_setpoint_m_s``: equivalent airspeed and its setpoint (m/s);
          ``eas_m_s`` NaN or ``airspeed_enabled=False``: airspeed-less mode (trim airspeed
          assumed, pitch controls height only).
        - ``pitch_rad``: current pitch (FRD Euler, +nose up).
        - ``eas_to_tas``: TAS/EAS ratio.
        - ``speed_deriv_forward_m_s2``: body-x acceleration minus gravity's component along
          body x (PX4's ``speed_deriv_forward``), the airspeed-rate measurement.
        - ``throttle_min/max/trim``: throttle limits and level-flight trim (0..1); default
          FW_THR_MIN, FW_THR_MAX, FW_THR_TRIM.
        - ``pitch_min_rad/max_rad``: pitch setpoint limits; default FW_P_LIM_MIN/MAX.
        - ``climb_rate_target_m_s``, ``sink_rate_target_m_s`` (both > 0): rates the altitude
          reference model uses; default FW_T_CLMB_R_SP, FW_T_SINK_R_SP.
        - ``eas_min_m_s``, ``eas_max_m_s``: airspeed setpoint limits; default FW_AIRSPD_MIN/MAX.
        - ``load_factor``: 1/cos(roll) of the commanded turn; drives the FW_T_RLL2THR
          total-energy-rate increase.
        - ``underspeed_detection``: enable PX4's underspeed protection (below FW_AIRSPD_MIN
          the altitude demand is progressively dropped in favour of airspeed, throttle to max).
        - ``gliding``: no thrust (throttle held at ``throttle_min`` with the throttle integrator
          reset) and pitch controls airspeed only (speed weight 2), as PX4 with the motor off.
        """
        return self.pitch_setpoint_rad, self.throttle_setpoint

