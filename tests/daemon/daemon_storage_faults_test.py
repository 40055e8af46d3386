#!/usr/bin/python3
"""uvdosed with a database that stops taking writes, as a real process: the minutes go to the
fsync'd journal beside the database (status, metrics and the log say so), SIGTERM then exits 0
with the journal kept, and the next start writes them before anything new, with no gap. When no
journal can be created either (the directory is immutable too), SIGTERM exits non-zero naming the
minutes that could not be kept. The faults are real: chattr +i refuses writes to root as well."""
import os
import re
import signal
import subprocess
import sys
import tempfile
import time
import urllib.request

sys.path.insert(0, os.path.dirname(__file__))
import daemon_harness as h  # noqa: E402

uvdosed = sys.argv[1]


wait_for = h.wait_for
minutes = h.minute_count


def chattr(flag, *paths):
    subprocess.run(["chattr", flag] + list(paths), check=True)


def port_of(log_path):
    m = re.search(r"dashboard on http://127\.0\.0\.1:(\d+)/", open(log_path).read())
    return int(m.group(1)) if m else None


def get(port, path):
    with urllib.request.urlopen("http://127.0.0.1:%d%s" % (port, path), timeout=5) as r:
        return r.read().decode()


def start(d, config, log_name, start_at="2024-06-21T10:00:00Z"):
    log_path = os.path.join(d, log_name)
    log = open(log_path, "w")
    p = subprocess.Popen([uvdosed, "--config", config, "--clock", "simulated", "--speed", "60", "--start", start_at],
                         stdout=log, stderr=subprocess.STDOUT)
    return p, log, log_path


def main():
    with tempfile.TemporaryDirectory(prefix="uvdose_storage_") as d:
        config = h.write_station(d)
        db = os.path.join(d, "uvdose.db")
        journal = db + ".journal"
        p, log, log_path = start(d, config, "first.log")
        try:
            wait_for(lambda: minutes(db) >= 3 and port_of(log_path), 180, "three stored minutes")
            port = port_of(log_path)
            chattr("+i", db + "-wal")  # every write of the database fails from now on (EPERM)
            wait_for(lambda: os.path.exists(journal) and open(journal).read().count("\n") >= 3, 120,
                     "three journaled minutes: " + open(log_path).read()[-1500:])
            stored = minutes(db)
            status = get(port, "/api/v1/status")
            assert '"journal_minutes":' in status and '"journal_minutes":0' not in status, status
            metrics = get(port, "/metrics")
            assert re.search(r"^uvdose_journal_records [1-9]", metrics, re.M), metrics
            assert "uvdose_database_healthy 0" in metrics, metrics
            alerts = get(port, "/api/v1/alerts?active=1")
            assert '"kind":"storage"' in alerts, alerts  # the storage alert heads the active ones
            p.send_signal(signal.SIGTERM)
            rc = p.wait(timeout=60)
        finally:
            if p.poll() is None:
                p.kill()
            chattr("-i", db + "-wal")
            log.close()
        text = open(log_path).read()
        assert rc == 0, text[-3000:]
        assert "wait there for the next start" in text, text[-3000:]
        journaled = open(journal).read().count("\n")
        assert journaled >= 3, journaled

        # The next start imports the journal first: every minute once, no gap.
        p, log, log_path = start(d, config, "second.log")
        try:
            wait_for(lambda: minutes(db) >= stored + journaled + 2, 180, "minutes after the import")
            p.send_signal(signal.SIGTERM)
            assert p.wait(timeout=60) == 0, open(log_path).read()[-3000:]
        finally:
            if p.poll() is None:
                p.kill()
            log.close()
        assert "imported %d minute(s)" % journaled in open(log_path).read(), open(log_path).read()[-3000:]
        assert not os.path.exists(journal)
        n, distinct, span = h.db_rows(db, "SELECT count(*), count(DISTINCT minute_utc), max(minute_utc) - min(minute_utc) FROM minute")[0]
        assert n == distinct and span == (n - 1) * 60, (n, distinct, span)

        # --until already reached: nothing processed (it once added a minute at every start), and
        # a --start the database has passed is said to be ignored, not silently.
        rc, out = h.run_daemon(uvdosed, config, "2024-06-21T10:00:00Z", "2024-06-21T10:02:00Z", 60, timeout_s=180)
        assert rc == 0, out[-3000:]
        assert "already reached" in out and "resuming after them instead" in out, out[-3000:]
        assert minutes(db) == n, (minutes(db), n)

    # Nothing can take the minutes: the database refuses, and no journal can be created (the
    # directory is immutable). SIGTERM must not exit 0.
    with tempfile.TemporaryDirectory(prefix="uvdose_storage_lost_") as d:
        config = h.write_station(d)
        db = os.path.join(d, "uvdose.db")
        p, log, log_path = start(d, config, "daemon.log")
        try:
            wait_for(lambda: minutes(db) >= 2, 180, "two stored minutes")
            chattr("+i", db + "-wal", d)
            before = minutes(db)
            wait_for(lambda: "cannot open: Operation not permitted" in open(log_path).read(), 120,
                     "a refused journal: " + open(log_path).read()[-1500:])
            time.sleep(3)  # a few more minutes (one a second) pile up in memory
            p.send_signal(signal.SIGTERM)
            rc = p.wait(timeout=60)
        finally:
            if p.poll() is None:
                p.kill()
            chattr("-i", db + "-wal", d)
            log.close()
        text = open(log_path).read()
        assert rc == 4, (rc, text[-3000:])
        assert "could not be kept" in text and "stopped, losing data" in text, text[-3000:]
        assert minutes(db) == before
    print("uvdosed storage faults: ok")


main()
