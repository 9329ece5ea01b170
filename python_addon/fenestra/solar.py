"""Solar position from place and time: the NOAA algorithm (the NOAA Global Monitoring Division's
"General Solar Position Calculations" and its spreadsheets, after Meeus, *Astronomical
Algorithms*). Pure Python, no Blender; accurate to about 0.01 degrees for years 1800-2100.

Conventions as everywhere in Fenestra: elevation above the horizon, azimuth clockwise from north
(0 north, 90 east, 180 south, 270 west); longitude positive east, latitude positive north; the
UTC offset in hours (e.g. -7 for Mountain Standard Time, +1 for Central European Time).
"""
from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class SolarPosition:
    elevation: float  # degrees above the horizon (apparent, with refraction when requested)
    azimuth: float  # degrees clockwise from north
    declination: float  # degrees
    equation_of_time: float  # minutes (apparent minus mean solar time)
    julian_day: float


def julian_day(year: int, month: int, day: int, hours_utc: float = 0.0) -> float:
    """Julian day of a Gregorian calendar date at `hours_utc` (Meeus, chapter 7)."""
    if not 1 <= month <= 12:
        raise ValueError(f"month must be 1..12, got {month}")
    y, m = (year - 1, month + 12) if month <= 2 else (year, month)
    a = y // 100
    b = 2 - a + a // 4
    return (math.floor(365.25 * (y + 4716)) + math.floor(30.6001 * (m + 1)) + day + b - 1524.5
            + hours_utc / 24.0)


def refraction(elevation: float) -> float:
    """Atmospheric refraction in degrees at a true elevation (degrees), NOAA's approximation
    for a standard atmosphere."""
    if elevation > 85.0:
        return 0.0
    t = math.tan(math.radians(elevation))
    if elevation > 5.0:
        arcsec = 58.1 / t - 0.07 / t ** 3 + 0.000086 / t ** 5
    elif elevation > -0.575:
        e = elevation
        arcsec = 1735.0 + e * (-518.2 + e * (103.4 + e * (-12.79 + e * 0.711)))
    else:
        arcsec = -20.772 / t
    return arcsec / 3600.0


def position_at_julian_day(jd: float, latitude: float, longitude: float,
                           apply_refraction: bool = True) -> SolarPosition:
    """The sun's position at Julian day `jd` (UT) seen from (latitude, longitude) in degrees."""
    if not -90.0 <= latitude <= 90.0:
        raise ValueError(f"latitude must be in [-90, 90] degrees, got {latitude}")
    rad, deg = math.radians, math.degrees
    jc = (jd - 2451545.0) / 36525.0  # Julian centuries since J2000.0
    l0 = (280.46646 + jc * (36000.76983 + jc * 0.0003032)) % 360.0  # geometric mean longitude
    m = 357.52911 + jc * (35999.05029 - 0.0001537 * jc)  # mean anomaly
    e = 0.016708634 - jc * (0.000042037 + 0.0000001267 * jc)  # orbital eccentricity
    c = (math.sin(rad(m)) * (1.914602 - jc * (0.004817 + 0.000014 * jc))
         + math.sin(rad(2 * m)) * (0.019993 - 0.000101 * jc)
         + math.sin(rad(3 * m)) * 0.000289)  # equation of the centre
    true_long = l0 + c
    omega = 125.04 - 1934.136 * jc
    app_long = true_long - 0.00569 - 0.00478 * math.sin(rad(omega))  # apparent longitude
    obliq0 = 23.0 + (26.0 + (21.448 - jc * (46.815 + jc * (0.00059 - jc * 0.001813))) / 60.0) / 60.0
    obliq = obliq0 + 0.00256 * math.cos(rad(omega))
    declination = deg(math.asin(math.sin(rad(obliq)) * math.sin(rad(app_long))))
    y = math.tan(rad(obliq / 2)) ** 2
    eot = 4.0 * deg(y * math.sin(2 * rad(l0)) - 2 * e * math.sin(rad(m))
                    + 4 * e * y * math.sin(rad(m)) * math.cos(2 * rad(l0))
                    - 0.5 * y * y * math.sin(4 * rad(l0)) - 1.25 * e * e * math.sin(2 * rad(m)))
    # True solar time in minutes from the UT minutes of the day.
    ut_minutes = ((jd + 0.5) % 1.0) * 1440.0
    tst = (ut_minutes + eot + 4.0 * longitude) % 1440.0
    hour_angle = tst / 4.0 + 180.0 if tst < 0 else tst / 4.0 - 180.0
    lat, dec, ha = rad(latitude), rad(declination), rad(hour_angle)
    cos_zenith = math.sin(lat) * math.sin(dec) + math.cos(lat) * math.cos(dec) * math.cos(ha)
    zenith = deg(math.acos(max(-1.0, min(1.0, cos_zenith))))
    sin_zenith = math.sin(rad(zenith))
    if abs(math.cos(lat) * sin_zenith) < 1e-12:  # at a pole or the sun at the zenith
        azimuth = 180.0 if latitude > 0 else 0.0
    else:
        cos_az = (math.sin(lat) * math.cos(rad(zenith)) - math.sin(dec)) / (math.cos(lat) * sin_zenith)
        a = deg(math.acos(max(-1.0, min(1.0, cos_az))))
        azimuth = (a + 180.0) % 360.0 if hour_angle > 0 else (540.0 - a) % 360.0
    elevation = 90.0 - zenith
    if apply_refraction:
        elevation += refraction(elevation)
    return SolarPosition(elevation, azimuth, declination, eot, jd)


def solar_position(latitude: float, longitude: float, year: int, month: int, day: int,
                   local_hours: float, utc_offset: float = 0.0,
                   apply_refraction: bool = True) -> SolarPosition:
    """The sun's position at local clock time `local_hours` (decimal hours, 0..24) on the given
    date, where local time = UTC + `utc_offset` hours."""
    return position_at_julian_day(julian_day(year, month, day, local_hours - utc_offset),
                                  latitude, longitude, apply_refraction)


def direction(elevation: float, azimuth: float) -> tuple[float, float, float]:
    """The unit vector toward (elevation, azimuth) in Fenestra's axes (+x east, +y north, +z up)."""
    el, az = math.radians(elevation), math.radians(azimuth)
    return (math.cos(el) * math.sin(az), math.cos(el) * math.cos(az), math.sin(el))


def elevation_azimuth(vector) -> tuple[float, float]:
    """(elevation, azimuth) in degrees of a direction vector; the inverse of `direction`."""
    x, y, z = (float(c) for c in vector)
    n = math.sqrt(x * x + y * y + z * z)
    if n == 0:
        raise ValueError("direction vector is zero")
    elevation = math.degrees(math.asin(max(-1.0, min(1.0, z / n))))
    azimuth = math.degrees(math.atan2(x, y)) % 360.0
    return elevation, azimuth
