"""fcu.geo.MapProjection: PX4's azimuthal equidistant projection."""

import math

import pytest

from fcu.geo import CONSTANTS_RADIUS_OF_EARTH, MapProjection

HOME = (47.397742, 8.545594)


def test_reference_projects_to_origin():
    p = MapProjection(*HOME)
    assert p.project(*HOME) == pytest.approx((0.0, 0.0), abs=1e-9)
    assert p.reproject(0.0, 0.0) == HOME


def test_north_offset_is_great_circle_distance():
    p = MapProjection(*HOME)
    north, east = p.project(HOME[0] + 0.01, HOME[1])
    assert north == pytest.approx(math.radians(0.01) * CONSTANTS_RADIUS_OF_EARTH, rel=1e-9)
    assert east == pytest.approx(0.0, abs=1e-9)


def test_east_is_positive_for_larger_longitude():
    p = MapProjection(*HOME)
    north, east = p.project(HOME[0], HOME[1] + 0.01)
    expected = math.radians(0.01) * CONSTANTS_RADIUS_OF_EARTH * math.cos(math.radians(HOME[0]))
    assert east == pytest.approx(expected, rel=1e-4)
    assert north > 0.0  # a parallel curves north of the great circle heading east


@pytest.mark.parametrize("ref", [HOME, (0.0, 0.0), (-33.9, 151.2), (78.2, 15.6), (10.0, 179.99)])
@pytest.mark.parametrize("ne", [(0.0, 0.0), (100.0, -50.0), (-2500.0, 3000.0), (12345.0, 54321.0),
                                (0.001, 0.0)])
def test_round_trip(ref, ne):
    p = MapProjection(*ref)
    lat, lon = p.reproject(*ne)
    assert -180.0 <= lon <= 180.0
    assert p.project(lat, lon) == pytest.approx(ne, abs=1e-6)


def test_invalid_reference_is_an_error():
    with pytest.raises(ValueError):
        MapProjection(91.0, 0.0)
    with pytest.raises(ValueError):
        MapProjection(float("nan"), 0.0)
