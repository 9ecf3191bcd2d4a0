"""SBUS parser/encoder: PX4 scaling, flags, framing, resynchronisation, fuzz."""

from __future__ import annotations

import random

import pytest

from drivers.rc import sbus

REF_FRAME = bytes.fromhex("0f ac 00 df c4 c1 07 3e f0 81 0f 7c e0 03 1f f8 c0 07 3e f0 81 0f 7c 05 00")


@pytest.mark.parametrize(("raw", "us"), [(172, 982), (992, 1494), (1811, 2006), (200, 999), (1800, 1999),
                                         (0, 874), (2047, 2153)])
def test_px4_scaling(raw: int, us: int) -> None:
    assert sbus.raw_to_us(raw) == us


def test_inverse_scaling_roundtrip() -> None:
    for us in range(sbus.raw_to_us(0), sbus.raw_to_us(2047) + 1):
        assert sbus.raw_to_us(sbus.us_to_raw(us)) == us


def test_reference_frame_decodes_and_encodes() -> None:
    raw = [172, 992, 1811] + [992] * 13
    assert sbus.encode_frame(raw, ch17=True, frame_lost=True) == REF_FRAME
    (f,) = sbus.SbusParser().feed(REF_FRAME)
    assert f.raw == tuple(raw)
    assert f.channels_us[:3] == (982, 1494, 2006)
    assert f.channels_us[16:] == (1998, 998)
    assert f.frame_lost and not f.failsafe


def test_failsafe_sets_frame_lost_too() -> None:
    (f,) = sbus.SbusParser().feed(sbus.encode_frame([992] * 16, failsafe=True))
    assert f.failsafe and f.frame_lost
    (g,) = sbus.SbusParser().feed(sbus.encode_frame([992] * 16))
    assert not g.failsafe and not g.frame_lost


@pytest.mark.parametrize("end", [0x04, 0x14, 0x24, 0x34])
def test_sbus2_end_bytes_accepted(end: int) -> None:
    assert len(sbus.SbusParser().feed(sbus.encode_frame([992] * 16, end_byte=end))) == 1


def test_bad_end_byte_rejected_and_resynced() -> None:
    good = sbus.encode_frame([1000] * 16)
    bad = good[:24] + b"\x55"
    p = sbus.SbusParser()
    frames = p.feed(bad + good)
    assert len(frames) == 1 and frames[0].raw == (1000,) * 16
    assert p.frame_drops >= 1


@pytest.mark.parametrize("chunk", [1, 3, 7, 24, 25, 26])
def test_dribbled_partial_frames(chunk: int) -> None:
    data = b"\x01\x02\x03" + sbus.encode_frame([300] * 16) + sbus.encode_frame([1700] * 16)
    p = sbus.SbusParser()
    out = []
    for i in range(0, len(data), chunk):
        out += p.feed(data[i:i + chunk])
    assert [f.raw[0] for f in out] == [300, 1700]


def _clean_frame(seed: int) -> tuple[bytes, tuple[int, ...]]:
    """A frame whose payload holds no 0x0F byte, so it cannot hide a false start inside."""
    rng = random.Random(seed)
    while True:
        raw = tuple(rng.randrange(172, 1812) for _ in range(16))
        f = sbus.encode_frame(raw)
        if sbus.START_BYTE not in f[1:]:
            return f, raw


@pytest.mark.parametrize("seed", range(20))
def test_fuzz_never_crashes_and_resyncs(seed: int) -> None:
    rng = random.Random(seed)
    p = sbus.SbusParser()
    for _ in range(50):
        p.feed(bytes(rng.randrange(256) for _ in range(rng.randrange(0, 60))))
    frame, raw = _clean_frame(seed)
    out = []
    for _ in range(3):
        out += p.feed(frame)
    assert out and out[-1].raw == raw
