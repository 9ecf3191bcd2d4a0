"""PX4 SIH's airplane (hil.dynamics.fixedwing): trim, stall, control-surface signs in PX4's
convention, the runway takeoff, ground handling and bad input."""

import math

import pytest

from fcu.control.fw.params import PARAMS as FW_PARAMS
from hil.dynamics.fixedwing import (
    SIHSIM_AIRPLANE,
    FixedWing,
    FixedWingConfig,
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


def level_residual(model, speed, pitch, elevator, throttle):
    """(force along the path, vertical force incl. weight, pitching moment) in level flight
    at ``speed`` m/s with body pitch = angle of attack ``pitch``."""
    model.set_state((0.0, 0.0, -50.0), (speed, 0.0, 0.0), _attitude(pitch, 0.0), throttle=throttle)
    fx, _, fz, _, my, _ = model.loads_frd((0.0, elevator, 0.0))
    c, s = math.cos(pitch), math.sin(pitch)
    return (c * fx + s * fz, -s * fx + c * fz + model.config.mass_kg * G, my)


def solve3(a, b):
    m = [row[:] + [v] for row, v in zip(a, b, strict=True)]
    for i in range(3):
        p = max(range(i, 3), key=lambda r: abs(m[r][i]))
        m[i], m[p] = m[p], m[i]
        for r in range(3):
            if r != i:
                f = m[r][i] / m[i][i]
                m[r] = [x - f * y for x, y in zip(m[r], m[i], strict=True)]
    return [m[i][3] / m[i][i] for i in range(3)]


def trim(speed):
    """(pitch rad, elevator, throttle) of unaccelerated level flight, by Newton's method; the
    throttle is not clamped here so an impossible trim shows as a value above 1."""
    model = FixedWing()
    x = [0.0, 0.0, 0.5]
    for _ in range(25):
        r = level_residual(model, speed, *x)
        cols = []
        for k in range(3):
            xp = list(x)
            xp[k] += 1e-6
            cols.append([(a - b) / 1e-6 for a, b in zip(level_residual(model, speed, *xp), r, strict=True)])
        jac = [[cols[k][i] for k in range(3)] for i in range(3)]
        x = [a + d for a, d in zip(x, solve3(jac, [-v for v in r]), strict=True)]
    return x


def thrust_free_trim(speed):
    """Trim with the throttle allowed above 1 (thrust scaled past SIH_T_MAX, slipstream too):
    how much throttle level flight would need."""
    big = FixedWing(FixedWingConfig(thrust_max_n=12.0))
    x = [0.0, 0.0, 0.25]
    for _ in range(25):
        r = level_residual(big, speed, *x)
        cols = []
        for k in range(3):
            xp = list(x)
            xp[k] += 1e-6
            cols.append([(a - b) / 1e-6 for a, b in zip(level_residual(big, speed, *xp), r, strict=True)])
        jac = [[cols[k][i] for k in range(3)] for i in range(3)]
        x = [a + d for a, d in zip(x, solve3(jac, [-v for v in r]), strict=True)]
    return x[2] * 2.0


def run(model, seconds, throttle, servos=(0.0, 0.0, 0.0), check=None):
    for k in range(round(seconds / DT)):
        model.step((throttle,), DT, servos)
        if check is not None:
            check(model, k)


# --- trim -------------------------------------------------------------------------------------
@pytest.mark.parametrize("speed", [FW_DEFAULTS["FW_AIRSPD_MIN"], 12.0])
def test_trimmed_level_flight_exists_and_lift_equals_weight(speed):
    pitch, elevator, throttle = trim(speed)
    model = FixedWing()
    assert max(map(abs, level_residual(model, speed, pitch, elevator, throttle))) < 1e-6
    assert 0.0 < throttle < 1.0 and abs(elevator) < 0.5 and abs(math.degrees(pitch)) < 5.0
    model.set_state((0.0, 0.0, -50.0), (speed, 0.0, 0.0), _attitude(pitch, 0.0), throttle=throttle)
    fx, _, fz, _, _, _ = model.loads_frd((0.0, elevator, 0.0))
    lift = -fz * math.cos(pitch) + fx * math.sin(pitch)
    assert lift == pytest.approx(0.3 * G, rel=1e-6)
    # held for 2 s the trimmed controls keep the airplane near its altitude and speed
    run(model, 2.0, throttle, (0.0, elevator, 0.0))
    assert abs(model.position_ned[2] + 50.0) < 1.0
    assert abs(math.hypot(*model.velocity_ned) - speed) < 1.0
    assert max(map(abs, model.rates_frd)) < 0.2


def test_at_px4_trim_airspeed_level_flight_needs_more_than_full_throttle():
    # SIH_KDV 0.2 and the slipstream drag on tail and fin: documented limit of SIH's airplane
    assert FW_DEFAULTS["FW_AIRSPD_TRIM"] == 15.0
    assert 0.80 < trim(12.0)[2] < 0.82
    assert thrust_free_trim(FW_DEFAULTS["FW_AIRSPD_TRIM"]) > 1.05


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
    left = model.loads_frd((-0.5, 0.0, 0.0))
    right = model.loads_frd((0.5, 0.0, 0.0))
    assert left[3] == pytest.approx(-right[3], rel=0.05)
    assert left[2] == pytest.approx(right[2], rel=1e-9)


# --- ground -----------------------------------------------------------------------------------
def test_runway_takeoff_reaches_rotation_speed_and_climbs_with_up_elevator():
    model = FixedWing()
    model.reset((0.0, 0.0, 0.0), 0.5)
    speeds = []
    run(model, 0.4, 1.0, check=lambda m, k: speeds.append(math.hypot(*m.velocity_ned[:2])))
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
    run(model, 0.3, 1.0)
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
    assert model.config.inertia[0][2] == pytest.approx(0.00046) and model.config.thrust_max_n == 6.0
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
