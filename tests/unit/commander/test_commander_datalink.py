"""GCS link state from telemetry_status (PX4 Commander::dataLinkCheck) and the NAV_DLL_ACT failsafe."""

from __future__ import annotations

from fcu.commander.datalink import LOST_TEXT, REGAINED_TEXT, GcsLinkMonitor
from fcu.msg import NavState
from fcu.msg import topics as t
from fcu.msg.commands import Severity
from fcu.msg.telemetry import TelemetryStatus


def tel(ts_us: int, gcs: bool = True) -> TelemetryStatus:
    return TelemetryStatus(timestamp_us=ts_us, heartbeat_type_gcs=gcs)


def test_monitor_starts_lost_and_never_times_out_before_a_gcs():
    m = GcsLinkMonitor()
    assert m.lost
    assert not m.update(100_000_000, 5.0) and m.lost and m.texts == []
    assert m.on_telemetry([tel(1, gcs=False)]) is False and m.lost


def test_monitor_loss_after_com_dl_loss_t_and_regain_texts():
    m = GcsLinkMonitor()
    assert m.on_telemetry([tel(1_000_000)]) and not m.lost
    assert m.texts == []  # first connection: no "regained"
    assert m.deadline_us(5.0) == 6_000_001
    assert not m.update(6_000_000, 5.0)
    assert m.update(6_000_001, 5.0) and m.lost and m.lost_counter == 1
    assert m.texts == [(LOST_TEXT, Severity.INFO)]
    assert m.on_telemetry([tel(7_000_000)]) and not m.lost
    assert m.texts[-1] == (REGAINED_TEXT, Severity.INFO)


def publish_gcs(rig, gcs: bool = True) -> None:
    rig.bus.publish(t.telemetry_status, tel(rig.now_us, gcs))


def test_nav_dll_act_rtl_after_loss_in_flight(make_rig):
    r = make_rig(NAV_DLL_ACT=2, COM_DL_LOSS_T=5, COM_FAIL_ACT_T=0.0)
    publish_gcs(r)
    r.step()
    assert r.arm() == 0
    r.set_landed(False)
    r.run_s(1.0)
    publish_gcs(r)
    t_last = r.now_us
    r.run_s(4.9)
    assert r.status.nav_state == NavState.AUTO_LOITER and not r.status.gcs_connection_lost
    r.run_s(0.2)
    assert r.status.gcs_connection_lost and r.status.nav_state == NavState.AUTO_RTL
    assert r.now_us - t_last <= 5_200_000
    assert LOST_TEXT in r.text_list() and "Failsafe activated" in r.text_list()


def test_nav_dll_act_hold_delay_then_land(make_rig):
    r = make_rig(NAV_DLL_ACT=3, COM_DL_LOSS_T=5, COM_FAIL_ACT_T=1.0)
    publish_gcs(r)
    r.step()
    assert r.arm() == 0
    r.set_landed(False)
    r.run_s(5.2)
    assert r.status.nav_state == NavState.AUTO_LOITER and r.status.failsafe
    assert "Failsafe activated: entering Hold for 1 seconds" in r.text_list()
    r.run_s(1.0)
    assert r.status.nav_state == NavState.AUTO_LAND


def test_no_gcs_blocks_arming_only_with_nav_dll_act(make_rig):
    assert make_rig(NAV_DLL_ACT=2).arm() == 1
    r = make_rig(NAV_DLL_ACT=2)
    publish_gcs(r)
    r.step()
    assert r.arm() == 0
    assert make_rig().arm() == 0
