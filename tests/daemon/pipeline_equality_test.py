#!/usr/bin/python3
"""One minute pipeline: uvdosed (virtual clock, simulated station over loopback Modbus TCP) and
`uvdose expose` over the very minutes the daemon stored must give equal daily zone doses
(relative 1e-9) for every profile and local day, including a profile whose day follows
Pacific/Auckland next to the Europe/Zurich station, across a DST change of each zone:
  window A, 2025-03-29 20:00Z .. 03-30 14:00Z: Zurich springs forward (01:00Z), Auckland's
            midnight (11:00Z, NZDT) falls in Zurich's daytime;
  window B, 2025-04-05 08:00Z .. 20:00Z: Auckland's midnight (11:00Z) and its fall back
            (14:00Z, 03:00 NZDT -> 02:00 NZST).
The daemon is stopped between the windows and resumes (checkpoints, backfilled missing minutes)."""
import json
import os
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(__file__))
import daemon_harness as h  # noqa: E402

uvdosed, uvdose = sys.argv[1], sys.argv[2]

# Outdoors around Auckland's midnight: 18:00-24:00 and 00:00-06:00 Auckland time are
# 05:00-17:00Z in NZDT, Zurich's morning and afternoon, so both halves see the Payerne sun.
AUCKLAND_PROFILE = """
name = "Night shift in Auckland time"
description = "outdoors six hours either side of Auckland's midnight"
timezone = "Pacific/Auckland"
skin_type = 3
[[period]]
name = "evening"
start = "18:00"
end = "24:00"
postures = [ { posture = "standing", weight = 0.7 }, { posture = "walking", weight = 0.3 } ]
orientation = { mode = "random", bearings = 4 }
[[period]]
name = "morning"
start = "00:00"
end = "06:00"
posture = "sitting"
orientation = { mode = "fixed", bearing_deg = 150 }
"""


def stored_minutes_csv(db, path):
    rows = h.db_rows(db, "SELECT minute_utc, global_wm2, diffuse_wm2, direct_normal_wm2, reflected_wm2 "
                         "FROM minute ORDER BY minute_utc")
    with open(path, "w") as f:
        f.write("time,global,diffuse,direct_normal,reflected\n")
        for t, g, df, b, r in rows:
            stamp = time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime(t))
            f.write(",".join([stamp] + ["" if v is None else repr(v) for v in (g, df, b, r)]) + "\n")
    return len(rows)


def expose_days(d, config, profile, csv_path):
    out_dir = os.path.join(d, "expose_" + profile)
    subprocess.run([uvdose, "expose", "--profile", os.path.join(d, profile + ".toml"), "--irradiance", csv_path,
                    "--station", config, "--out", out_dir, "--resolution", "coarse", "--directions", "64",
                    "--cache-dir", os.path.join(d, "cache"), "--no-progress"], check=True, stdout=subprocess.DEVNULL)
    with open(os.path.join(out_dir, "daily_zone_doses.json")) as f:
        return {day["date"]: {z["zone"]: z for z in day["zones"]} for day in json.load(f)["days"]}


def main():
    with tempfile.TemporaryDirectory(prefix="uvdose_pipeline_") as d:
        config = h.write_station(d, profiles={"walker": h.STANDING_PROFILE, "auckland": AUCKLAND_PROFILE})
        for start, until in (("2025-03-29T20:00:00Z", "2025-03-30T14:00:00Z"),
                             ("2025-04-05T08:00:00Z", "2025-04-05T20:00:00Z")):
            rc, out = h.run_daemon(uvdosed, config, start, until, 3000)
            assert rc == 0, out
        db = os.path.join(d, "uvdose.db")
        csv_path = os.path.join(d, "minutes.csv")
        n = stored_minutes_csv(db, csv_path)
        assert n > 1800, n

        zones_of_day = {}
        for profile, zone_name in (("walker", "Europe/Zurich"), ("auckland", "Pacific/Auckland")):
            expose = expose_days(d, config, profile, csv_path)
            rows = h.db_rows(db, "SELECT local_day, zone, direct_jm2, diffuse_jm2, reflected_jm2, total_jm2, timezone "
                                 "FROM daily_dose WHERE profile = ?", (profile,))
            assert rows, profile
            worst, days = 0.0, set()
            for day, zone, dd, df, dr, dt, tz in rows:
                assert tz == zone_name, (profile, day, tz)
                assert day in expose, (profile, day, sorted(expose))
                z = expose[day][zone]
                for a, b in ((dd, z["direct_jm2"]), (df, z["diffuse_jm2"]), (dr, z["reflected_jm2"]), (dt, z["total_jm2"])):
                    worst = max(worst, h.relative_difference(a, b))
                days.add(day)
                zones_of_day.setdefault((profile, day), 0)
                zones_of_day[(profile, day)] = max(zones_of_day[(profile, day)], dt)
            print("%s (%s): %d day(s) %s, max relative difference %.3e" % (profile, zone_name, len(days), sorted(days), worst))
            assert worst <= 1e-9, (profile, worst)

        # The Auckland profile's dose is split at Auckland's midnight: both sides of each window's
        # midnight carry dose (the station's day would have filed them together).
        for day in ("2025-03-30", "2025-03-31", "2025-04-05", "2025-04-06"):
            assert zones_of_day.get(("auckland", day), 0) > 0, (day, zones_of_day)
        # The station's day still drives UVI alerts and the UV curve: the walker's day is Zurich's.
        assert zones_of_day.get(("walker", "2025-03-30"), 0) > 0, zones_of_day
    print("daemon and uvdose expose: one pipeline, per-profile days: ok")


main()
