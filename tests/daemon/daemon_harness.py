"""Shared helpers of the uvdosed process tests: a temporary station directory with a config
using the in-process simulated instrument (over loopback Modbus TCP), running the daemon in
virtual time, and reading its SQLite archive with Python's own sqlite3 module."""
import os
import re
import signal
import sqlite3
import subprocess
import tempfile
import time

STANDING_PROFILE = """
name = "Walker"
description = "outdoors all day, standing and walking, no protection"
timezone = "Europe/Zurich"
skin_type = 2
[[period]]
name = "out"
start = "06:00"
end = "20:00"
postures = [ { posture = "standing", weight = 1.0 } ]
orientation = { mode = "random", bearings = 4 }
"""


def write_station(directory, profiles=None, extra="", poll_interval_s=60, instrument=None):
    """Writes uvdosed.toml (and profile files) into `directory`; returns the config path."""
    profiles = profiles or {"walker": STANDING_PROFILE}
    blocks = []
    for name, text in profiles.items():
        path = os.path.join(directory, name + ".toml")
        with open(path, "w") as f:
            f.write(text)
        blocks.append('[[profile]]\nname = "%s"\nfile = "%s.toml"\n' % (name, name))
    instrument = instrument or (
        '[[instrument]]\nname = "sim"\ndriver = "simulated"\npoll_interval_s = %d\ntimeout_ms = 500\n'
        '[instrument.simulation]\nseed = 7\ncloudiness = 0.4\nupdate_interval_s = %d\n' % (poll_interval_s, poll_interval_s))
    config = """
[station]
name = "Payerne test"
latitude_deg = 46.8123
longitude_deg = 6.9422
elevation_m = 491
timezone = "Europe/Zurich"
pressure_hpa = 955
temperature_c = 9

%s
[engine]
resolution = "coarse"
directions = 64

%s
[storage]
database = "uvdose.db"

[http]
port = 0
%s
""" % (instrument, "\n".join(blocks), extra)
    path = os.path.join(directory, "uvdosed.toml")
    with open(path, "w") as f:
        f.write(config)
    return path


def start_daemon(uvdosed, config, start, until, speed, extra_args=(), output=subprocess.PIPE):
    """`output`: where its log goes; a file for a daemon nobody reads while it runs (a pipe left
    unread fills and stalls it)."""
    args = [uvdosed, "--config", config, "--clock", "simulated", "--speed", str(speed),
            "--start", start, "--until", until] + list(extra_args)
    return subprocess.Popen(args, stdout=output, stderr=subprocess.STDOUT, text=True)


def run_daemon(uvdosed, config, start, until, speed, timeout_s=600, extra_args=()):
    p = start_daemon(uvdosed, config, start, until, speed, extra_args)
    out, _ = p.communicate(timeout=timeout_s)
    return p.returncode, out


def db_rows(db_path, sql, args=()):
    con = sqlite3.connect("file:%s?mode=ro" % db_path, uri=True)
    try:
        return con.execute(sql, args).fetchall()
    finally:
        con.close()


def daily_doses(db_path, day):
    return {(p, z): (d, f, r, t) for p, z, d, f, r, t in db_rows(
        db_path, "SELECT profile, zone, direct_jm2, diffuse_jm2, reflected_jm2, total_jm2 FROM daily_dose "
        "WHERE local_day = ?", (day,))}


def wait_for(predicate, timeout_s, what, poll_s=0.05):
    """Polls `predicate` until it holds; AssertionError naming `what` after `timeout_s`."""
    deadline = time.time() + timeout_s
    while time.time() < deadline:
        if predicate():
            return
        time.sleep(poll_s)
    raise AssertionError("timed out waiting for " + what)


def minute_count(db_path):
    """Stored minutes, or 0 while the database does not exist yet."""
    try:
        return db_rows(db_path, "SELECT count(*) FROM minute")[0][0]
    except Exception:
        return 0


def relative_difference(a, b):
    scale = max(abs(a), abs(b), 1e-300)
    return abs(a - b) / scale


def wait_logged(predicate, timeout_s, what, log_path, poll_s=0.5):
    """wait_for, with the daemon's log as it is when the wait fails."""
    try:
        wait_for(predicate, timeout_s, what, poll_s=poll_s)
    except AssertionError as e:
        raise AssertionError("%s; the log:\n%s" % (e, open(log_path).read()[-3000:])) from None


def port_of(log_path):
    """The HTTP port a daemon logged ("dashboard on http://127.0.0.1:PORT/"), or None."""
    m = re.search(r"dashboard on http://127\.0\.0\.1:(\d+)/", open(log_path).read())
    return int(m.group(1)) if m else None
