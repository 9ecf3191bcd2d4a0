from fcu.commander.auto_disarm import AutoDisarm
from fcu.msg import ArmDisarmReason


def _disarm_time(rig, limit_s):
    start = rig.now_us
    while rig.now_us - start < limit_s * 1e6:
        rig.step()
        if not rig.status.armed:
            return (rig.now_us - start) / 1e6
    return None


def test_no_takeoff_disarms_after_com_disarm_prflt(rig):
    rig.arm()
    t = _disarm_time(rig, 12)
    assert t is not None and 9.95 <= t <= 10.1
    assert rig.text_list()[-1] == "Disarmed by auto preflight disarming"
    assert rig.status.latest_disarming_reason == ArmDisarmReason.AUTO_DISARM_PREFLIGHT


def test_landed_two_seconds_after_takeoff_disarms(rig):
    rig.arm()
    rig.set_landed(False)
    rig.run_s(15)  # flying: no preflight disarm once a takeoff was seen
    assert rig.status.armed
    rig.set_landed(True)
    t = _disarm_time(rig, 3)
    assert t is not None and 1.95 <= t <= 2.1
    assert rig.text_list()[-1] == "Disarmed by landing"


def test_negative_params_disable_auto_disarm(make_rig):
    r = make_rig(COM_DISARM_PRFLT=-1.0, COM_DISARM_LAND=-1.0)
    r.arm()
    r.run_s(12)
    assert r.status.armed


def test_auto_disarm_pure():
    a = AutoDisarm()
    assert a.update(0, True, True, False, 2.0, 10.0) is None
    assert a.update(9_990_000, True, True, False, 2.0, 10.0) is None
    assert a.update(10_000_000, True, True, False, 2.0, 10.0) == (
        ArmDisarmReason.AUTO_DISARM_PREFLIGHT,
        False,
    )
    assert a.update(10_000_000, False, True, False, 2.0, 10.0) is None
