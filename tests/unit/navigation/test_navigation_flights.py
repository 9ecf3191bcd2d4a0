from fcu.msg import NavState
from fcu.navigation.tasks import RtlPhase


def test_takeoff_climbs_to_mis_takeoff_alt_then_hold(sim):
    sim.command(400, 1.0, 0.0)
    sim.command(22)
    sim.run_s(0.1)
    assert sim.status.nav_state == NavState.AUTO_TAKEOFF
    sim.run_s(10, until=lambda s: s.status.nav_state == NavState.AUTO_LOITER)
    assert sim.status.nav_state == NavState.AUTO_LOITER
    assert 1.7 <= sim.alt <= 2.6
    assert sim.max_climb_rate <= 1.5 * 1.2 + 0.3
    assert "Takeoff detected" in sim.texts
    sim.run_s(3)
    assert abs(sim.alt - 2.5) < 0.1  # Hold keeps the takeoff altitude (the setpoint, not where it switched)


def test_takeoff_with_param7_altitude(sim):
    sim.command(400, 1.0, 0.0)
    sim.command(22, *[float("nan")] * 6, 410.0)
    sim.run_s(15, until=lambda s: s.status.nav_state == NavState.AUTO_LOITER)
    sim.run_s(3)
    assert abs(sim.alt - 10.0) < 0.2


def test_land_descends_and_auto_disarms(sim):
    sim.command(400, 1.0, 0.0)
    sim.command(22, *[float("nan")] * 6, 410.0)
    sim.run_s(15, until=lambda s: s.status.nav_state == NavState.AUTO_LOITER)
    sim.command(21)
    sim.run_s(1)
    assert sim.status.nav_state == NavState.AUTO_LAND
    assert 0.6 <= sim.vel[2] <= 1.5
    sim.run_s(30, until=lambda s: not s.status.armed)
    assert not sim.status.armed and "Disarmed by landing" in sim.texts


def test_rtl_sequence(sim):
    sim.params.set("RTL_RETURN_ALT", 15.0)
    sim.params.set("RTL_DESCEND_ALT", 8.0)
    sim.params.set("RTL_LAND_DELAY", 1.0)
    sim.command(400, 1.0, 0.0)
    sim.command(22, *[float("nan")] * 6, 405.0)
    sim.run_s(15, until=lambda s: s.status.nav_state == NavState.AUTO_LOITER)
    sim.command(192, -1.0, 1.0, float("nan"), float("nan"), 47.0 + 40.0 / 111195.0, 8.0, 405.0)
    sim.run_s(15)
    assert abs(sim.pos[0] - 40.0) < 1.5
    sim.command(20)
    sim.run_s(0.2)
    assert sim.status.nav_state == NavState.AUTO_RTL
    rtl = sim.fmm.tasks[NavState.AUTO_RTL]
    seen = []
    max_alt = 0.0

    def watch(s):
        nonlocal max_alt
        max_alt = max(max_alt, s.alt)
        if not seen or seen[-1] != rtl.phase:
            seen.append(rtl.phase)
        return not s.status.armed

    sim.run_s(90, until=watch)
    assert seen == [RtlPhase.CLIMB, RtlPhase.RETURN, RtlPhase.DESCEND, RtlPhase.LOITER, RtlPhase.LAND]
    assert 14.0 <= max_alt <= 15.5
    assert abs(sim.pos[0]) < 1.0 and not sim.status.armed
    assert any(x.startswith("RTL: start return at 415 m (15 m above destination)") for x in sim.texts)
    assert "RTL: land at destination" in sim.texts
