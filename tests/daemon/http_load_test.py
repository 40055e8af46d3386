#!/usr/bin/python3
"""Load on uvdosed's HTTP server: event-stream clients and API pollers (status, current, profiles,
history, metrics, map.png, the 3D viewer's mesh and vertex-doses, the alert groups) and viewers
dragging the time slider (replays of the stored day) at once for a while, against the default simulated station in virtual time. Passes when no request failed, every
stream received every minute of the load in order (after the load, each stream is read until it
has the last minute processed: delivery may lag under load, but nothing may be dropped), and the
minute loop kept every minute (SQLite holds each minute of the span once, none 'missing'; the loop
stayed within a bound of the virtual clock and caught up once the load ended). Prints p50/p99
latency per endpoint and overall, and the loop's mean work per minute before and during the load
(from /metrics).
usage: http_load_test.py UVDOSED [--streams N] [--pollers N] [--sliders N] [--duration S] [--speed X] [--json FILE]"""
import argparse
import calendar
import http.client
import json
import os
import platform
import random
import socket
import sys
import tempfile
import threading
import time

sys.path.insert(0, os.path.dirname(__file__))
import daemon_harness  # noqa: E402
import web_harness  # noqa: E402

START = "2024-06-21T07:00:00Z"  # 09:00 local: every profile's dose grows, so every map changes
PROFILES = ["construction_worker", "gardener", "office_lunch_break", "beach_leisure", "mountain_guide_snow"]


def unix_of(iso):
    """Unix seconds of the daemon's ISO 8601 UTC text (2024-06-21T07:00:00Z)."""
    return calendar.timegm(time.strptime(iso, "%Y-%m-%dT%H:%M:%SZ"))


def percentile(sorted_values, q):
    if not sorted_values:
        return float("nan")
    i = min(len(sorted_values) - 1, max(0, int(round(q * (len(sorted_values) - 1)))))
    return sorted_values[i]


class Results:
    def __init__(self):
        self.lock = threading.Lock()
        self.latency = {}   # endpoint -> [seconds]
        self.errors = []    # (endpoint, what)
        self.stream_minutes = []  # per stream: number of minute events
        self.stream_gaps = []     # (stream, previous id, id) where ids were not consecutive minutes
        self.stream_short = []    # (stream, last id) for streams that never reached the drain target
        self.drain_target = None  # the last minute id processed during the load, set after it ends
        self.drain = threading.Event()
        self.replays_busy = 0     # slider requests told to come back (503 with Retry-After)

    def record(self, endpoint, seconds):
        with self.lock:
            self.latency.setdefault(endpoint, []).append(seconds)

    def error(self, endpoint, what):
        with self.lock:
            if len(self.errors) < 1000:
                self.errors.append((endpoint, what))


def slider(port, stop, results, seed):
    """A viewer dragging the time slider: the day replayed to a random stored minute of a random
    profile, twice a second. The server replays one at a time; "busy" (503 with Retry-After) is
    an answer, counted apart, after which the client waits as told. Anything else is an error."""
    rng = random.Random(1000 + seed)
    while not stop.is_set():
        profile = rng.choice(PROFILES)
        c = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
        try:
            c.request("GET", "/api/v1/profiles/%s/vertex-doses" % profile)
            live = json.loads(c.getresponse().read())
            start = unix_of(live["day_start"])
            now = unix_of(live["minute"])
            minute = time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime(rng.randrange(start, now + 60, 60)))
            t0 = time.monotonic()
            c.request("GET", "/api/v1/profiles/%s/vertex-doses?minute=%s" % (profile, minute))
            r = c.getresponse()
            body = r.read()
            if r.status == 200 and json.loads(body)["replayed"]:
                results.record("vertex-doses?minute", time.monotonic() - t0)
            elif r.status == 503 and r.getheader("Retry-After"):
                with results.lock:
                    results.replays_busy += 1
                stop.wait(float(r.getheader("Retry-After")))
            else:
                results.error("vertex-doses?minute", "HTTP %d %r" % (r.status, body[:120]))
        except (OSError, http.client.HTTPException, ValueError, KeyError) as e:
            results.error("vertex-doses?minute", repr(e))
        finally:
            c.close()
        stop.wait(0.5)


def poller(port, stop, results, seed):
    """One API client: keep-alive connection, the dashboard's requests in a random order with a
    short think time, reconnecting whenever the server closes the connection."""
    rng = random.Random(seed)
    conn = None
    while not stop.is_set():
        profile = rng.choice(PROFILES)
        endpoint, path = rng.choice([
            ("status", "/api/v1/status"), ("current", "/api/v1/current"), ("profiles", "/api/v1/profiles"),
            ("history", "/api/v1/history?limit=120"), ("metrics", "/metrics"),
            ("map.png", "/api/v1/profiles/%s/map.png?view=%s" % (profile, rng.choice(["front", "back"]))),
            # The 3D viewer's requests: the posed body and the minute's vertex doses.
            ("mesh", "/api/v1/profiles/%s/mesh" % profile),
            ("vertex-doses", "/api/v1/profiles/%s/vertex-doses" % profile),
            ("alerts", "/api/v1/alerts?active=1&limit=1000")])
        t0 = time.monotonic()
        try:
            if conn is None:
                conn = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
            conn.request("GET", path)
            r = conn.getresponse()
            body = r.read()
            elapsed = time.monotonic() - t0
            if r.status != 200 or not body:
                results.error(endpoint, "HTTP %d %r" % (r.status, body[:120]))
            else:
                results.record(endpoint, elapsed)
            if r.getheader("Connection", "").lower() == "close":
                conn.close()
                conn = None
        except (http.client.RemoteDisconnected, BrokenPipeError, ConnectionResetError) as e:
            # The server may close an idle keep-alive connection just as a request goes out:
            # retry once on a fresh connection; a second failure is an error.
            conn.close()
            conn = None
            try:
                c = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
                c.request("GET", path)
                r = c.getresponse()
                body = r.read()
                elapsed = time.monotonic() - t0
                if r.status != 200 or not body:
                    results.error(endpoint, "HTTP %d after reconnect" % r.status)
                else:
                    results.record(endpoint, elapsed)
                c.close()
            except (OSError, http.client.HTTPException) as e2:
                results.error(endpoint, "%s, then %s" % (e, e2))
        except (OSError, http.client.HTTPException) as e:
            results.error(endpoint, repr(e))
            if conn:
                conn.close()
            conn = None
        stop.wait(rng.uniform(0.05, 0.25))
    if conn:
        conn.close()


def streamer(port, stop, results, index, connected, drain_deadline_s=45):
    """One EventSource-like client: reads /api/v1/events and checks that the minute ids it gets
    are consecutive minutes (the server must not drop events for a busy client). When the load
    ends it goes on reading until it has the last minute processed during the load: delivery to
    2 x 100 clients on two loaded cores may run seconds late, which is allowed; a lost event is not."""
    minutes = 0
    last = None
    try:
        sock = socket.create_connection(("127.0.0.1", port), timeout=40)
        sock.sendall(b"GET /api/v1/events HTTP/1.1\r\nHost: 127.0.0.1\r\nAccept: text/event-stream\r\n\r\n")
        buffer = b""
        head_done = False
        connected.release()
        deadline = None
        while True:
            if results.drain.is_set():
                if last is not None and last >= results.drain_target:
                    break
                deadline = deadline or time.monotonic() + drain_deadline_s
                if time.monotonic() > deadline:
                    with results.lock:
                        results.stream_short.append((index, last))
                    break
            chunk = sock.recv(65536)
            if not chunk:
                results.error("events", "stream %d closed by the server" % index)
                break
            buffer += chunk
            if not head_done:
                if b"\r\n\r\n" not in buffer:
                    continue
                head, buffer = buffer.split(b"\r\n\r\n", 1)
                if not head.startswith(b"HTTP/1.1 200"):
                    results.error("events", "stream %d: %r" % (index, head[:100]))
                    break
                head_done = True
            # Chunked transfer encoding wraps the SSE text; ids are found in it regardless of the
            # chunk boundaries because an event is written in one chunk.
            while b"\n\n" in buffer:
                block, buffer = buffer.split(b"\n\n", 1)
                event_id, event_type = None, None
                for line in block.split(b"\n"):
                    if line.startswith(b"id: "):
                        event_id = int(line[4:])
                    elif line.startswith(b"event: "):
                        event_type = line[7:].strip()
                if event_type == b"minute" and event_id is not None:
                    if last is not None and event_id != last + 60:
                        with results.lock:
                            results.stream_gaps.append((index, last, event_id))
                    last = event_id
                    minutes += 1
        sock.close()
    except OSError as e:
        if not stop.is_set():
            results.error("events", "stream %d: %r" % (index, e))
        connected.release()
    with results.lock:
        results.stream_minutes.append(minutes)


def loop_work_s(daemon):
    """(sum, count) of the loop's work per minute, from the histogram in /metrics."""
    status, _, body = daemon.get("/metrics")
    assert status == 200, status
    text = body.decode()
    values = {}
    for line in text.splitlines():
        for name in ("uvdose_loop_duration_seconds_sum", "uvdose_loop_duration_seconds_count"):
            if line.startswith(name + " "):
                values[name] = float(line.split()[1])
    return values["uvdose_loop_duration_seconds_sum"], values["uvdose_loop_duration_seconds_count"]


def mean_between(a, b):
    return round(1000 * (b[0] - a[0]) / (b[1] - a[1]), 1) if b[1] > a[1] else None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("uvdosed")
    ap.add_argument("--streams", type=int, default=100)
    ap.add_argument("--pollers", type=int, default=100)
    ap.add_argument("--duration", type=float, default=60)
    ap.add_argument("--speed", type=float, default=60, help="virtual seconds per real second")
    ap.add_argument("--http-threads", type=int, default=16)
    ap.add_argument("--sliders", type=int, default=2, help="viewers dragging the time slider (replays)")
    ap.add_argument("--max-lag-min", type=float, default=10,
                    help="allowed lag of the loop behind virtual time during the load (ASan build, loaded machine)")
    ap.add_argument("--catch-up-s", type=float, default=60,
                    help="real seconds the loop may take after the load to be within a minute of the clock")
    ap.add_argument("--json", help="write the figures to this file")
    a = ap.parse_args()

    with tempfile.TemporaryDirectory(prefix="uvdose_load_") as d:
        config = web_harness.write_default_station(d, http_threads=a.http_threads)
        daemon = web_harness.Daemon(a.uvdosed, config, START, a.speed)
        try:
            daemon.wait_for_minutes(2, timeout_s=300)
            results = Results()
            stop = threading.Event()
            connected = threading.Semaphore(0)
            threads = [threading.Thread(target=streamer, args=(daemon.port, stop, results, i, connected), daemon=True)
                       for i in range(a.streams)]
            for t in threads:
                t.start()
            for _ in range(a.streams):  # every stream is open before the clock of the test starts
                connected.acquire(timeout=60)
            pollers = [threading.Thread(target=poller, args=(daemon.port, stop, results, i), daemon=True)
                       for i in range(a.pollers)]
            pollers += [threading.Thread(target=slider, args=(daemon.port, stop, results, i), daemon=True)
                        for i in range(a.sliders)]
            before = daemon.get_json("/api/v1/status")
            work_before = loop_work_s(daemon)
            t_start = time.monotonic()
            for t in pollers:
                t.start()
            max_lag = 0.0
            # The main thread samples the loop's progress against the virtual clock meanwhile.
            while time.monotonic() - t_start < a.duration:
                time.sleep(1.0)
                s = daemon.get_json("/api/v1/status")
                expected = a.speed * (time.monotonic() - t_start) / 60.0
                max_lag = max(max_lag, expected - (s["minutes_processed"] - before["minutes_processed"]))
            stop.set()
            t_end = time.monotonic()
            after = daemon.get_json("/api/v1/status")
            work_during = loop_work_s(daemon)
            for t in pollers:
                t.join(timeout=60)
            # Every stream must now get every minute up to the last one processed in the load.
            results.drain_target = int(unix_of(after["last_minute"]))
            results.drain.set()
            for t in threads:
                t.join(timeout=90)  # a stream wakes at the next event or keep-alive (<= 15 s)
            elapsed = t_end - t_start
            final_lag = a.speed * elapsed / 60.0 - (after["minutes_processed"] - before["minutes_processed"])
            # With the load gone, the loop must catch up with the virtual clock.
            t_caught = None
            while time.monotonic() - t_end < a.catch_up_s:
                s = daemon.get_json("/api/v1/status")
                lag = a.speed * (time.monotonic() - t_start) / 60.0 - (s["minutes_processed"] - before["minutes_processed"])
                if lag <= 1.0:
                    t_caught = time.monotonic() - t_end
                    break
                time.sleep(0.5)
        finally:
            rc = daemon.stop()
        assert rc == 0, "uvdosed exit %d:\n%s" % (rc, daemon.log_text()[-3000:])

        # The archive: every minute from before the load to its end, once, and none missing.
        first = daemon_harness.db_rows(daemon.db_path, "SELECT min(minute_utc) FROM minute")[0][0]
        last = daemon_harness.db_rows(daemon.db_path, "SELECT max(minute_utc) FROM minute")[0][0]
        n, distinct = daemon_harness.db_rows(daemon.db_path, "SELECT count(*), count(DISTINCT minute_utc) FROM minute")[0]
        missing = daemon_harness.db_rows(daemon.db_path, "SELECT count(*) FROM minute WHERE status = 'missing'")[0][0]
        samples = sorted(r[0] for r in daemon_harness.db_rows(daemon.db_path, "SELECT sample_count FROM minute"))

    all_latency = sorted(x for v in results.latency.values() for x in v)
    requests = len(all_latency)
    figures = {
        "machine": "%s, %d cores, %s" % (platform.node(), os.cpu_count(), platform.platform()),
        "streams": a.streams, "pollers": a.pollers, "duration_s": round(elapsed, 1), "speed": a.speed,
        "requests": requests, "requests_per_s": round(requests / elapsed, 1), "errors": len(results.errors),
        "p50_ms": round(1000 * percentile(all_latency, 0.50), 2),
        "p99_ms": round(1000 * percentile(all_latency, 0.99), 2),
        "max_ms": round(1000 * (all_latency[-1] if all_latency else float("nan")), 2),
        "per_endpoint": {k: {"n": len(v), "p50_ms": round(1000 * percentile(sorted(v), 0.5), 2),
                             "p99_ms": round(1000 * percentile(sorted(v), 0.99), 2)}
                         for k, v in sorted(results.latency.items())},
        "minutes_stored": n, "minutes_in_span": (last - first) // 60 + 1, "minutes_missing": missing,
        "minutes_during_load": after["minutes_processed"] - before["minutes_processed"],
        "max_loop_lag_min": round(max_lag, 2), "final_loop_lag_min": round(final_lag, 2),
        "catch_up_s": None if t_caught is None else round(t_caught, 1),
        "loop_work_ms_before": mean_between((0.0, 0.0), work_before),
        "loop_work_ms_during": mean_between(work_before, work_during),
        "samples_per_minute_min": samples[0] if samples else None,
        "samples_per_minute_median": samples[len(samples) // 2] if samples else None,
        "stream_minute_events_min": min(results.stream_minutes) if results.stream_minutes else 0,
        "stream_gaps": len(results.stream_gaps), "streams_short": len(results.stream_short),
        "sliders": a.sliders, "replays": len(results.latency.get("vertex-doses?minute", [])),
        "replays_busy": results.replays_busy,
    }
    print(json.dumps(figures, indent=2))
    if a.json:
        with open(a.json, "w") as f:
            json.dump(figures, f, indent=2)

    assert not results.errors, results.errors[:10]
    assert len(results.stream_minutes) == a.streams, (len(results.stream_minutes), a.streams)
    assert not results.stream_gaps, results.stream_gaps[:10]
    assert not results.stream_short, ("streams that never got the last minute of the load", results.stream_short[:10])
    # Each stream got the minutes of the load (it connected up to one minute before it started).
    assert figures["stream_minute_events_min"] >= figures["minutes_during_load"], figures
    assert n == distinct == (last - first) // 60 + 1, (n, distinct, first, last)
    assert missing == 0, "%d minutes 'missing' under load" % missing
    assert figures["minutes_during_load"] >= a.speed * elapsed / 60.0 - a.max_lag_min, figures
    assert max_lag <= a.max_lag_min, "the loop fell %.1f virtual minutes behind" % max_lag
    assert t_caught is not None, "the loop did not catch up within %.0f s after the load" % a.catch_up_s
    for endpoint in ("status", "current", "profiles", "history", "metrics", "map.png"):
        assert results.latency.get(endpoint), "no successful %s request" % endpoint
    print("http load test: OK, p50 %.1f ms, p99 %.1f ms over %d requests; %d minutes kept, none missing" % (
        figures["p50_ms"], figures["p99_ms"], requests, figures["minutes_during_load"]))


if __name__ == "__main__":
    main()
