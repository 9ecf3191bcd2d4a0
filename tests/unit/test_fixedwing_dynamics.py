"""PX4 SIH's airplane (hil.dynamics.fixedwing): trim at PX4's airspeeds, the advance-ratio propeller,
stall, control-surface signs in PX4's convention, the runway takeoff, ground handling and bad input."""

import math

import pytest

from fcu.control.fw.params import PARAMS as FW_PARAMS
from hil.dynamics.fixedwing import (
    SIHSIM_AIRPLANE,
    FixedWing,
    _attitude,
    isa_density,
)
from hil.vehicles.params import vehicle_parameters

DT = 0.0025
G = 9.80665
FW_DEFAULTS = {d.name: d.default for d in FW_PARAMS}


def euler(q):
    w, x, y, z = q
    roll = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2.0 * (w * y - z * x))))
    yaw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return roll, pitch, yaw


def level_residual(model, speed, pitch, elevator, throttle, aileron=0.0):
    """(force along the path, vertical force incl. weight, pitching moment, rolling moment) in
    level flight at ``speed`` m/s with body pitch = angle of attack ``pitch``."""
    model.set_state((0.0, 0.0, -50.0), (speed, 0.0, 0.0), _attitude(pitch, 0.0), throttle=throttle)
    fx, _, fz, mx, my, _ = model.loads_frd((aileron, elevator, 0.0))
    c, s = math.cos(pitch), math.sin(pitch)
    return (c * fx + s * fz, -s * fx + c * fz + model.config.mass_kg * G, my, mx)


def solve(a, b):
    n = len(b)
    m = [row[:] + [v] for row, v in zip(a, b, strict=True)]
    for i in range(n):
        p = max(range(i, n), key=lambda r: abs(m[r][i]))
        m[i], m[p] = m[p], m[i]
        for r in range(n):
            if r != i:
                f = m[r][i] / m[i][i]
                m[r] = [x - f * y for x, y in zip(m[r], m[i], strict=True)]
    return [m[i][n] / m[i][i] for i in range(n)]


def trim(speed):
    """(pitch rad, elevator, throttle, aileron) of unaccelerated wings-level flight, by Newton's
    method; the aileron holds the propeller torque. The throttle is not clamped here, so an
    impossible trim shows as a value above 1."""
    model = FixedWing()
    x = [0.0, 0.0, 0.5, 0.0]
    for _ in range(25):
        r = level_residual(model, speed, *x)
        cols = []
        for k in range(4):
            xp = list(x)
            xp[k] += 1e-6
            cols.append([(a - b) / 1e-6 for a, b in zip(level_residual(model, speed, *xp), r, strict=True)])
        jac = [[cols[k][i] for k in range(4)] for i in range(4)]
        x = [a + d for a, d in zip(x, solve(jac, [-v for v in r]), strict=True)]
    return x


def full_throttle_level_speed():
    """m/s at which full throttle just holds level flight (bisection on the excess force along
    the path with lift, pitching and rolling moment trimmed by pitch, elevator and aileron)."""
    model = FixedWing()

    def excess(speed):
        x = [0.0, 0.0, 0.0]
        for _ in range(25):
            r = level_residual(model, speed, x[0], x[1], 1.0, x[2])[1:]
            cols = []
            for k in range(3):
                xp = list(x)
                xp[k] += 1e-6
                rk = level_residual(model, speed, xp[0], xp[1], 1.0, xp[2])[1:]
                cols.append([(a - b) / 1e-6 for a, b in zip(rk, r, strict=True)])
            jac = [[cols[k][i] for k in range(3)] for i in range(3)]
            x = [a + d for a, d in zip(x, solve(jac, [-v for v in r]), strict=True)]
        return level_residual(model, speed, x[0], x[1], 1.0, x[2])[0]

    lo, hi = FW_DEFAULTS["FW_AIRSPD_TRIM"], 25.0
    assert excess(lo) > 0.0 > excess(hi)
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if excess(mid) > 0.0 else (lo, mid)
    return 0.5 * (lo + hi)


def run(model, seconds, throttle, servos=(0.0, 0.0, 0.0), check=None):
    for k in range(round(seconds / DT)):
        model.step((throttle,), DT, servos)
        if check is not None:
            check(model, k)


# --- trim -------------------------------------------------------------------------------------
@pytest.mark.parametrize("speed", [FW_DEFAULTS["FW_AIRSPD_MIN"], 12.0, FW_DEFAULTS["FW_AIRSPD_TRIM"]])
def test_trimmed_level_flight_exists_and_lift_equals_weight(speed):
    pitch, elevator, throttle, aileron = trim(speed)
    model = FixedWing()
    assert max(map(abs, level_residual(model, speed, pitch, elevator, throttle, aileron))) < 1e-6
    assert 0.0 < throttle < 1.0 and abs(elevator) < 0.5 and abs(math.degrees(pitch)) < 5.0
    assert 0.0 < aileron < 0.2, "the propeller's body +x torque is held by a little (left-rolling) aileron"
    model.set_state((0.0, 0.0, -50.0), (speed, 0.0, 0.0), _attitude(pitch, 0.0), throttle=throttle)
    fx, _, fz, _, _, _ = model.loads_frd((aileron, elevator, 0.0))
    lift = -fz * math.cos(pitch) + fx * math.sin(pitch)
    assert lift == pytest.approx(0.3 * G, rel=1e-6)
    # held for 2 s the trimmed controls keep the airplane near its altitude and speed
    run(model, 2.0, throttle, (aileron, elevator, 0.0))
    assert abs(model.position_ned[2] + 50.0) < 1.0
    assert abs(math.hypot(*model.velocity_ned) - speed) < 1.0
    assert max(map(abs, model.rates_frd)) < 0.2


def test_px4_trim_airspeed_is_flown_level_below_full_throttle():
    # PX4 PR #28362: the 13000 rpm APC 8x6 makes FW_AIRSPD_TRIM 15 m/s flyable, 19.7 m/s flat out
    assert FW_DEFAULTS["FW_AIRSPD_TRIM"] == 15.0
    throttle = trim(15.0)[2]
    assert 0.55 < throttle < 0.75
    assert trim(10.0)[2] < trim(12.0)[2] < throttle
    assert full_throttle_level_speed() == pytest.approx(19.7, abs=0.5)


# --- propeller (SIH's forward Thruster) --------------------------------------------------------
def test_static_thrust_and_torque_of_the_apc_8x6_at_13000_rpm():
    n, d = 13000.0 / 60.0, 8.0 * 0.0254
    thrust, torque = 0.131 * 1.225 * n * n * d**4, 0.0777 / (2.0 * math.pi) * 1.225 * n * n * d**5
    prop = SIHSIM_AIRPLANE.create(vehicle_parameters(SIHSIM_AIRPLANE)).config.thruster
    assert prop.dynamic and prop.static_thrust_max_n == pytest.approx(thrust, rel=1e-12)
    assert thrust == pytest.approx(12.84, abs=0.01) and torque == pytest.approx(0.2464, abs=1e-4)
    assert prop.thrust_torque(1.0) == pytest.approx((thrust, torque), rel=1e-12)
    # rpm ∝ √throttle: standing still, thrust and torque are proportional to the throttle
    assert prop.thrust_torque(0.25) == pytest.approx((0.25 * thrust, 0.25 * torque), rel=1e-12)
    assert prop.thrust_torque(0.0) == (0.0, 0.0)
    # on the model: thrust along body +x, torque about body +x (as SIH), at rest in still air
    model = FixedWing()
    model.set_state((0.0, 0.0, -50.0), (0.0, 0.0, 0.0), throttle=1.0)
    fx, fy, _, mx, _, _ = model.loads_frd()
    assert model.thrust_n == pytest.approx(thrust, rel=1e-12)
    assert mx == pytest.approx(torque, rel=1e-9) and fy == pytest.approx(0.0, abs=1e-12)
    assert 0.8 * thrust < fx < thrust, "the slipstream drags on tail and fin"


def test_thrust_falls_with_advance_ratio_and_never_windmills():
    prop = FixedWing().config.thruster
    speeds = [1.0 + 0.5 * k for k in range(0, 99)]
    thrusts = [prop.thrust_torque(1.0, v)[0] for v in speeds]
    assert all(b < a for a, b in zip(thrusts, thrusts[1:], strict=False) if a > 0.0)
    assert prop.thrust_torque(1.0, 15.0)[0] == pytest.approx(11.3, abs=0.05)  # PR #28362's trim figure
    assert prop.thrust_torque(1.0, 20.0)[0] == pytest.approx(10.0, abs=0.1)
    j_zero = (0.004 + math.sqrt(0.004**2 + 4 * 0.146 * 0.131)) / (2 * 0.146)
    v_zero = j_zero * 13000.0 / 60.0 * 8.0 * 0.0254
    assert prop.thrust_torque(1.0, v_zero - 0.5)[0] > 0.0
    assert prop.thrust_torque(1.0, v_zero + 0.5)[0] == 0.0 == thrusts[-1]
    # at a lower throttle the propeller turns slower: the same airspeed is a higher J
    assert prop.thrust_torque(0.25, 10.0)[0] / prop.thrust_torque(0.25)[0] < (
        prop.thrust_torque(1.0, 10.0)[0] / prop.thrust_torque(1.0)[0])


def test_static_thruster_model_without_propeller_coefficients():
    params = vehicle_parameters(SIHSIM_AIRPLANE, {"SIH_F_CT0": 0.0, "SIH_F_T_MAX": 6.0, "SIH_F_Q_MAX": 0.01})
    prop = SIHSIM_AIRPLANE.create(params).config.thruster
    assert not prop.dynamic
    assert prop.thrust_torque(0.5, 15.0) == pytest.approx((3.0, 0.005))


# --- stall ------------------------------------------------------------------------------------
def test_lift_grows_with_angle_of_attack_then_falls_beyond_the_stall():
    model = FixedWing()
    speed = 12.0

    def lift(alpha_deg):
        a = math.radians(alpha_deg)
        model.set_state((0.0, 0.0, -50.0), (speed * math.cos(a), 0.0, speed * math.sin(a)))
        fx, _, fz, _, _, _ = model.loads_frd()
        return -fz * math.cos(a) + fx * math.sin(a)

    curve = [(a, lift(a)) for a in range(-10, 61, 1)]
    peak_alpha, peak = max(curve, key=lambda p: p[1])
    assert 20 <= peak_alpha <= 32, f"lift peaks at {peak_alpha} deg"
    pre = [v for a, v in curve if -4 <= a <= 16]
    assert all(b > a for a, b in zip(pre, pre[1:], strict=False)), "lift must grow below the stall"
    assert lift(peak_alpha + 12) < 0.85 * peak, "no lift loss beyond the stall"
    assert lift(-4.0) == pytest.approx(0.0, abs=0.05 * peak), "zero lift near the wing's -4 deg incidence"


def test_too_slow_airplane_sinks():
    model = FixedWing()
    model.set_state((0.0, 0.0, -50.0), (4.0, 0.0, 0.0))
    run(model, 2.0, 0.0)
    assert model.position_ned[2] > -48.0 and model.velocity_ned[2] > 1.0


# --- control surfaces (PX4: horizontal surfaces + = trailing edge up, rudder + = right) --------
@pytest.mark.parametrize("servo, axis, sign", [
    (0, 0, -1.0),   # CA_SV_CS0_TRQ_R -0.5: positive aileron rolls left
    (1, 1, +1.0),   # CA_SV_CS1_TRQ_P +1: positive elevator pitches nose up
    (2, 2, +1.0),   # CA_SV_CS2_TRQ_Y +1: positive rudder yaws nose right
])
@pytest.mark.parametrize("command", [0.3, -0.3])
def test_each_control_surface_turns_the_airplane_as_px4_expects(servo, axis, sign, command):
    servos = [0.0, 0.0, 0.0]
    model = FixedWing()
    model.set_state((0.0, 0.0, -50.0), (12.0, 0.0, 0.0), throttle=0.5)
    base = model.loads_frd(servos)[3 + axis]
    servos[servo] = command
    moment = model.loads_frd(servos)[3 + axis] - base
    assert moment * sign * command > 0.01
    other = [model.loads_frd(servos)[3 + k] - model.loads_frd()[3 + k] for k in range(3) if k != axis]
    assert all(abs(m) < abs(moment) for m in other)
    model.set_state((0.0, 0.0, -50.0), (12.0, 0.0, 0.0), throttle=0.5)
    run(model, 0.2, 0.5, tuple(servos))
    ref = FixedWing()
    ref.set_state((0.0, 0.0, -50.0), (12.0, 0.0, 0.0), throttle=0.5)
    run(ref, 0.2, 0.5)
    response = model.rates_frd[axis] - ref.rates_frd[axis]
    assert response * sign * command > 0.0 and abs(response) > 0.05


def test_ailerons_act_symmetrically():
    model = FixedWing()
    model.set_state((0.0, 0.0, -50.0), (12.0, 0.0, 0.0), throttle=0.5)
    base = model.loads_frd()[3]  # the propeller torque
    left = model.loads_frd((-0.5, 0.0, 0.0))
    right = model.loads_frd((0.5, 0.0, 0.0))
    assert left[3] - base == pytest.approx(base - right[3], rel=0.05)
    assert left[2] == pytest.approx(right[2], rel=1e-9)


# --- ground -----------------------------------------------------------------------------------
def test_runway_takeoff_reaches_rotation_speed_and_climbs_with_up_elevator():
    model = FixedWing()
    model.reset((0.0, 0.0, 0.0), 0.5)
    speeds = []
    run(model, 0.2, 1.0, check=lambda m, k: speeds.append(math.hypot(*m.velocity_ned[:2])))
    assert model.on_ground, "left the ground below rotation speed with neutral elevator"
    assert all(b >= a for a, b in zip(speeds, speeds[1:], strict=False))
    while model.on_ground and math.hypot(*model.velocity_ned[:2]) < 8.0:
        model.step((1.0,), DT, (0.0, 0.0, 0.0))
    v_rot = math.hypot(*model.velocity_ned[:2])
    assert model.on_ground and v_rot >= 8.0
    heading = euler(model.q)[2]
    assert heading == pytest.approx(0.5, abs=1e-9)
    north, east = model.position_ned[:2]
    assert math.atan2(east, north) == pytest.approx(0.5, abs=1e-6), "rolled off the runway heading"
    airborne = []
    run(model, 1.0, 1.0, (0.0, 0.3, 0.0), check=lambda m, k: airborne.append(not m.on_ground))
    assert any(airborne) and not model.on_ground
    assert model.position_ned[2] < -3.0 and model.velocity_ned[2] < -2.0
    assert euler(model.q)[1] > math.radians(5.0)


def test_rolls_out_and_stops_on_the_runway():
    model = FixedWing()
    model.reset()
    run(model, 0.2, 1.0)
    v0 = model.velocity_ned[0]
    assert model.on_ground and 3.0 < v0 < 8.0
    run(model, 20.0, 0.0)
    assert model.on_ground and model.velocity_ned == (0.0, 0.0, 0.0)
    assert model.accel_ned == (0.0, 0.0, 0.0) and model.position_ned[1] == 0.0
    sf = model.specific_force_frd()
    assert sf == pytest.approx((0.0, 0.0, -G), abs=1e-9)


def test_lands_from_a_glide_wings_level_on_the_ground():
    model = FixedWing()
    model.set_state((0.0, 0.0, -3.0), (10.0, 0.0, 1.0), _attitude(math.radians(2.0), 0.0),
                    rates_frd=(0.3, 0.0, 0.0))
    run(model, 3.0, 0.0)
    assert model.on_ground and model.position_ned[2] == 0.0 and model.velocity_ned[2] == 0.0
    roll, pitch, _ = euler(model.q)
    assert abs(roll) < 1e-12 and 0.0 <= pitch <= math.radians(15.0)


# --- input and parameters ---------------------------------------------------------------------
def test_nan_motor_is_stopped_nan_servo_centred_and_out_of_range_clamped():
    def flown(motors, servos):
        m = FixedWing()
        m.set_state((0.0, 0.0, -50.0), (12.0, 0.0, 0.0), throttle=0.5)
        for _ in range(200):
            m.step(motors, DT, servos)
        return m.position_ned, m.velocity_ned, m.q, m.rates_frd

    assert flown((math.nan,), (math.nan,) * 3) == flown((0.0,), (0.0,) * 3) == flown((), ())
    assert flown((math.inf,), (math.inf, -math.inf, 7.0)) == flown((1.0,), (1.0, -1.0, 1.0))
    assert flown((-3.0,), (0.0,) * 8) == flown((0.0,), ())
    with pytest.raises(ValueError):
        FixedWing().set_state((0.0, 0.0, math.nan), (0.0, 0.0, 0.0))


def test_entry_builds_airframe_10041_physics_from_parameters():
    params = vehicle_parameters(SIHSIM_AIRPLANE)
    assert params["MAV_TYPE"] == 1 and params["SIH_MASS"] == pytest.approx(0.3)
    model = SIHSIM_AIRPLANE.create(params)
    assert isinstance(model, FixedWing) and model.hover_thrust is None
    assert model.config.inertia[0][2] == pytest.approx(0.00046)
    assert model.config.thruster.rpm_max == 13000.0 and model.config.thruster.diameter_inch == 8.0
    assert params["FW_T_CLMB_MAX"] == 8.0 and "SIH_T_MAX" not in SIHSIM_AIRPLANE.param_defaults
    params.set("SIH_MASS", 0.6)
    model.apply_params(params)
    assert model.config.mass_kg == pytest.approx(0.6)
    assert isa_density(0.0) == pytest.approx(1.2250, abs=2e-3)


def test_thinner_air_at_a_higher_origin_gives_less_lift():
    low, high = FixedWing(), FixedWing()
    high.set_origin_altitude(2000.0)
    for m in (low, high):
        m.set_state((0.0, 0.0, -50.0), (12.0, 0.0, 0.0))
    ratio = high.loads_frd()[2] / low.loads_frd()[2]
    assert ratio == pytest.approx(isa_density(2050.0) / isa_density(538.0), rel=1e-9)
    with pytest.raises(ValueError):
        high.set_origin_altitude(math.nan)
