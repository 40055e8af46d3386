"""Runs the `uvdose` / `uvdosed` command lines of a Markdown document's code blocks from a plan
(shared by readme_commands_test.py and docs_commands_test.py): a line without a plan, or a plan
without its line, fails, so a document and its test cannot drift apart. Each document runs in a
scratch directory beside links to config/, docs/ and bench/ (its commands name them as from the
top of a clone), its lines in order, so a line may read what an earlier line of it wrote.

A plan maps the line (continuations joined, comments dropped, spaces collapsed) to (kind, arg):
  ("run", setup)              exit 0; setup() first (the files the line reads), or None
  ("run-expect", text)        exit 0 and print text
  ("run-as", (subst, setup))  a line with placeholders (F, OUT, R...): run with subst's values
  ("skip", reason)            not run, with the reason printed
  ("run-on", paths)           paths of an installed station (a .toml, "+database" after it for
                              its database; a .db; else a directory) made in scratch, substituted
  ("server-on", path)         a daemon on such a path: starts, listens, stops on SIGTERM with 0
  ("server", ready)           started and kept for the next ("client", ...) line; ready is the
                              port it listens on or the device link it makes
  ("client", stops)           runs against the server before it; stops=False: must exit 0,
                              stops=True: runs until stopped (Ctrl-C), at least a few seconds
Lines of other programs (make, cmake, sbatch, promtool, bench/*.py) are not these lines."""
import fcntl
import os
import re
import signal
import socket
import subprocess
import tempfile
import time

SOURCE = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
# The fixed names the documents use (port 1502, /tmp/uvdose-rtu...): two tests using them at once
# (the README's and the docs', or another worktree's) take turns on this lock.
FIXED_NAMES_LOCK = os.path.join(tempfile.gettempdir(), "uvdose-doc-commands-fixed-names.lock")

# A command line: the program first, or after a cron line's five fields and user, or after
# `/usr/bin/time -f '...'`; the program by name or by a path to it.
COMMAND = re.compile(r"^(?:/usr/bin/time(?: -f '[^']*')? |(?:[\d*/,-]+ ){5}\S+ )?(?:\S*/)?uvdosed? ")


def code_lines(text):
    """The lines of the code blocks of a Markdown text: fenced (no language, sh, bash, console) and
    indented (four spaces after a blank line), continuations joined, comments dropped."""
    blocks = [m.group(2) for m in re.finditer(r"(?m)^```([a-z]*)\n(.*?)^```", text, re.S)
              if m.group(1) in ("", "sh", "bash", "console", "shell")]
    lines = text.split("\n")
    in_fence, block = False, []
    for i, line in enumerate(lines + [""]):
        if line.startswith("```"):
            in_fence = not in_fence
            continue
        if not in_fence and line.startswith("    ") and (block or (i > 0 and lines[i - 1].strip() == "")):
            block.append(line[4:])
            continue
        if block:
            blocks.append("\n".join(block) + "\n")
        block = []
    out = []
    for b in blocks:
        for line in re.sub(r"\\\n\s*", " ", b).splitlines():
            line = re.sub(r"\s+#.*$", "", line).strip()
            line = re.sub(r"\s+", " ", line)
            if COMMAND.match(line + " "):
                out.append(line)
    return out


def document_commands(relative):
    with open(os.path.join(SOURCE, relative)) as f:
        return code_lines(f.read())


def write(name, text):
    os.makedirs(os.path.dirname(name) or ".", exist_ok=True)
    with open(name, "w") as f:
        f.write(text)


def run_ok(command, timeout_s=600, expect=None):
    """Runs a line; it must exit 0 (and print `expect`, if given). Returns its seconds."""
    t0 = time.monotonic()
    r = subprocess.run(command, shell=True, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=timeout_s)
    text = r.stdout.decode(errors="replace")
    if r.returncode != 0:
        raise AssertionError("%s: exit %d\n%s" % (command, r.returncode, text[-2000:]))
    if expect and expect not in text:
        raise AssertionError("%s: %r not in its output:\n%s" % (command, expect, text[-2000:]))
    return time.monotonic() - t0


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def listening(port):
    def check():
        try:
            with socket.create_connection(("127.0.0.1", port), timeout=1):
                return True
        except OSError:
            return False
    return check


class Runner:
    """Runs one document's lines in a scratch directory."""

    def __init__(self, uvdose, uvdosed):
        self.uvdose, self.uvdosed = os.path.abspath(uvdose), os.path.abspath(uvdosed)

    def make_database(self, path):
        """A small station database: uvdosed over a few simulated minutes (--until)."""
        os.makedirs(os.path.dirname(path), exist_ok=True)
        if not os.path.exists(path):
            run_ok("%s --config config/uvdosed.toml --database %s --clock simulated --speed 600 "
                   "--start 2025-06-21T10:00:00Z --until 2025-06-21T10:03:00Z" % (self.uvdosed, path))

    def station_config(self, directory, port):
        """config/uvdosed.toml on a free port with few view-factor directions (a quick start), its
        database in `directory`."""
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

    def serve(self, command, ready, timeout_s=300):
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

    def until_stopped(self, command, seconds=4):
        """A line that runs until Ctrl-C: it must still run after `seconds`, then exit 0 on SIGINT."""
        t0 = time.monotonic()
        with open("client.log", "w") as log:
            proc = subprocess.Popen(command, shell=True, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
            time.sleep(seconds)
            early = proc.poll()
            if early is None:
                os.killpg(proc.pid, signal.SIGINT)
            rc = proc.wait(timeout=60)
        text = open("client.log").read()
        assert early is None, "%s: exit %d before it was stopped:\n%s" % (command, early, text[-2000:])
        assert rc in (0, -signal.SIGINT, 130), "%s: exit %d after Ctrl-C:\n%s" % (command, rc, text[-2000:])
        assert text.strip(), "%s: printed nothing in %d s" % (command, seconds)
        return time.monotonic() - t0

    def on_scratch(self, command, paths, root):
        """The line with its installed paths made in scratch (`root`) and substituted."""
        for arg in paths if isinstance(paths, (list, tuple)) else [paths]:
            if arg == "+database":  # the database of the configuration before it, with some minutes
                self.make_database(os.path.join(os.path.dirname(local), "uvdose.db"))
                continue
            local = root + arg
            if arg.endswith(".toml"):
                assert self.station_config(os.path.dirname(local), free_port()) == local
            elif arg.endswith(".db"):
                self.make_database(local)
            else:
                os.makedirs(local, exist_ok=True)
            command = command.replace(arg, local)
        return command

    def run_document(self, name, lines, table):
        """Checks the plan against the document's lines, then runs them; prints one line each."""
        missing = [c for c in lines if c not in table]
        stale = [c for c in table if c not in lines]
        assert not missing, "%s: command lines with no test plan: %r" % (name, missing)
        assert not stale, "%s: test plans of lines no longer in it: %r" % (name, stale)
        with tempfile.TemporaryDirectory(prefix="uvdose_doc_") as d:
            os.chdir(d)
            for link in ("config", "docs", "bench"):
                os.symlink(os.path.join(SOURCE, link), link)
            server = None
            done = set()
            for line in lines:
                kind, arg = table[line]
                match = COMMAND.match(line + " ")
                program_at = match.end() - 1
                head = line[:program_at]
                program = "uvdosed" if head.endswith("uvdosed") else "uvdose"
                command = (self.uvdosed if program == "uvdosed" else self.uvdose) + line[program_at:]
                if kind == "skip":
                    print("not run: %s (%s)" % (line, arg))
                    continue
                if line in done and kind in ("run", "run-as", "run-expect"):
                    print("ok (as above)  %s" % line)
                    continue
                done.add(line)
                shown = line
                if kind == "run":
                    if arg:
                        arg()
                    seconds = run_ok(command)
                elif kind == "run-expect":
                    seconds = run_ok(command, expect=arg)
                    shown += "  [prints %r]" % arg
                elif kind == "run-as":
                    subst, setup = arg
                    if setup:
                        setup()
                    for placeholder, value in subst.items():
                        command = re.sub(r"(?<=\s)%s(?=\s|$)" % re.escape(placeholder), value, command)
                    seconds = run_ok(command)
                    shown += "  [%s]" % ", ".join("%s = %s" % kv for kv in subst.items())
                elif kind == "run-on":
                    seconds = run_ok(self.on_scratch(command, arg, os.path.join(d, "station")))
                elif kind == "server-on":
                    port = free_port()
                    local = os.path.join(d, "server") + arg
                    if arg.endswith(".toml"):
                        self.station_config(os.path.dirname(local), port)
                        seconds = self.serve(command.replace(arg, local), listening(port))
                    else:
                        config = self.station_config(os.path.join(d, "demo-server"), port)
                        seconds = self.serve(command.replace("config/uvdosed.toml", config).replace(arg, local),
                                             listening(port))
                elif kind == "server":
                    server = (command, arg)
                    continue  # started with the client that needs it
                elif kind == "client":
                    assert server, "%s: no server line before it" % line
                    seconds = self.with_server(server, command, stops=arg)
                    server = None
                print("ok %6.1f s  %s" % (seconds, shown))
            os.chdir(SOURCE)

    def with_server(self, server, command, stops):
        server_command, ready = server
        check = listening(ready) if isinstance(ready, int) else (lambda: os.path.exists(ready))
        with open(FIXED_NAMES_LOCK, "w") as lock:
            fcntl.flock(lock, fcntl.LOCK_EX)  # port 1502 and /tmp/uvdose-* are the documents' own names
            if isinstance(ready, str) and os.path.islink(ready) and not os.path.exists(ready):
                os.remove(ready)  # a killed simulator's link, pointing nowhere: it would read as ready
            log = open("instrument.log", "w")
            proc = subprocess.Popen(server_command, shell=True, stdout=log, stderr=subprocess.STDOUT,
                                    start_new_session=True)
            try:
                deadline = time.monotonic() + 60
                while not check():
                    assert proc.poll() is None and time.monotonic() < deadline, \
                        "%s: not ready:\n%s" % (server_command, open("instrument.log").read())
                    time.sleep(0.2)
                return self.until_stopped(command) if stops else run_ok(command, timeout_s=120)
            finally:
                os.killpg(proc.pid, signal.SIGTERM)
                proc.wait(timeout=60)
                log.close()
