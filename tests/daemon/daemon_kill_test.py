#!/usr/bin/python3
"""kill -9 at random moments of a simulated day, then restart: the final doses must equal those
of an uninterrupted run, and no minute may be missing or counted twice (DESIGN.md section 6).
The simulated logger refreshes its registers once a minute and the daemon polls at the middle of
the minute, so both runs read the same values while a poll is served within 30 virtual seconds
(40 ms real at speed 750). The uninterrupted reference runs beside the killed runs, not before them:
a daemon at 750x uses about a tenth of one core (8.6 s of CPU over its 117 s day), so two leave the
machine as idle as one does, and the test takes one simulated day instead of two."""
import os
import random
import signal
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(__file__))
import daemon_harness as h  # noqa: E402

uvdosed = sys.argv[1]
START, UNTIL, DAY, SPEED = "2024-06-20T22:00:00Z", "2024-06-21T22:00:00Z", "2024-06-21", 750
KILLS = int(os.environ.get("UVDOSE_KILLS", "10"))  # the fault matrix (docs/reliability.md) was also run with 20


def main():
    rng = random.Random(20261213)
    with tempfile.TemporaryDirectory(prefix="uvdose_kill_") as d:
        ref_dir = os.path.join(d, "reference")
        os.mkdir(ref_dir)
        reference_log = open(os.path.join(ref_dir, "uvdosed.log"), "w+")
        reference_daemon = h.start_daemon(uvdosed, h.write_station(ref_dir), START, UNTIL, SPEED,
                                          output=reference_log)

        try:
            kill_dir = os.path.join(d, "killed")
            os.mkdir(kill_dir)
            cfg = h.write_station(kill_dir)
            db = os.path.join(kill_dir, "uvdose.db")
            day_real_s = 86400.0 / SPEED
            kills = 0
            while True:
                p = h.start_daemon(uvdosed, cfg, START, UNTIL, SPEED)
                if kills < KILLS:
                    # Anywhere in the part of the day still to run, start-up included.
                    time.sleep(rng.uniform(0.05, day_real_s / (KILLS - kills + 1)))
                    if p.poll() is None:
                        p.send_signal(signal.SIGKILL)
                        p.communicate()
                        kills += 1
                        continue
                out, _ = p.communicate(timeout=600)
                assert p.returncode == 0, out
                if kills >= KILLS:
                    break
            reference_daemon.wait(timeout=600)
        finally:
            if reference_daemon.poll() is None:  # a failed killed run must not leave it running
                reference_daemon.kill()
                reference_daemon.wait()
            reference_log.seek(0)
            reference_out = reference_log.read()
            reference_log.close()
        assert reference_daemon.returncode == 0, reference_out
        reference = h.daily_doses(os.path.join(ref_dir, "uvdose.db"), DAY)
        assert reference and max(v[3] for v in reference.values()) > 100, reference
        n, distinct = h.db_rows(db, "SELECT count(*), count(DISTINCT minute_utc) FROM minute")[0]
        first, last = h.db_rows(db, "SELECT min(minute_utc), max(minute_utc) FROM minute")[0]
        assert n == distinct == 1440 and last - first == 1439 * 60, (n, distinct, first, last)
        killed = h.daily_doses(db, DAY)
        assert killed.keys() == reference.keys()
        worst = max(h.relative_difference(a, b) for k in reference for a, b in zip(reference[k], killed[k]))
        print("%d kills: 1440 minutes each stored once; max relative dose difference to the "
              "uninterrupted run %.3e" % (kills, worst))
        if worst != 0.0:
            q = "SELECT minute_utc, status, global_wm2, diffuse_wm2, sample_count FROM minute ORDER BY 1"
            a = h.db_rows(os.path.join(ref_dir, "uvdose.db"), q)
            b = h.db_rows(db, q)
            diff = [(x, y) for x, y in zip(a, b) if x != y]
            print("%d minute records differ between the runs; first: %s" % (len(diff), diff[:5]))
        assert worst == 0.0, worst


main()
