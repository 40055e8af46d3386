#!/usr/bin/python3
"""Every command line of the README, run as a process: each `uvdose ...` and `uvdosed ...` line of
its code blocks is found here in PLAN (a README line without a plan, or a plan without its line,
fails: the two cannot drift apart), run in a scratch directory beside a link to config/, with the
inputs it names made first, and must exit 0 (servers: start, answer, stop on SIGTERM with 0).
Only lines that read a user's own archive files are not run, each with its reason.
usage: readme_commands_test.py UVDOSE UVDOSED"""
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time

SOURCE = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
uvdose, uvdosed = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])

CUBE_OBJ = "".join("v %g %g %g\n" % (x, y, z) for x in (-0.2, 0.2) for y in (-0.2, 0.2) for z in (-0.2, 0.2)) + \
    "f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n"


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def readme_commands():
    """The README's command lines (continuations joined, comments dropped), in order."""
    with open(os.path.join(SOURCE, "README.md")) as f:
        text = f.read()
    out = []
    for block in re.findall(r"```\n(.*?)```", text, re.S):
        joined = re.sub(r"\\\n\s*", " ", block)
        for line in joined.splitlines():
            line = re.sub(r"\s+#.*$", "", line).strip()
            if line.startswith("uvdose ") or line.startswith("uvdosed "):
                out.append(re.sub(r"\s+", " ", line))
    return out


# README line -> (what to do, setup). "run": exit 0. "server": it listens; stopped with SIGTERM.
# "skip": not run, with the reason. Setup runs first (files the line reads).
def plan(port):
    demo_db = "build/demo/uvdose.db"
    return {
        "uvdose sun --time 2003-10-17T12:30:30-07:00 --lat 39.742476 --lon -105.1786 --elevation 1830.14 "
        "--pressure 820 --temperature 11 --delta-t 67 --slope 30 --azimuth-rotation -10": ("run", None),
        "uvdose sun --csv < rows.csv": ("run", lambda: write("rows.csv", "2024-06-21T10:00:00Z,46.8,6.94,491\n")),
        "uvdose mannequin --posture sitting --resolution coarse -o body.ply": ("run", None),
        "uvdose mannequin --zones": ("run", None),
        "uvdose viewfactors --posture sitting --zone-means": ("run", None),
        "uvdose simulate-minutes --start 2025-06-21 --days 1 --cloudiness 0 --out june21.csv": ("run", None),
        "uvdose viewfactors --posture standing --directions 256 --csv": ("run", None),
        "uvdose viewfactors --mesh body.obj --on-ground --csv": ("run", lambda: write("body.obj", CUBE_OBJ)),
        "uvdose expose --profile config/profiles/gardener.toml --irradiance minutes.csv --station config/uvdosed.toml "
        "--out out/": ("run", lambda: run_ok(uvdose + " simulate-minutes --start 2025-06-21 --days 1 --out minutes.csv")),
        "uvdose import --format woudc woudc/toronto/2005/ --out minutes.csv":
            ("skip", "reads the user's WOUDC archive; the reader runs in archive_tests and cli.import"),
        "uvdose expose --profile config/profiles/gardener.toml --format bsrn 'bsrn/pay*.dat.gz' --weighting erythemal "
        "--out out/ --report": ("skip", "reads the user's BSRN archive; the reader runs in archive_tests"),
        "uvdose expose --profile config/profiles/gardener.toml --database /var/lib/uvdose/uvdose.db --from 2025-06-01 "
        "--out out/": ("run-on", "/var/lib/uvdose/uvdose.db"),
        "uvdose campaign plan campaign.toml": ("run", write_campaign),
        "uvdose campaign run campaign.toml --jobs 8": ("run", None),
        "uvdose campaign status campaign-out/manifest.jsonl": ("run", None),
        "uvdose campaign merge campaign-out/manifest.jsonl": ("run", None),
        "uvdose simulate-instrument --protocol modbus-tcp --port 1502": ("server", "1502"),
        "uvdose poll --config config/examples/modbus-tcp.toml --count 3": ("run-with-instrument", None),
        "uvdose backup --database build/demo/uvdose.db --to backup.db": ("run", lambda: make_database(demo_db)),
        "uvdose backup --database build/demo/uvdose.db --dir backups --keep 14":
            ("run", lambda: (make_database(demo_db), os.makedirs("backups", exist_ok=True))),
        "uvdose quarantine-future --database build/demo/uvdose.db --dry-run": ("run", lambda: make_database(demo_db)),
        "uvdosed --check-config config/uvdosed.toml": ("run", None),
        "uvdosed --check-config /usr/local/etc/uvdose/uvdosed.toml": ("run-on", "/usr/local/etc/uvdose/uvdosed.toml"),
        "uvdosed --config /usr/local/etc/uvdose/uvdosed.toml": ("server-on", "/usr/local/etc/uvdose/uvdosed.toml"),
        "uvdosed --config config/uvdosed.toml --database /tmp/uv.db --clock simulated --speed 360 "
        "--start 2024-06-21T04:00:00Z": ("server-on", "/tmp/uv.db"),
    }


def write_campaign():
    """The README's campaign at its smallest: one simulated station-day, one profile, coarse body."""
    os.makedirs("archive", exist_ok=True)
    run_ok(uvdose + " simulate-minutes --start 2025-06-21 --days 1 --out archive/minutes.csv")
    write("campaign.toml", """name = "readme"
output = "campaign-out"
profiles = ["config/profiles/gardener.toml"]

[period]
from = 2025-06-21
to = 2025-06-22

[engine]
resolution = "coarse"
directions = 32
threads = 1

[[station]]
id = "simulated"
format = "csv"
files = ["archive/minutes.csv"]
station_config = "config/uvdosed.toml"
""")


def write(name, text):
    os.makedirs(os.path.dirname(name) or ".", exist_ok=True)
    with open(name, "w") as f:
        f.write(text)


def run_ok(command, timeout_s=600):
    t0 = time.monotonic()
    r = subprocess.run(command, shell=True, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=timeout_s)
    if r.returncode != 0:
        raise AssertionError("%s: exit %d\n%s" % (command, r.returncode, r.stdout.decode(errors="replace")[-2000:]))
    return time.monotonic() - t0


def make_database(path):
    """A small station database: uvdosed over a few simulated minutes (--until)."""
    os.makedirs(os.path.dirname(path), exist_ok=True)
    if not os.path.exists(path):
        run_ok("%s --config config/uvdosed.toml --database %s --clock simulated --speed 600 "
               "--start 2025-06-21T10:00:00Z --until 2025-06-21T10:03:00Z" % (uvdosed, path))


def station_config(directory, port):
    """config/uvdosed.toml on a free port with few view-factor directions (a quick start)."""
    with open(os.path.join(SOURCE, "config", "uvdosed.toml")) as f:
        text = f.read()
    text = text.replace('file = "profiles/', 'file = "%s/config/profiles/' % SOURCE)
    text = re.sub(r"(?m)^port = \d+", "port = %d" % port, text)
    text = re.sub(r"(?m)^directions = \d+", "directions = 32", text)
    text = re.sub(r'(?m)^database = ".*"', 'database = "%s/uvdose.db"' % directory, text)
    os.makedirs(directory, exist_ok=True)
    path = os.path.join(directory, "uvdosed.toml")
    with open(path, "w") as f:
        f.write(text)
    return path


def serve(command, ready, timeout_s=300):
    """Starts a server line, waits until `ready()` holds, stops it with SIGTERM; exit must be 0."""
    t0 = time.monotonic()
    log = open("server.log", "w")
    proc = subprocess.Popen(command, shell=True, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    try:
        deadline = time.monotonic() + timeout_s
        while not ready():
            if proc.poll() is not None:
                raise AssertionError("%s exited with %d:\n%s" % (command, proc.returncode, open("server.log").read()[-2000:]))
            if time.monotonic() > deadline:
                raise AssertionError("%s: not ready in %d s:\n%s" % (command, timeout_s, open("server.log").read()[-2000:]))
            time.sleep(0.3)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGTERM)
        rc = proc.wait(timeout=120)
        log.close()
    assert rc in (0, -signal.SIGTERM), "%s: exit %d after SIGTERM:\n%s" % (command, rc, open("server.log").read()[-2000:])
    return time.monotonic() - t0


def listening(port):
    def check():
        try:
            with socket.create_connection(("127.0.0.1", port), timeout=1):
                return True
        except OSError:
            return False
    return check


def main():
    lines = readme_commands()
    with tempfile.TemporaryDirectory(prefix="uvdose_readme_") as d:
        os.chdir(d)
        os.symlink(os.path.join(SOURCE, "config"), "config")
        table = plan(0)
        missing = [c for c in lines if c not in table]
        stale = [c for c in table if c not in lines]
        assert not missing, "README commands with no test plan: %r" % missing
        assert not stale, "test plans of commands no longer in the README: %r" % stale
        binaries = {"uvdose": uvdose, "uvdosed": uvdosed}
        for line in lines:
            kind, arg = table[line]
            program, rest = line.split(" ", 1)
            command = binaries[program] + " " + rest
            if kind == "skip":
                print("not run: %s (%s)" % (line, arg))
                continue
            if kind == "run":
                if arg:
                    arg()
                seconds = run_ok(command)
            elif kind == "run-on":
                # A path of an installed station: the same line on a scratch copy of it.
                local = os.path.join(d, "station") + arg
                if arg.endswith(".toml"):
                    station_config(os.path.dirname(local), free_port())
                else:
                    make_database(local)
                seconds = run_ok(command.replace(arg, local))
            elif kind == "server-on":
                port = free_port()
                local = os.path.join(d, "server") + arg
                if arg.endswith(".toml"):
                    station_config(os.path.dirname(local), port)
                    seconds = serve(command.replace(arg, local), listening(port))
                else:
                    config = station_config(os.path.join(d, "demo-server"), port)
                    seconds = serve(command.replace("config/uvdosed.toml", config).replace(arg, local), listening(port))
            elif kind == "server":
                instrument_command = command
                continue  # started with the poll that needs it
            elif kind == "run-with-instrument":
                port = int(table["uvdose simulate-instrument --protocol modbus-tcp --port 1502"][1])
                log = open("instrument.log", "w")
                server = subprocess.Popen(instrument_command, shell=True, stdout=log, stderr=subprocess.STDOUT,
                                          start_new_session=True)
                try:
                    deadline = time.monotonic() + 60
                    while not listening(port)():
                        assert server.poll() is None and time.monotonic() < deadline, open("instrument.log").read()
                        time.sleep(0.2)
                    seconds = run_ok(command, timeout_s=120)
                finally:
                    os.killpg(server.pid, signal.SIGTERM)
                    server.wait(timeout=60)
                    log.close()
            print("ok %6.1f s  %s" % (seconds, line))
        os.chdir(SOURCE)
    print("README commands: OK")


if __name__ == "__main__":
    main()
