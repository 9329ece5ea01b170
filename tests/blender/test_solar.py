"""The NOAA solar-position algorithm (fenestra.solar) against published values. Pure Python:
also runs outside Blender (`python3 -m pytest tests/blender/test_solar.py`).

References
- J. Meeus, *Astronomical Algorithms*, 2nd ed. (1998): Example 7.a (Julian day of 1957 October
  4.81 = 2436116.31), Example 25.a (1992 October 13.0 TD: apparent declination of the Sun
  -7°47'06" = -7.78507°, by the same low-accuracy theory as NOAA's), Example 28.b (same
  instant: equation of time +13m42.7s = 13.71 min).
- I. Reda and A. Andreas, *Solar Position Algorithm for Solar Radiation Applications*,
  NREL/TP-560-34302 (2003, rev. 2008), the worked example of Table A5.1: Golden, Colorado,
  latitude 39.742476°, longitude -105.1786°, 2003 October 17, 12:30:30 local standard time
  (UTC-7): topocentric zenith angle 50.11162° (refracted), azimuth 194.34024° (east of north).
  NOAA's algorithm claims about 0.01°; the SPA example also includes parallax and refraction
  at 820 mbar, within 0.01° of NOAA's.
"""
import math

import pytest

from fenestra import solar


def test_julian_day():
    assert solar.julian_day(2000, 1, 1, 12.0) == 2451545.0  # J2000.0
    assert abs(solar.julian_day(1957, 10, 4, 0.81 * 24) - 2436116.31) < 1e-6  # Meeus 7.a
    assert solar.julian_day(1992, 10, 13) == 2448908.5


def test_meeus_declination_and_equation_of_time():
    p = solar.position_at_julian_day(2448908.5, 0.0, 0.0)
    assert abs(p.declination - (-7.78507)) < 0.001  # Meeus 25.a
    assert abs(p.equation_of_time - (13 + 42.7 / 60)) < 0.02  # Meeus 28.b, minutes


def test_nrel_spa_example_golden_colorado():
    p = solar.solar_position(39.742476, -105.1786, 2003, 10, 17, 12 + 30 / 60 + 30 / 3600,
                             utc_offset=-7)
    assert abs((90.0 - p.elevation) - 50.11162) < 0.02
    assert abs(p.azimuth - 194.34024) < 0.02


def test_solar_noon_symmetry_and_conventions():
    # Greenwich near an equinox at apparent noon: the sun is due south, at 90 - lat + dec.
    p = solar.solar_position(51.4769, 0.0, 2024, 3, 20, 12.0 + 7.5 / 60)
    assert abs(p.azimuth - 180.0) < 0.5
    assert abs(p.elevation - (90.0 - 51.4769 + p.declination)) < 0.05
    # morning sun in the east, afternoon in the west (azimuth clockwise from north)
    assert 60 < solar.solar_position(40.0, -105.0, 2010, 6, 21, 8.0, -6).azimuth < 120
    assert 240 < solar.solar_position(40.0, -105.0, 2010, 6, 21, 18.0, -6).azimuth < 300
    # southern hemisphere: the noon sun is in the north
    s = solar.solar_position(-33.87, 151.21, 2024, 6, 21, 12.0, 10)
    assert s.azimuth < 20 or s.azimuth > 340


def test_refraction():
    assert solar.refraction(90.0) == 0.0
    assert 0.45 < solar.refraction(0.0) < 0.50  # about 29 arcmin at the horizon
    assert abs(solar.refraction(45.0) - 58.1 / 3600) < 0.002


def test_direction_round_trip():
    for el, az in [(40.0, 200.0), (60.0, 180.0), (10.0, 90.0), (89.0, 359.0)]:
        v = solar.direction(el, az)
        e2, a2 = solar.elevation_azimuth(v)
        assert abs(e2 - el) < 1e-9 and abs(a2 - az) < 1e-9
    # DESIGN.md: "sun due south at 60 degrees" is (0, -cos 60, sin 60)
    v = solar.direction(60.0, 180.0)
    assert all(abs(a - b) < 1e-12 for a, b in zip(v, (0.0, -0.5, math.sqrt(3) / 2)))


def test_bad_input():
    with pytest.raises(ValueError):
        solar.julian_day(2024, 13, 1)
    with pytest.raises(ValueError):
        solar.position_at_julian_day(2451545.0, 91.0, 0.0)
