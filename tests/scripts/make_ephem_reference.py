#!/usr/bin/python3
"""Independent reference for engine/solar: topocentric sun positions from PyEphem (Debian's
python3-ephem), without refraction, at random instants (1950-2100) and random sites.

Writes tests/data/ephem_sun_reference.csv. Each row records the Delta T that PyEphem itself used,
so the C++ test can feed the same Delta T to SPA. Run with Debian's interpreter:
    /usr/bin/python3 tests/scripts/make_ephem_reference.py > tests/data/ephem_sun_reference.csv
"""
import datetime
import math
import random
import sys

import ephem

ROWS = 1200
SEED = 20261213


def main():
    rng = random.Random(SEED)
    start = datetime.datetime(1950, 1, 1, tzinfo=datetime.timezone.utc)
    span_s = (datetime.datetime(2100, 12, 31, 23, 59, 59, tzinfo=datetime.timezone.utc) - start).total_seconds()
    out = sys.stdout
    out.write("# PyEphem %s, seed %d, pressure 0 (no refraction)\n" % (ephem.__version__, SEED))
    out.write("time_utc,lat,lon,elevation_m,delta_t_s,zenith_deg,azimuth_deg\n")
    for _ in range(ROWS):
        t = start + datetime.timedelta(seconds=round(rng.uniform(0, span_s)))
        lat = rng.uniform(-89.9, 89.9)
        lon = rng.uniform(-180.0, 180.0)
        elevation_m = rng.uniform(0.0, 5000.0)
        obs = ephem.Observer()
        obs.lat = math.radians(lat)
        obs.lon = math.radians(lon)
        obs.elevation = elevation_m
        obs.pressure = 0  # PyEphem applies no refraction at zero pressure
        obs.date = ephem.Date(t.replace(tzinfo=None))
        sun = ephem.Sun(obs)
        zenith = 90.0 - math.degrees(sun.alt)
        azimuth = math.degrees(sun.az) % 360.0
        out.write("%s,%.8f,%.8f,%.3f,%.6f,%.9f,%.9f\n" % (
            t.strftime("%Y-%m-%dT%H:%M:%SZ"), lat, lon, elevation_m, ephem.delta_t(obs.date), zenith, azimuth))


if __name__ == "__main__":
    main()
