"""Quaternion/vector helpers against their defining properties."""

from __future__ import annotations

import math
import random

import pytest

from fcu.control.mc.control_math import (
    AlphaFilter,
    bodyz_to_attitude,
    constrain_xy,
    limit_tilt,
    q_dcm_z,
    q_from_dcm_columns,
    q_from_euler,
    q_from_two_vectors,
    q_inv,
    q_mul,
    q_to_euler,
    q_world_z_in_body,
)


def _rot(q, v):
    r = q_mul(q_mul(q, (0.0, *v)), q_inv(q))
    return r[1:]


def test_euler_roundtrip_and_dcm_z() -> None:
    rng = random.Random(1)
    for _ in range(50):
        e = (rng.uniform(-1.5, 1.5), rng.uniform(-1.4, 1.4), rng.uniform(-3.1, 3.1))
        q = q_from_euler(*e)
        assert q_to_euler(q) == pytest.approx(e, abs=1e-9)
        assert q_dcm_z(q) == pytest.approx(_rot(q, (0.0, 0.0, 1.0)), abs=1e-12)
        assert q_world_z_in_body(q) == pytest.approx(_rot(q_inv(q), (0.0, 0.0, 1.0)), abs=1e-12)


def test_dcm_conversion_all_branches() -> None:
    rng = random.Random(2)
    for _ in range(200):
        q = q_from_euler(rng.uniform(-3.1, 3.1), rng.uniform(-1.5, 1.5), rng.uniform(-3.1, 3.1))
        cols = [_rot(q, e) for e in ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))]
        q2 = q_from_dcm_columns(*cols)
        assert abs(sum(a * b for a, b in zip(q, q2, strict=True))) == pytest.approx(1.0, abs=1e-9)


def test_bodyz_to_attitude_aligns_z_and_keeps_heading() -> None:
    rng = random.Random(3)
    for _ in range(100):
        bz = (rng.uniform(-0.7, 0.7), rng.uniform(-0.7, 0.7), 1.0)
        yaw = rng.uniform(-3.1, 3.1)
        q = bodyz_to_attitude(bz, yaw)
        n = math.sqrt(sum(c * c for c in bz))
        assert q_dcm_z(q) == pytest.approx(tuple(c / n for c in bz), abs=1e-9)
        x = _rot(q, (1.0, 0.0, 0.0))
        assert math.atan2(x[1], x[0]) == pytest.approx(yaw, abs=1e-9)
    assert bodyz_to_attitude((0.0, 0.0, 0.0), 0.0) == pytest.approx((1.0, 0.0, 0.0, 0.0))


def test_two_vector_quaternion_including_opposite() -> None:
    for src, dst in (((0.0, 0.0, 1.0), (0.0, 0.6, 0.8)), ((0.0, 0.0, 1.0), (0.0, 0.0, -1.0))):
        assert _rot(q_from_two_vectors(src, dst), src) == pytest.approx(dst, abs=1e-9)


def test_limit_tilt_and_constrain_xy() -> None:
    v = limit_tilt((math.sin(1.0), 0.0, math.cos(1.0)), (0.0, 0.0, 1.0), 0.5)
    assert math.acos(v[2]) == pytest.approx(0.5) and v[0] > 0.0
    assert constrain_xy((3.0, 0.0), (0.0, 4.0), 5.0) == pytest.approx((3.0, 4.0))
    assert constrain_xy((6.0, 0.0), (0.0, 4.0), 5.0) == pytest.approx((5.0, 0.0))
    r = constrain_xy((3.0, 0.0), (0.0, 10.0), 5.0)
    assert r == pytest.approx((3.0, 4.0))


def test_alpha_filter_time_constant() -> None:
    f = AlphaFilter(1.0)
    dt = 0.001
    for _ in range(int(1 / (2 * math.pi) / dt)):
        f.update(1.0, dt)
    assert f.state == pytest.approx(1 - math.exp(-1), abs=0.01)
