"""CRSF parser/encoder: CRC, PX4 crsf_rc scaling, link statistics, framing errors, fuzz."""

from __future__ import annotations

import random

import pytest

from drivers.rc import crsf

REF_RC = "c8 18 16 ac 00 df c4 c1 07 3e f0 81 0f 7c e0 03 1f f8 c0 07 3e f0 81 0f 7c b5"
REF_LINK = "c8 0c 14 3c 3e 64 0a 00 04 02 37 63 08 b2"


def test_crc_check_value() -> None:
    assert crsf.crc8_dvb_s2(b"123456789") == 0xBC


@pytest.mark.parametrize(("raw", "us"), [(172, 1000), (992, 1500), (1811, 2000), (0, 1000), (2047, 2000),
                                         (173, 1000), (174, 1001)])
def test_px4_crsf_rc_scaling(raw: int, us: int) -> None:
    assert crsf.raw_to_us(raw) == us


def test_inverse_scaling_roundtrip() -> None:
    for us in range(1000, 2001):
        assert crsf.raw_to_us(crsf.us_to_raw(us)) == us


def test_reference_frames() -> None:
    rc = crsf.encode_channels([172, 992, 1811] + [992] * 13)
    assert rc.hex(" ") == REF_RC
    link = crsf.encode_link_statistics(0x3C, 0x3E, 0x64, 0x0A, 0, 4, 2, 0x37, 0x63, 8)
    assert link.hex(" ") == REF_LINK
    ch, ls = crsf.CrsfParser().feed(rc + link)
    assert ch.channels_us[:3] == (1000, 1500, 2000)
    assert ls.rssi_dbm == -60.0 and ls.uplink_link_quality == 100 and ls.uplink_snr == 10


def test_bad_crc_rejected_then_resync() -> None:
    good = crsf.encode_channels_us([1200] * 16)
    bad = bytearray(good)
    bad[10] ^= 0xFF
    p = crsf.CrsfParser()
    out = p.feed(bytes(bad) + good)
    assert len(out) == 1 and out[0].channels_us[0] == 1200
    assert p.crc_errors == 1


def test_wrong_length_for_known_type_rejected() -> None:
    good = crsf.encode_channels_us([1300] * 16)
    wrong = bytes((0xC8, 0x17)) + good[2:]
    p = crsf.CrsfParser()
    out = p.feed(wrong + good)
    assert [f.channels_us[0] for f in out] == [1300]
    assert p.bad_lengths >= 1


def test_unknown_type_with_valid_crc_skipped() -> None:
    other = crsf.encode_frame(0x08, bytes(8))  # battery
    p = crsf.CrsfParser()
    out = p.feed(other + crsf.encode_channels_us([1400] * 16))
    assert len(out) == 1 and p.unknown_frames == 1


@pytest.mark.parametrize("chunk", [1, 2, 7, 26, 27])
def test_dribbled(chunk: int) -> None:
    data = b"\xc8\x00\xff" + crsf.encode_channels_us([1100] * 16) + crsf.encode_link_statistics(70, 70, 50)
    p = crsf.CrsfParser()
    out = []
    for i in range(0, len(data), chunk):
        out += p.feed(data[i:i + chunk])
    assert isinstance(out[0], crsf.CrsfChannels) and out[0].channels_us[0] == 1100
    assert isinstance(out[1], crsf.CrsfLinkStatistics) and out[1].uplink_link_quality == 50


@pytest.mark.parametrize("seed", range(20))
def test_fuzz_never_crashes_and_resyncs(seed: int) -> None:
    rng = random.Random(seed)
    p = crsf.CrsfParser()
    for _ in range(50):
        p.feed(bytes(rng.randrange(256) for _ in range(rng.randrange(0, 80))))
    vals = [rng.randrange(1000, 2001) for _ in range(16)]
    frame = crsf.encode_channels_us(vals)
    out = []
    for _ in range(4):
        out += p.feed(frame)
    assert out and out[-1].channels_us == tuple(vals)
