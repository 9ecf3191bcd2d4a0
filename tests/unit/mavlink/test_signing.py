"""MAVLink 2 signing: PX4's MAV_SIGN_CFG, SETUP_SIGNING on secure links, the key file, signed
output through the hand-written encoder, and incoming checks in the C library's order (the
signature before the timestamp), each refusal counted."""

from __future__ import annotations

import os
import random
import stat

import pytest
from pymavlink.dialects.v20 import common as mavlink2

from fcu.mavlink.signing import KEY_FILE, load_key, timestamp_of_unix
from fcu.mavlink.wire import sign_frame
from tests.unit.mavlink.signing_harness import (
    BASE_TS,
    KEY,
    OTHER_KEY,
    PTY,
    UDP,
    SigningRig,
    frame,
    peer_mav,
)


@pytest.fixture
def rig(tmp_path):
    r = SigningRig(tmp_path)
    yield r
    r.close()


def decode_all(data: bytes, key: bytes | None) -> list[mavlink2.MAVLink_message]:
    mav = peer_mav()
    if key is not None:
        mav.signing.secret_key = key
    return [m for m in (mav.parse_buffer(data) or [])]


def is_signed(m: mavlink2.MAVLink_message) -> bool:
    return bool(m.get_header().incompat_flags & 0x01) and len(m.get_msgbuf()) == m.get_header().mlen + 25


def test_signed_frame_matches_pymavlink_byte_for_byte():
    mav = peer_mav()
    msg = mav.attitude_encode(123, 0.1, -0.2, 0.3, 0.0, 0.5, -0.25)
    unsigned = frame(peer_mav(), msg)
    signer = peer_mav(KEY, link_id=7, ts=BASE_TS + 5)
    assert sign_frame(unsigned, KEY, 7, BASE_TS + 5) == frame(signer, msg)


def test_sign_frame_leaves_unsignable_frames_alone():
    assert sign_frame(b"\xfe\x09" + bytes(15), KEY, 0, 1) == b"\xfe\x09" + bytes(15)
    assert sign_frame(b"\xfd", KEY, 0, 1) == b"\xfd"


def test_setup_signing_on_a_serial_link_installs_and_stores_the_key(rig, tmp_path):
    rig.install_key()
    assert "MAVLink signing key accepted" in rig.statustexts()
    path = tmp_path / KEY_FILE
    assert load_key(path) == (KEY, BASE_TS)
    assert stat.S_IMODE(path.stat().st_mode) == 0o600
    assert stat.S_IMODE(path.parent.stat().st_mode) == 0o700
    assert len(path.read_bytes()) == 40
    assert rig.signing.stats.setup_accepted == 1


def test_setup_signing_over_udp_is_refused(rig, tmp_path):
    mav = peer_mav()
    rig.feed(UDP, frame(mav, mav.setup_signing_encode(1, 1, list(KEY), BASE_TS)))
    assert rig.signing.stats.setup_rejected == 1
    assert rig.signing.key is None
    assert not (tmp_path / KEY_FILE).exists()
    assert any("only accepted on USB" in t for t in rig.statustexts())


def test_setup_signing_for_another_system_is_ignored(rig):
    mav = peer_mav()
    rig.feed(PTY, frame(mav, mav.setup_signing_encode(42, 1, list(KEY), BASE_TS)))
    assert rig.signing.key is None and rig.signing.stats.setup_accepted == 0


def test_every_outgoing_frame_is_signed_with_increasing_timestamps(rig):
    rig.install_key()
    rig.read_udp()
    rig.tick(800)
    data = rig.read_udp()
    msgs = decode_all(data, None)
    assert len(msgs) >= 4
    assert all(is_signed(m) for m in msgs), [m.get_type() for m in msgs if not is_signed(m)]
    stamps = [int.from_bytes(bytes(m.get_msgbuf())[-12:-6], "little") for m in msgs]
    assert stamps == sorted(stamps) and len(set(stamps)) == len(stamps)
    assert stamps[0] >= BASE_TS
    checker = peer_mav()
    checker.signing.secret_key = KEY
    good = [m for m in checker.parse_buffer(data) or [] if m.get_type() != "BAD_DATA"]
    assert len(good) == len(msgs)
    assert rig.signing.stats.signed_out >= len(msgs)


def test_sign_cfg_0_signs_nothing_and_accepts_everything(tmp_path):
    rig = SigningRig(tmp_path, sign_cfg=0)
    try:
        rig.install_key()
        assert any("not in use" in t for t in rig.statustexts())
        rig.read_udp()
        rig.tick(400)
        assert not any(is_signed(m) for m in decode_all(rig.read_udp(), None))
        rig.feed(UDP, rig.command(peer_mav()))
        assert len(rig.commands) == 1
    finally:
        rig.close()


def test_sign_cfg_1_unsigned_accepted_on_serial_only(rig):
    rig.install_key()
    rig.feed(PTY, rig.command(peer_mav()))
    rig.feed(UDP, rig.command(peer_mav()))
    assert len(rig.commands) == 1
    s = rig.signing.stats
    assert s.unsigned_accepted >= 1 and s.unsigned_rejected == 1
    assert rig.links[UDP].stats.rx_bad_signature == 1


def test_sign_cfg_2_unsigned_refused_everywhere_but_the_allowlist(tmp_path):
    rig = SigningRig(tmp_path, sign_cfg=1)
    try:
        rig.install_key()
        rig.params.set("MAV_SIGN_CFG", 2)
        rig.tick()
        mav = peer_mav()
        rig.feed(PTY, rig.command(mav))
        assert rig.commands == [] and rig.links[PTY].stats.rx_bad_signature == 1
        seen = []
        rig.ep.receiver.add_handler("RADIO_STATUS", lambda link, msg, now: seen.append(msg))
        rig.feed(UDP, frame(mav, mav.radio_status_encode(200, 180, 90, 50, 40, 0, 0)))
        assert len(seen) == 1
        signed = peer_mav(KEY)
        rig.feed(UDP, rig.command(signed))
        assert len(rig.commands) == 1
    finally:
        rig.close()


def test_bad_frames_are_dropped_counted_and_never_lock_the_sender_out(rig):
    rig.install_key()
    real = peer_mav(KEY, link_id=3, ts=BASE_TS + 100)
    s = rig.signing.stats

    first = rig.command(real, 1.0)
    rig.feed(UDP, first)
    assert len(rig.commands) == 1 and s.accepted == 1

    rig.feed(UDP, first)                                    # replayed
    assert len(rig.commands) == 1 and s.replayed == 1

    wrong = peer_mav(OTHER_KEY, link_id=3, ts=BASE_TS + 10**9)
    rig.feed(UDP, rig.command(wrong, 2.0))                  # forged, future timestamp
    assert len(rig.commands) == 1 and s.bad_signature == 1

    forged = bytearray(rig.command(peer_mav(KEY, link_id=3, ts=BASE_TS + 10**10), 3.0))
    forged[-1] ^= 0xFF                                      # right key, broken signature
    rig.feed(UDP, bytes(forged))
    assert len(rig.commands) == 1 and s.bad_signature == 2

    tampered = bytearray(rig.command(real, 4.0))
    tampered[14] ^= 0x01                                    # payload changed, CRC kept valid
    body = bytes(tampered[1:-15])
    from fastcrc.crc16 import mcrf4xx
    crc = mcrf4xx(bytes((mavlink2.MAVLink_command_long_message.crc_extra,)), mcrf4xx(body, 0xFFFF))
    tampered[-15:-13] = crc.to_bytes(2, "little")
    rig.feed(UDP, bytes(tampered))
    assert len(rig.commands) == 1 and s.bad_signature == 3

    rig.feed(UDP, rig.command(real, 5.0))                   # the real sender still gets in
    assert [c.param1 for c in rig.commands] == [1.0, 5.0]
    assert rig.links[UDP].stats.rx_bad_signature == 4
    assert s.accepted == 2


def test_a_stale_new_stream_is_refused(rig):
    rig.install_key()
    old = peer_mav(KEY, link_id=9, ts=BASE_TS - 7_000_000)
    rig.feed(UDP, rig.command(old))
    assert rig.commands == [] and rig.signing.stats.stale == 1
    recent = peer_mav(KEY, link_id=9, ts=BASE_TS - 1_000_000)
    rig.feed(UDP, rig.command(recent))
    assert len(rig.commands) == 1


def test_streams_are_separate_per_link_id_sysid_compid(rig):
    rig.install_key()
    a = peer_mav(KEY, link_id=1, ts=BASE_TS + 1000)
    b = peer_mav(KEY, link_id=2, ts=BASE_TS + 10)
    c = peer_mav(KEY, link_id=1, ts=BASE_TS + 10, sysid=254)
    for mav in (a, b, c):
        rig.feed(UDP, rig.command(mav))
    assert len(rig.commands) == 3


def test_key_survives_restart_and_timestamp_moves_on(tmp_path):
    rig = SigningRig(tmp_path)
    rig.install_key()
    rig.tick(400)
    rig.close()
    _, stored_ts = load_key(tmp_path / KEY_FILE)
    assert stored_ts > BASE_TS
    again = SigningRig(tmp_path)
    try:
        assert again.signing.key == KEY
        again.feed(UDP, again.command(peer_mav()))
        assert again.commands == []
        again.feed(UDP, again.command(peer_mav(KEY, ts=BASE_TS + 10**6)))
        assert len(again.commands) == 1
        again.read_udp()
        again.tick(400)
        msgs = decode_all(again.read_udp(), None)
        assert msgs and all(is_signed(m) for m in msgs)
    finally:
        again.close()


def test_blank_key_disables_signing(rig, tmp_path):
    rig.install_key()
    rig.statustexts()
    rig.feed(PTY, frame(peer_mav(KEY), peer_mav().setup_signing_encode(1, 1, [0] * 32, 0)))
    assert "MAVLink signing disabled" in rig.statustexts()
    assert rig.signing.key is None and load_key(tmp_path / KEY_FILE) is None
    rig.feed(UDP, rig.command(peer_mav()))
    assert len(rig.commands) == 1


def test_timestamp_of_unix():
    assert timestamp_of_unix(1420070400) == 0
    assert timestamp_of_unix(1420070401.5) == 150_000


def fuzz_signed_link(rig: SigningRig, n_frames: int, seed: int = 11) -> None:
    """``n_frames`` frames on the insecure link of a signed rig: genuine signed commands mixed
    with mutated, unsigned, wrong-key and random ones. Only genuine commands may get through."""
    rng = random.Random(seed)
    real = peer_mav(KEY, link_id=4, ts=BASE_TS + 1)
    wrong = peer_mav(OTHER_KEY, link_id=4, ts=BASE_TS + 10**9)
    plain = peer_mav()
    receiver, link = rig.ep.receiver, rig.links[UDP]
    genuine = 0
    batch: list[bytes] = []
    for _ in range(n_frames):
        kind = rng.randrange(8)
        if kind == 0:
            batch.append(rig.command(real, 1.0))
            genuine += 1
            continue
        if kind == 1:
            data = rig.command(wrong, -1.0)
        elif kind == 2:
            data = rig.command(plain, -2.0)
        elif kind == 3:
            data = bytes(rng.getrandbits(8) for _ in range(rng.randrange(1, 60)))
        else:
            buf = bytearray(rig.command(real, -3.0))
            for pos in rng.sample(range(len(buf)), rng.randrange(1, 4)):
                buf[pos] ^= 1 << rng.randrange(8)
            data = bytes(buf)
        batch.append(data)
        if len(batch) >= 64:
            receiver.feed(link, b"".join(batch), rig.now_us)
            batch.clear()
            rig.now_us += 2500
    receiver.feed(link, b"".join(batch), rig.now_us)
    receiver._reset_parser(link.mav)
    assert all(c.param1 == 1.0 for c in rig.commands)
    assert 0 < len(rig.commands) <= genuine
    before = len(rig.commands)
    rig.feed(UDP, rig.command(real, 1.0))
    assert len(rig.commands) == before + 1, "the real sender was locked out"
    s = rig.signing.stats
    assert s.bad_signature + s.unsigned_rejected + s.replayed > 0


def test_fuzz_1e5_frames_on_a_signed_link(rig):
    rig.install_key()
    fuzz_signed_link(rig, 100_000)


@pytest.mark.slow
def test_fuzz_1e6_frames_on_a_signed_link(tmp_path):
    rig = SigningRig(tmp_path)
    try:
        rig.install_key()
        fuzz_signed_link(rig, 1_000_000, seed=12)
    finally:
        rig.close()


def test_key_file_is_ignored_when_short_or_blank(tmp_path):
    p = tmp_path / "k.bin"
    p.write_bytes(b"\x01" * 10)
    assert load_key(p) is None
    p.write_bytes(bytes(40))
    assert load_key(p) is None
    os.chmod(p, 0o600)
