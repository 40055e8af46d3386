#!/usr/bin/python3
"""Every command line of the README, run as a process: each `uvdose ...` and `uvdosed ...` line of
its code blocks is found here in PLAN (a README line without a plan, or a plan without its line,
fails: the two cannot drift apart), run in a scratch directory beside links to config/, docs/ and
bench/, with the inputs it names made first, and must exit 0 (servers: start, answer, stop on
SIGTERM with 0). The archive lines read the synthetic samples of docs/samples/. The harness is
doc_commands.py (shared with docs_commands_test.py, which runs docs/*.md).
usage: readme_commands_test.py UVDOSE UVDOSED"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from doc_commands import Runner, document_commands, run_ok, write  # noqa: E402

runner = Runner(sys.argv[1], sys.argv[2])
uvdose = runner.uvdose


# README line -> (what to do, setup). "run": exit 0. "server": it listens; stopped with SIGTERM.
# "skip": not run, with the reason. Setup runs first (files the line reads). Kinds: doc_commands.py.
def plan():
    demo_db = "build/demo/uvdose.db"
    return {
        "uvdose sun --time 2003-10-17T12:30:30-07:00 --lat 39.742476 --lon -105.1786 --elevation 1830.14 "
        "--pressure 820 --temperature 11 --delta-t 67 --slope 30 --azimuth-rotation -10": ("run", None),
        "uvdose sun --csv < docs/samples/sun/rows.csv": ("run", None),
        "uvdose mannequin --posture sitting --resolution coarse -o body.ply": ("run", None),
        "uvdose mannequin --zones": ("run", None),
        "uvdose viewfactors --posture sitting --zone-means": ("run", None),
        "uvdose simulate-minutes --start 2025-06-21 --days 1 --cloudiness 0 --out june21.csv": ("run", None),
        "uvdose viewfactors --posture standing --directions 256 --csv": ("run", None),
        "uvdose viewfactors --mesh docs/samples/mesh/box.obj --on-ground --csv": ("run", None),
        "uvdose expose --profile config/profiles/gardener.toml --irradiance june21.csv --station config/uvdosed.toml "
        "--out out/": ("run", None),
        "uvdose import --format woudc docs/samples/woudc/stn065/2005/ --out toronto.csv": ("run", None),
        "uvdose expose --profile config/profiles/gardener.toml --format bsrn 'docs/samples/bsrn/pay*.dat.gz' "
        "--weighting 0.1 --out out/ --report": ("run", None),
        "uvdose expose --profile config/profiles/gardener.toml --database /var/lib/uvdose/uvdose.db --from 2025-06-01 "
        "--out out/": ("run-on", "/var/lib/uvdose/uvdose.db"),
        "uvdose campaign plan campaign.toml": ("run", write_campaign),
        "uvdose campaign run campaign.toml --jobs 8": ("run", None),
        "uvdose campaign status campaign-out/manifest.jsonl": ("run", None),
        "uvdose campaign merge campaign-out/manifest.jsonl": ("run", None),
        "uvdose simulate-instrument --protocol modbus-tcp --port 1502": ("server", 1502),
        "uvdose poll --config config/examples/modbus-tcp.toml --count 3": ("client", False),
        "uvdose backup --database build/demo/uvdose.db --to backup.db": ("run", lambda: runner.make_database(demo_db)),
        "uvdose backup --database build/demo/uvdose.db --dir backups --keep 14":
            ("run", lambda: (runner.make_database(demo_db), os.makedirs("backups", exist_ok=True))),
        "uvdose quarantine-future --database build/demo/uvdose.db --dry-run": ("run", lambda: runner.make_database(demo_db)),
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



def main():
    runner.run_document("README.md", document_commands("README.md"), plan())
    print("README commands: OK")


if __name__ == "__main__":
    main()
