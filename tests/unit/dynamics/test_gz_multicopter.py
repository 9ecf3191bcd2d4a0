"""The gz x500 model: values from PX4-gazebo-models, the gz motor model, PX4's gz output mapping."""

import math

import pytest

from fcu.control.mc.control_math import q_to_euler
from fcu.params import Parameters
from hil.dynamics.base import VehicleModel
from hil.dynamics.gz_multicopter import (
    X500_INERTIA,
    X500_MASS_KG,
    X500_ROTORS,
    GzEscMapping,
    GzMulticopter,
    x500_from_params,
)
from hil.dynamics.gz_params import PARAMS as GZ_PARAMS

DT = 0.0025
NAN = float("nan")


def hovering(z: float = -20.0) -> GzMulticopter:
    m = GzMulticopter()
    m.reset((0.0, 0.0, z))
    m.set_rotor_speeds([150.0 + 850.0 * m.hover_thrust] * 4)
    return m


def run(m: GzMulticopter, cmds, seconds: float) -> None:
    for _ in range(round(seconds / DT)):
        m.step(cmds, DT)


def test_x500_body_is_base_link_plus_rotor_links():
    assert X500_MASS_KG == pytest.approx(2.0 + 4 * 0.016076923076923075)
    assert X500_INERTIA[0] == pytest.approx(X500_INERTIA[1])
    assert X500_INERTIA == pytest.approx((0.02389, 0.02389, 0.04400), abs=2e-5)
    # motorNumber order = PX4 motor order: FR ccw, RL ccw, FL cw, RR cw; rotors above the CoM
    assert [(math.copysign(1, r.position_frd[0]), math.copysign(1, r.position_frd[1]), r.turning)
            for r in X500_ROTORS] == [(1, 1, 1), (-1, -1, 1), (1, -1, -1), (-1, 1, -1)]
    assert all(r.position_frd[2] == pytest.approx(-0.0581, abs=1e-4) for r in X500_ROTORS)


def test_is_a_vehicle_model_with_its_hover_thrust():
    m = GzMulticopter()
    assert isinstance(m, VehicleModel)
    assert m.vehicle_type == "multicopter"
    w = math.sqrt(X500_MASS_KG * 9.8 / (4 * 8.54858e-06))
    assert m.hover_thrust == pytest.approx((w - 150.0) / 850.0)
    assert 0.72 < m.hover_thrust < 0.74


def test_hovers_in_place_at_its_hover_thrust():
    m = hovering()
    run(m, [m.hover_thrust] * 4, 5.0)
    assert m.position_ned == pytest.approx((0.0, 0.0, -20.0), abs=1e-6)
    assert max(abs(r) for r in m.rates_frd) < 1e-9
    assert m.specific_force_frd() == pytest.approx((0.0, 0.0, -9.8), abs=1e-6)


def test_esc_mapping_is_pxs_gz_output_mapping():
    e = GzEscMapping()
    assert e.reference(0, [0.0]) == 150.0
    assert e.reference(0, [1.0]) == 1000.0
    assert e.reference(0, [0.5]) == 575.0
    assert e.reference(0, [2.0]) == 1000.0
    for stopped in ([NAN], [-0.5], []):
        assert e.reference(0, stopped) == 0.0  # SIM_GZ_EC_DIS1
    swapped = GzEscMapping(functions=(102, 101, 0, 0))
    assert swapped.reference(0, [0.0, 1.0]) == 1000.0 and swapped.reference(1, [0.0, 1.0]) == 150.0
    assert swapped.reference(2, [1.0, 1.0, 1.0]) == 0.0


def test_rotor_speed_is_first_order_with_gz_time_constants():
    m = GzMulticopter()
    m.step([0.0] * 4, 1.0)
    assert m.rotor_speeds_radps == pytest.approx((150.0,) * 4)
    run(m, [1.0] * 4, 0.0125)  # τ_up: 63.2 % of the way
    assert m.rotor_speeds_radps[0] == pytest.approx(150.0 + 850.0 * (1 - math.exp(-1)), rel=1e-9)
    w0 = m.rotor_speeds_radps[0]
    run(m, [], 0.025)  # τ_down towards the disarmed value 0
    assert m.rotor_speeds_radps[0] == pytest.approx(w0 * math.exp(-1), rel=1e-9)


def test_idle_and_disarmed_rotors_keep_it_on_the_ground():
    m = GzMulticopter()
    run(m, [0.0] * 4, 2.0)
    assert m.on_ground and m.position_ned == (0.0, 0.0, 0.0) and m.accel_ned == (0.0, 0.0, 0.0)
    run(m, [1.0] * 4, 1.0)
    assert not m.on_ground and m.position_ned[2] < -0.5


def test_moments_follow_px4_conventions():
    h = GzMulticopter().hover_thrust
    m = hovering()
    run(m, [h + 0.02, h + 0.02, h - 0.02, h - 0.02], 0.2)  # CCW rotors faster → nose right
    assert m.rates_frd[2] > 0.02
    m = hovering()
    run(m, [h - 0.02, h + 0.02, h + 0.02, h - 0.02], 0.2)  # left rotors faster → roll right
    assert m.rates_frd[0] > 0.1
    m = hovering()
    run(m, [h - 0.02, h + 0.02, h - 0.02, h + 0.02], 0.2)  # rear rotors faster → nose down
    assert m.rates_frd[1] < -0.1


def test_rotor_drag_is_the_only_drag():
    m = hovering()
    m.velocity_ned = (5.0, 0.0, 0.0)
    w = 150.0 + 850.0 * m.hover_thrust
    m.step([m.hover_thrust] * 4, DT)
    assert m.accel_ned[0] == pytest.approx(-4 * w * 8.06428e-05 * 5.0 / X500_MASS_KG, rel=1e-6)
    assert m.rates_frd[1] > 0.0  # drag on rotors above the CoM pitches the nose up
    m = GzMulticopter()
    m.reset((0.0, 0.0, -100.0))
    m.velocity_ned = (5.0, 0.0, 0.0)
    m.step([], DT)  # rotors stopped: free fall, no body drag (empty <velocity_decay/>)
    assert m.accel_ned == (0.0, 0.0, 9.8)
    assert m.specific_force_frd() == pytest.approx((0.0, 0.0, 0.0))


def test_any_command_gives_a_finite_state():
    m = GzMulticopter()
    for cmds in ([NAN] * 4, [math.inf, -math.inf, 1e30, -1e30], [0.3], [1.0] * 12):
        run(m, cmds, 0.5)
        assert all(math.isfinite(v) for v in (*m.position_ned, *m.velocity_ned, *m.q, *m.rates_frd))


def test_deterministic_and_reset():
    a, b = hovering(), hovering()
    for m in (a, b):
        run(m, [0.8, 0.7, 0.75, 0.72], 1.0)
    assert a.position_ned == b.position_ned and a.q == b.q
    a.reset((1.0, 2.0, 0.0), yaw=0.5)
    assert a.on_ground and a.rotor_speeds_radps == (0.0,) * 4 and a.q[3] == pytest.approx(math.sin(0.25))
    with pytest.raises(ValueError):
        a.step([0.5] * 4, -1.0)


def test_esc_parameters_come_from_the_store():
    params = Parameters(list(GZ_PARAMS))
    m = x500_from_params(params)  # PX4 defaults: no function, MIN 0
    assert m.config.esc.functions[:4] == (0, 0, 0, 0)
    for n in range(1, 5):
        params.set(f"SIM_GZ_EC_FUNC{n}", 100 + n)
        params.set(f"SIM_GZ_EC_MIN{n}", 150)
    m.apply_params(params)
    e = m.config.esc
    assert (e.functions[:4], e.minimum[:4], e.maximum[:4], e.disarmed[:4]) == (
        (101, 102, 103, 104), (150.0,) * 4, (1000.0,) * 4, (0.0,) * 4)
    assert e.functions[4:] == (0,) * 4
    assert x500_from_params().config.esc == GzEscMapping()


def roll_pitch(m: GzMulticopter) -> tuple[float, float]:
    roll, pitch, _ = q_to_euler(m.q)
    return roll, pitch


def test_on_the_ground_friction_stops_a_slide_at_mu_g():
    m = GzMulticopter()
    m.velocity_ned = (2.0, 0.0, 0.0)
    run(m, [], 0.1)  # rotors stopped: the whole weight on the skids, μ = 1 (SDF default)
    assert m.on_ground and m.velocity_ned[0] == pytest.approx(2.0 - 9.8 * 0.1, abs=1e-9)
    assert m.accel_ned[0] == pytest.approx(-9.8)
    run(m, [], 0.5)
    assert m.velocity_ned == (0.0, 0.0, 0.0)
    assert m.position_ned[0] == pytest.approx(2.0**2 / (2 * 9.8), abs=0.01)
    run(m, [], 0.5)  # stays stopped
    assert m.velocity_ned == (0.0, 0.0, 0.0) and m.accel_ned == (0.0, 0.0, 0.0)


def test_near_hover_thrust_on_the_ground_pivots_on_a_skid_and_slides():
    """Thrust a little under the weight leaves the skids almost unloaded: a pitch command the
    ground cannot hold tilts the x500 and its thrust drags it along (gz does the same; the old
    'pinned level' ground kept it in place, the controller saturated and it never moved)."""
    h = GzMulticopter().hover_thrust
    m = GzMulticopter()
    cmds = [h - 0.06, h, h - 0.06, h]  # front rotors (1, 3) slower: nose down, total thrust below weight
    m.set_rotor_speeds([150.0 + 850.0 * c for c in cmds])
    run(m, cmds, 0.3)
    _, pitch = roll_pitch(m)
    assert m.on_ground and pitch < -0.1
    run(m, cmds, 0.3)
    assert m.on_ground and m.velocity_ned[0] > 0.1  # tilted thrust pulls it forward against μN


def test_idle_rotor_moments_do_not_tilt_it_and_a_tilt_settles_level():
    m = GzMulticopter()
    run(m, [0.0, 0.1, 0.1, 0.0], 1.0)  # small differential at idle: the weight holds it level
    assert m.q == (1.0, 0.0, 0.0, 0.0) and m.rates_frd == (0.0, 0.0, 0.0)
    m.q = (math.cos(0.1), math.sin(0.1), 0.0, 0.0)  # 11° roll, on the ground, rotors stopped
    run(m, [], 1.0)
    assert roll_pitch(m) == (0.0, 0.0) and m.rates_frd[:2] == (0.0, 0.0)
