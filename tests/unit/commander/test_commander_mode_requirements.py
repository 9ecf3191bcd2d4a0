from fcu.commander.mode_requirements import REQUIREMENTS, mode_prevents_arming, requirements_for
from fcu.msg.status import VEHICLE_TYPE_FIXED_WING, NavState


def test_every_nav_state_has_requirements():
    missing = [n.name for n in NavState if n not in REQUIREMENTS]
    assert missing == [], f"add mode requirements for {missing}"


def test_offboard_needs_signal_and_attitude_only():
    r = REQUIREMENTS[NavState.OFFBOARD]
    assert r.offboard_signal and r.attitude and r.angular_velocity
    assert not (r.local_position or r.global_position or r.manual_control)


def test_manual_modes_need_manual_control_auto_modes_do_not():
    for n in (NavState.MANUAL, NavState.STAB, NavState.ALTCTL, NavState.POSCTL, NavState.ACRO):
        assert REQUIREMENTS[n].manual_control, n
    for n in (NavState.AUTO_LOITER, NavState.AUTO_TAKEOFF, NavState.OFFBOARD, NavState.AUTO_RTL):
        assert not REQUIREMENTS[n].manual_control, n


def test_modes_preventing_arming():
    prevent = {n for n in NavState if mode_prevents_arming(n)}
    assert prevent == {
        NavState.AUTO_RTL,
        NavState.AUTO_LAND,
        NavState.DESCEND,
        NavState.TERMINATION,
        NavState.AUTO_FOLLOW_TARGET,
        NavState.AUTO_PRECLAND,
        NavState.ORBIT,
    }


def test_vehicle_type_variants_and_unknown_state():
    assert requirements_for(NavState.AUTO_LOITER, VEHICLE_TYPE_FIXED_WING).global_position_relaxed
    assert not requirements_for(NavState.AUTO_TAKEOFF, VEHICLE_TYPE_FIXED_WING).local_position
    assert requirements_for(99).not_possible
