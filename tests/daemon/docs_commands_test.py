#!/usr/bin/python3
"""Every `uvdose` / `uvdosed` command line of docs/*.md, run as a process as the README's are
(doc_commands.py): each line has a plan in PLANS under its document (a line without one, a plan
without its line, or a document with command lines and no plans fails), runs in a scratch
directory beside links to config/, docs/ and bench/ in the document's order, on the synthetic
archive samples of docs/samples/, and must exit 0. Placeholder lines (F, OUT, R, M, P, DIR) run
with the values their section names; the few lines not run say why.
usage: docs_commands_test.py UVDOSE UVDOSED"""
import glob
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from doc_commands import SOURCE, Runner, document_commands, run_ok, write  # noqa: E402

runner = Runner(sys.argv[1], sys.argv[2])
uvdose = runner.uvdose

CAMPAIGN_STATIONS = ("alpha", "bravo", "charlie", "delta")


def write_campaign():
    """docs/campaigns.md's example covers 25 years of archives: this is its smallest runnable form,
    4 stations x 1 year x the 5 shipped profiles = 20 shards (the doc's `run-shard ... 17` needs
    an 18th), each a noon hour of the simulated sky on a coarse body."""
    header = "time,global,diffuse,direct_normal,reflected\n"
    for i, station in enumerate(CAMPAIGN_STATIONS):
        path = "archive/%s/minutes.csv" % station
        os.makedirs(os.path.dirname(path), exist_ok=True)
        run_ok("%s simulate-minutes --start 2025-06-23 --days 1 --seed %d --out %s.day" % (uvdose, i + 1, path))
        with open(path + ".day") as f:
            rows = f.read().splitlines()[1:]
        write(path, header + "".join(r + "\n" for r in rows if "T10:" in r or "T11:" in r))
        os.remove(path + ".day")
    profiles = ", ".join('"config/profiles/%s"' % os.path.basename(p)
                         for p in sorted(glob.glob(os.path.join(SOURCE, "config", "profiles", "*.toml"))))
    stations = "".join('\n[[station]]\nid = "%s"\nformat = "csv"\nfiles = ["archive/%s/minutes.csv"]\n'
                       'station_config = "config/uvdosed.toml"\n' % (s, s) for s in CAMPAIGN_STATIONS)
    write("campaign.toml", """name = "docs"
output = "campaign-out"
profiles = [%s]

[period]
from = 2025-06-23
to = 2025-06-24

[plan]
years_per_shard = 1

[engine]
resolution = "coarse"
directions = 32
threads = 1
%s""" % (profiles, stations))


def run_every_shard():
    """What the doc's `sbatch campaign-out/campaign.sbatch` does between plan and status: one
    array task per shard, each `uvdose campaign run-shard MANIFEST INDEX`."""
    with open("campaign-out/manifest.jsonl") as f:
        shards = sum(1 for line in f if '"index"' in line)
    assert shards >= 18, "the campaign has %d shards; the doc runs shard 17" % shards
    for index in range(shards):
        run_ok("%s campaign run-shard campaign-out/manifest.jsonl %d" % (uvdose, index))


STATION_DB = "/var/lib/uvdose/uvdose.db"
# docs/samples/woudc/stn065/ holds its two days in 2005/: a directory is searched recursively for
# --format woudc (archive/input_file.cpp, expand_inputs), so both files are read.
WOUDC_BOTH_FILES = "Files: 2  records read: 2880"
JUNE21 = "june21.csv"  # the clear day the sections' first line writes
STANDING = "bench/profiles/standing_0800_1700.toml"

PLANS = {
    "docs/archives.md": {
        "uvdose import --format woudc docs/samples/woudc/stn065/2005/ --out toronto-2005.csv": ("run", None),
        "uvdose import --format bsrn 'docs/samples/bsrn/pay??16.dat.gz' --weighting 0.1 --to-database "
        + STATION_DB: ("run-on", [STATION_DB]),
        "uvdose expose --profile config/profiles/gardener.toml --format woudc docs/samples/woudc/stn065/ "
        "--profile-time-zone America/Toronto --out out/ --report": ("run-expect", WOUDC_BOTH_FILES),
        "uvdose expose --profile config/profiles/gardener.toml --database " + STATION_DB
        + " --from 2024-01-01 --out out/": ("run-on", [STATION_DB]),
        "uvdose import --format bsrn docs/samples/bsrn/pay0616.dat.gz docs/samples/bsrn/pay0716.dat.gz "
        "--weighting 0.1 --out pay-2016.csv": ("run", None),
        "uvdose import --format toa5 docs/samples/logger/CR1000_OneMin*.dat --time-zone +01:00 --time-is end "
        "--column global=UVB_Avg,diffuse=UVBdif_Avg:mw/m2 --out roof.csv": ("run", None),
        "uvdose import --format inexes docs/samples/inexes/payerne-2009-06-22.csv --out payerne-2009-06-22.csv":
            ("run", None),
        "uvdose import FILES... --format FORMAT [--out minutes.csv] [--to-database uvdose.db] [options]":
            ("skip", "the synopsis of `uvdose import`: FILES and FORMAT are placeholders; every format runs above"),
        "uvdose expose --profile config/profiles/construction_worker.toml --format bsrn 'docs/samples/bsrn/pay*.dat.gz' "
        "--weighting 0.1 --out out/pay-2016 --report": ("run", None),
        "uvdose expose --profile config/profiles/beach_leisure.toml --database " + STATION_DB
        + " --from 2025-06-01 --to 2025-09-01 --out out/summer-2025": ("run-on", [STATION_DB]),
        "uvdose expose --profile config/profiles/gardener.toml --format woudc docs/samples/woudc/stn065/ "
        "--profile-time-zone America/Toronto --out out/toronto --report": ("run-expect", WOUDC_BOTH_FILES),
    },
    "docs/campaigns.md": {
        "uvdose campaign plan campaign.toml": ("run", write_campaign),
        "uvdose campaign status campaign-out/manifest.jsonl": ("run", run_every_shard),
        "uvdose campaign merge campaign-out/manifest.jsonl": ("run", None),
        "uvdose campaign run campaign.toml --jobs 8": ("run", None),
        "uvdose campaign run-shard campaign-out/manifest.jsonl 17": ("run", None),
    },
    "docs/instruments.md": {
        "uvdose poll --config config/uvdosed.toml --once": ("run", None),
        "uvdose simulate-instrument --protocol modbus-tcp --port 1502": ("server", 1502),
        "uvdose poll --config config/examples/modbus-tcp.toml": ("client", True),
        "uvdose simulate-instrument --protocol modbus-rtu --link /tmp/uvdose-rtu": ("server", "/tmp/uvdose-rtu"),
        "uvdose poll --config config/examples/modbus-rtu.toml": ("client", True),
        "uvdose simulate-instrument --protocol serial --link /tmp/uvdose-serial": ("server", "/tmp/uvdose-serial"),
        "uvdose poll --config config/examples/serial-logger.toml --json": ("client", True),
        "uvdose simulate-instrument --preset kipp-zonen-smp --link /tmp/uvdose-smp": ("server", "/tmp/uvdose-smp"),
        "uvdose poll --config config/examples/kipp-zonen-smp.toml --once --explain": ("client", False),
        "uvdose instruments presets": ("run", None),
        "uvdose instruments show kipp-zonen-smp": ("run", None),
    },
    "docs/performance.md": {
        "build/bench/bin/uvdose expose --profile config/profiles/construction_worker.toml --irradiance "
        "build/bench/bench-data/payerne_2015_2024_minutes.csv --station config/uvdosed.toml --out "
        "build/bench/bench-data/expose-decade --resolution standard --threads 2 --cache-dir build/bench/vf-cache "
        "--no-progress --no-render --report":
            ("skip", "the decade benchmark: 5.3 M minutes written by bench_archives --decade, a Release bench build, "
                     "minutes of CPU (make bench)"),
        "/usr/bin/time -f '%e %U %S %M' build/test/bin/uvdose import --format F FILES [options] --out out.csv":
            ("skip", "the template of the import benchmark (a year per format, F and FILES placeholders); each "
                     "format's import runs as written in docs/archives.md"),
        "uvdose simulate-minutes --start 2025-06-21 --days 1 --cloudiness 0 --out june21.csv": ("run", None),
        "uvdose expose --profile P --irradiance june21.csv --station config/uvdosed.toml --resolution R --threads 2 "
        "--cache-dir DIR --no-render --no-progress --out res_P_R":
            ("run-as", ({"P": STANDING, "R": "coarse", "DIR": "vf-cache"}, None)),
    },
    "docs/reliability.md": {
        "17 3 * * * _uvdose uvdose backup --config /etc/uvdose/uvdosed.toml --dir /var/backups/uvdose --keep 14":
            ("run-on", ["/etc/uvdose/uvdosed.toml", "+database", "/var/backups/uvdose"]),
    },
    "docs/reports.md": {
        "uvdose simulate-minutes --start 2026-06-01 --days 3 --out june.csv": ("run", None),
        "uvdose import --format csv june.csv --station config/uvdosed.toml --to-database station.db": ("run", None),
        "uvdose report --database station.db --time-zone Europe/Zurich --month 2026-06": ("run", None),
        "uvdose report --database station.db --time-zone Europe/Zurich --month 2026-06 --output public/": ("run", None),
        "uvdose report --database station.db --time-zone Europe/Zurich --year 2026 --output public/": ("run", None),
        "uvdose report --database station.db --time-zone Europe/Zurich --day 2026-06-02 --output public/":
            ("run", None),
        "uvdose report --config /etc/uvdose/uvdosed.toml --month 2026-06":
            ("run-on", ["/etc/uvdose/uvdosed.toml", "+database"]),
    },
    "docs/validation.md": {
        "uvdose simulate-minutes --start 2025-06-21 --days 1 --cloudiness 0 --out june21.csv": ("run", None),
        "uvdose simulate-minutes --start 2025-01-01 --days 365 --out year2025.csv": ("run", None),
        "uvdose expose --profile %s --irradiance F --station config/uvdosed.toml --resolution full --out OUT "
        "--no-render" % STANDING: ("run-as", ({"F": JUNE21, "OUT": "out-full"}, None)),
        "uvdose expose --profile %s --irradiance F --station config/uvdosed.toml --resolution coarse --threads 2 "
        "--no-render --out OUT" % STANDING: ("run-as", ({"F": JUNE21, "OUT": "out-coarse"}, None)),
        "uvdose expose --profile %s --irradiance F --station config/uvdosed.toml --resolution R --threads 2 "
        "--no-render --sky-model M --out OUT" % STANDING:
            ("run-as", ({"F": JUNE21, "R": "coarse", "M": "brunger_hooper", "OUT": "out-aniso"}, None)),
        "uvdose expose --profile %s --irradiance june21.csv --station config/uvdosed.toml --no-render --cache-dir DIR "
        "--threads 2 --resolution coarse --out june_mc --uncertainty-runs 100" % STANDING:
            ("skip", "100 Monte Carlo runs of the day, each re-seeding the view factors: 134 s of CPU on the coarse "
                     "body in the debug build (measured), more under the sanitizers; the Monte Carlo "
                     "check runs small in the tests of tests/expose/expose_uncertainty_test.cpp"),
    },
}


def main():
    documents = sorted("docs/" + os.path.basename(p) for p in glob.glob(os.path.join(SOURCE, "docs", "*.md")))
    with_lines = [d for d in documents if document_commands(d)]
    unplanned = [d for d in with_lines if d not in PLANS]
    assert not unplanned, "documents with command lines and no plans: %r" % unplanned
    stale = [d for d in PLANS if d not in with_lines]
    assert not stale, "plans of documents with no command lines (any more): %r" % stale
    for document in with_lines:
        print("== %s" % document)
        runner.run_document(document, document_commands(document), PLANS[document])
    print("docs/*.md commands: OK (%d documents)" % len(with_lines))


if __name__ == "__main__":
    main()
