#!/usr/bin/python3
"""The API in the first seconds of uvdosed (issue 25 item 7): before the first minute is
processed, the configuration the loop published at start answers. uvdosed runs on a simulated
clock at real speed from 22:30:00Z, a minute before its first minute is processed, and the test
asks at once: /profiles lists the configured profiles with their definitions, /profiles/{name}
answers 200, status says the clock is virtual and the station's day is Zurich's (the 22nd, while
UTC's is the 21st), /station-days counts Zurich's days; the routes that need a minute's data
answer 503 with Retry-After and a problem+json body saying why (never 404, never []). Then the
first minute arrives and they answer 200. Every log line, the first included, is in station time.
usage: daemon_first_minute_test.py UVDOSED"""
import http.client
import json
import os
import re
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(__file__))
import daemon_harness  # noqa: E402

uvdosed = sys.argv[1]
START = "2024-06-21T22:30:00Z"  # 00:30 of the 22nd in Zurich


def get(port, path):
    c = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
    try:
        c.request("GET", path)
        r = c.getresponse()
        return r.status, dict(r.getheaders()), r.read()
    finally:
        c.close()


def main():
    with tempfile.TemporaryDirectory(prefix="uvdose_first_minute_") as d:
        config = daemon_harness.write_station(d)
        log_path = os.path.join(d, "uvdosed.log")
        with open(log_path, "w") as log:
            p = daemon_harness.subprocess.Popen(
                [uvdosed, "--config", config, "--clock", "simulated", "--speed", "1", "--start", START],
                stdout=log, stderr=daemon_harness.subprocess.STDOUT)
        try:
            daemon_harness.wait_logged(lambda: daemon_harness.port_of(log_path), 300, "the HTTP port", log_path, 0.1)
            port = daemon_harness.port_of(log_path)
            asked_at = time.monotonic()

            s, _, body = get(port, "/api/v1/status")
            assert s == 200, (s, body)
            status = json.loads(body)
            assert status["last_minute"] is None, "the first minute came too soon for this test: %r" % status["last_minute"]
            assert status["clock"]["virtual"] is True, status["clock"]
            assert status["clock"]["station_day"] == "2024-06-22", status["clock"]
            assert status["station"]["timezone"] == "Europe/Zurich", status["station"]

            s, _, body = get(port, "/api/v1/profiles")
            assert s == 200, (s, body)
            profiles = json.loads(body)["profiles"]
            assert [x["name"] for x in profiles] == ["walker"], profiles
            walker = profiles[0]
            assert walker["description"].startswith("outdoors all day"), walker
            assert walker["timezone"] == "Europe/Zurich" and walker["local_day"] == "2024-06-22", walker
            assert walker["skin_type"] == 2 and walker["med_jm2"] > 0, walker

            s, _, body = get(port, "/api/v1/profiles/walker")
            assert s == 200, (s, body)
            assert json.loads(body)["name"] == "walker"

            s, _, body = get(port, "/api/v1/station-days")
            assert s == 200, (s, body)
            days = json.loads(body)
            assert days["timezone"] == "Europe/Zurich" and days["to"] == "2024-06-22", days

            for path in ("/api/v1/current", "/api/v1/profiles/walker/mesh", "/api/v1/profiles/walker/vertex-doses",
                         "/api/v1/profiles/walker/map.png", "/api/v1/profiles/walker/day-doses?day=2024-06-22"):
                s, headers, body = get(port, path)
                assert s == 503, "%s: %d, wanted 503: %r" % (path, s, body[:200])
                assert headers.get("Content-Type") == "application/problem+json", (path, headers)
                assert int(headers.get("Retry-After", "0")) >= 1, (path, headers)
                assert "first minute" in json.loads(body)["detail"], (path, body)
            assert time.monotonic() - asked_at < 30, "the questions took too long to be asked before the first minute"
            s, _, body = get(port, "/api/v1/status")
            assert json.loads(body)["last_minute"] is None, "the first minute came while asking: the 503s prove nothing"

            # The first minute (22:30Z) is processed once it has passed: then the data is there.
            def processed():
                return json.loads(get(port, "/api/v1/status")[2])["minutes_processed"] >= 1
            daemon_harness.wait_logged(processed, 180, "the first minute", log_path)
            for path in ("/api/v1/current", "/api/v1/profiles/walker/vertex-doses"):
                s, _, body = get(port, path)
                assert s == 200, "%s after the first minute: %d %r" % (path, s, body[:200])
        finally:
            p.terminate()
            rc = p.wait(timeout=120)
        assert rc == 0, "uvdosed exit %d:\n%s" % (rc, open(log_path).read()[-3000:])
        # Every log line, the first ("virtual clock from ...") included, carries station time with
        # its offset; lines written before the station's zone was set once came out in bare UTC.
        stamp = re.compile(r"^\[\d{4}-\d\d-\d\d \d\d:\d\d:\d\d\.\d{3} [+-]\d\d:\d\d( \| virtual [^]]+)?\] ")
        lines = open(log_path).read().splitlines()
        assert any("virtual clock from" in line for line in lines), lines[:5]
        for line in lines:
            assert stamp.match(line), "a log line without the station's time and offset: %r" % line
    print("first minute test: OK")


if __name__ == "__main__":
    main()
