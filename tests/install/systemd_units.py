#!/usr/bin/env python3
"""The packages' systemd units, run by a real systemd: a Debian container
booted with systemd-nspawn, the freshly built .debs installed in it by dpkg
(so their postinsts run there), then stewartd.service and
stewart-drive-sim.service started, checked and stopped by systemctl. These
machines' PID 1 is not systemd; a container's is.

  systemd_units.py --build BUILD_DIR --out SCRATCH [--cpack CPACK] [--timeout SECONDS]

  1. the container's root: debootstrap --variant=minbase --include=<ROOTFS_PACKAGES>
     of this machine's Debian release, made once and cached (below);
  2. cpack -G DEB --config BUILD/CPackConfig.cmake -B SCRATCH/pkg;
  3. systemd-nspawn -b --volatile=overlay (the cached root is never written:
     every change lands in a tmpfs that goes with the container), the .debs
     bind-mounted read-only, no network but loopback; commands run in it
     with nsenter into its systemd's namespaces;
  4. checks, each failing with what was wanted and what was found:
     - dpkg -i of the four packages: the user stewart (systemd-sysusers),
       /etc/stewart/host.key (32 bytes, mode 600, owner stewart), nothing
       started by the install;
     - systemctl start stewartd (sim backend, /etc/stewart/stewartd.toml)
       returns 0 and the unit is active: READY=1 arrived (Type=notify); its
       main process runs as stewart (/proc/PID/status against getent); its
       STATUS= is stewartd's "running" and the journal says the platform
       stays parked (no reference source); WatchdogUSec=1s, and still
       active 2.2 s later (its WATCHDOG=1 pings arrive);
     - systemctl stop: exit status 0 (systemd's own "Main process exited"
       line), stewartd's last line says PARKED, never tracked, 0 faults;
     - SIGSTOP of the main process: systemd records Result=watchdog
       within 10 s (WatchdogSec=1s; ~1.0 s measured, idle and loaded);
     - a drop-in whose ExecStart names a copy of stewartd.toml with
       [loop] rate_hz = -5: systemctl start fails, exit status 2, and
       journalctl -u stewartd shows stewartd's FILE:LINE: loop.rate_hz error;
     - stewart-drive-sim.service and stewartd on the user-space CAN bus
       (drop-ins: this kernel has no AF_CAN, so no vcan): the rig runs as
       stewart, stewartd's start succeeds with the rig's six drives booted
       (no exit status asserted: on an unreal-time bus stewartd may latch
       feedback-stale or loop-overrun), the rig stops with exit status 0 and
       was never restarted;
  5. teardown, always (a failure, a signal, --timeout): the container
     powered off (nspawn killed, and its processes, if it does not go), its
     cgroups removed; a run killed outright (SIGKILL) leaves them, and the
     next run removes them.

Not checked here: `systemd-analyze verify` (install.deb does it), real-time
set-up (nspawn caps LimitRTPRIO/LimitMEMLOCK at the host's hard limits), the
CAN link unit (no CAN in this kernel).

The rootfs cache: $STEWART_NSPAWN_CACHE, else
${XDG_CACHE_HOME:-~/.cache}/stewart/nspawn-rootfs; one folder per Debian
release, architecture and package list (their hash), ~240 MB, made in
30-45 s (debootstrap from the mirror of this machine's apt sources, or
$STEWART_DEBOOTSTRAP_MIRROR); a new list replaces the old folder. Wall time
with it cached (2 cores): 11-14 s idle (cpack 5-6 s, boot 0.5 s, install
0.5 s, the checks ~5 s), 16-26 s beside `stress-ng --cpu 2`; making the
root adds 30-45 s.

Exit 0 pass, 1 a check failed, 77 skipped (one "SKIP:" line says why: not
root, no debootstrap / systemd-nspawn / nsenter / dpkg-deb, or the mirror
cannot be reached for a cold cache).
"""
import argparse
import fcntl
import hashlib
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import urllib.request

SKIP = 77
# What the container's root holds beyond minbase: systemd as PID 1, dbus (the
# system bus logind and a normal boot need), and the shared libraries the
# packages' Depends name that minbase lacks (libc6, libgcc-s1 and libstdc++6
# are in it). A change here makes a new cache entry.
ROOTFS_PACKAGES = ("systemd", "dbus", "libinih1", "libssl3", "libsystemd0", "libgpiod2")
DEBS = ("stewart-motion-base-common", "stewart-controller", "stewart-host-tools", "stewart-hil-rig")
CGROUP_PREFIX = "stewart-systemd-test-"
DEBS_IN = "/mnt/stewart-debs"  # where the container sees SCRATCH/pkg
CONTAINER_ENV = ["PATH=/usr/sbin:/usr/bin:/sbin:/bin", "LANG=C.UTF-8", "SYSTEMD_COLORS=0", "SYSTEMD_PAGER=cat"]


class Skip(Exception):
    pass


class Failure(Exception):
    pass


class Interrupted(Exception):
    pass


def say(text):
    print(text, flush=True)


def check(cond, message):
    if not cond:
        raise Failure(message)


def os_release():
    info = {}
    try:
        with open("/etc/os-release") as fp:
            for line in fp:
                k, _, v = line.strip().partition("=")
                info[k] = v.strip('"')
    except OSError:
        pass
    return info


def apt_mirror(suite):
    """The Debian mirror this machine's apt uses for SUITE main (deb822 or
    one-line sources), else deb.debian.org."""
    if os.environ.get("STEWART_DEBOOTSTRAP_MIRROR"):
        return os.environ["STEWART_DEBOOTSTRAP_MIRROR"]
    files = ["/etc/apt/sources.list"]
    d = "/etc/apt/sources.list.d"
    if os.path.isdir(d):
        files += [os.path.join(d, f) for f in sorted(os.listdir(d)) if f.endswith((".sources", ".list"))]
    for path in files:
        try:
            text = open(path).read()
        except OSError:
            continue
        if path.endswith(".sources"):
            for stanza in re.split(r"\n\s*\n", text):
                fields = dict((m.group(1).lower(), m.group(2).split())
                              for m in re.finditer(r"^([A-Za-z-]+):\s*(.*)$", stanza, re.M))
                if "deb" in fields.get("types", []) and suite in fields.get("suites", []) \
                        and "main" in fields.get("components", []) and fields.get("uris"):
                    return fields["uris"][0].rstrip("/")
        else:
            for line in text.splitlines():
                m = re.match(r"^deb\s+(?:\[[^]]*\]\s+)?(\S+)\s+(\S+)\s+(.*)$", line.strip())
                if m and m.group(2) == suite and "main" in m.group(3).split():
                    return m.group(1).rstrip("/")
    return "http://deb.debian.org/debian"


# ------------------------------------------------------------------ the rootfs cache

def cache_root():
    if os.environ.get("STEWART_NSPAWN_CACHE"):
        return os.environ["STEWART_NSPAWN_CACHE"]
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.environ.get("HOME") or "/tmp", ".cache")
    return os.path.join(base, "stewart", "nspawn-rootfs")


def rootfs(suite, arch):
    """The cached root for SUITE/ARCH and ROOTFS_PACKAGES; made with
    debootstrap when missing (under a lock: one debootstrap at a time)."""
    cache = cache_root()
    try:
        os.makedirs(cache, exist_ok=True)
    except OSError as e:
        if os.environ.get("STEWART_NSPAWN_CACHE"):
            raise Skip(f"cannot create the rootfs cache STEWART_NSPAWN_CACHE={cache}: {e}")
        fallback = os.path.join(tempfile.gettempdir(), f"stewart-nspawn-rootfs-{os.getuid()}")
        say(f"warning: cannot create {cache} ({e}); caching in {fallback}")
        cache = fallback
        os.makedirs(cache, exist_ok=True)
    listing = f"{suite} {arch} minbase {','.join(sorted(ROOTFS_PACKAGES))}"
    prefix = f"{suite}-{arch}-"
    entry = os.path.join(cache, prefix + hashlib.sha256(listing.encode()).hexdigest()[:12])
    with open(os.path.join(cache, ".lock"), "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # ctest -j, or another checkout's run: one debootstrap at a time
        if os.path.isfile(os.path.join(entry, "made")):
            say(f"rootfs: {entry} (cached: {listing})")
            return entry
        if shutil.which("debootstrap") is None:
            raise Skip("no debootstrap to make the container's root (Debian package debootstrap; tools/deps installs it)")
        for old in os.listdir(cache):  # a run killed while it made one (we hold the lock: no other is making one)
            if old.startswith(".work."):
                shutil.rmtree(os.path.join(cache, old), ignore_errors=True)
        mirror = apt_mirror(suite)
        release = f"{mirror}/dists/{suite}/Release"
        try:
            # 20 s: one small file; DNS and a connect on a loaded machine take well under that.
            with urllib.request.urlopen(release, timeout=20) as r:
                r.read(1)
        except Exception as e:  # noqa: BLE001 - any failure means: no mirror
            raise Skip(f"the Debian mirror cannot be reached ({release}: {e}), and no rootfs is cached in {entry}")
        work = tempfile.mkdtemp(prefix=".work.", dir=cache)
        cmd = ["nice", "-n", "10", "debootstrap", "--variant=minbase", "--include=" + ",".join(ROOTFS_PACKAGES),
               suite, os.path.join(work, "rootfs"), mirror]
        say(f"rootfs: {' '.join(cmd[3:])} (once; 30-40 s, ~240 MB)")
        log_path = os.path.join(work, "debootstrap.log")
        t0 = time.monotonic()
        with open(log_path, "w") as log:
            p = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT)
            try:
                # 420 s: measured 31-40 s on 2 cores; a slow mirror or a loaded machine
                # may take several times that, and CTest's TIMEOUT (600 s) covers the rest.
                rc = p.wait(420)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
                rc = None
            except BaseException:  # interrupted (--timeout, a signal): no half-made root is left
                p.kill()
                p.wait()
                shutil.rmtree(work, ignore_errors=True)
                raise
        took = time.monotonic() - t0
        if rc != 0:
            out = open(log_path, errors="replace").read()
            shutil.rmtree(work, ignore_errors=True)
            tail = "\n".join(out.strip().splitlines()[-15:])
            if re.search(r"Couldn't download|Failed getting release file|Temporary failure resolving", out):
                raise Skip(f"debootstrap could not download from {mirror} after {took:.0f} s:\n{tail}")
            raise Failure(f"debootstrap {'timed out after 420 s' if rc is None else f'exited {rc}'} ({took:.0f} s):\n{tail}")
        with open(os.path.join(work, "made"), "w") as fp:
            fp.write(f"{listing}\nmirror {mirror}\ndebootstrap {took:.1f} s\n")
        os.rename(work, entry)
        size = subprocess.run(["du", "-sh", entry], stdout=subprocess.PIPE, text=True).stdout.split("\t")[0]
        say(f"rootfs: made {entry} in {took:.1f} s ({size})")
        for old in os.listdir(cache):  # a superseded package list: its root is never used again
            if old.startswith(prefix) and os.path.join(cache, old) != entry:
                say(f"rootfs: removing the superseded {old}")
                shutil.rmtree(os.path.join(cache, old), ignore_errors=True)
        return entry


# ------------------------------------------------------------------ cgroups

def cgroup_hierarchies():
    """The mounted hierarchies a container's systemd needs a cgroup of its
    own in: cgroup2 (unified) and the name=systemd one (hybrid layout)."""
    found = []
    with open("/proc/self/mountinfo") as fp:
        for line in fp:
            pre, _, post = line.partition(" - ")
            fstype, _, opts = (post.split() + ["", "", ""])[:3]
            mnt = pre.split()[4]
            if fstype == "cgroup2" or (fstype == "cgroup" and "name=systemd" in opts.split(",")):
                found.append(mnt)
    return found


def remove_cgroup(path):
    """rmdir the tree, deepest first (a cgroup with processes stays)."""
    if not os.path.isdir(path):
        return True
    for d, _, _ in sorted(os.walk(path), key=lambda w: -w[0].count("/")):
        try:
            os.rmdir(d)
        except OSError:
            pass
    return not os.path.isdir(path)


def remove_stale_cgroups(hierarchies):
    """The cgroups of earlier runs killed before their teardown (SIGKILL):
    only ours, only when the run that made one is gone; a container still
    in one is killed first (cgroup.kill, cgroup2)."""
    stale = sorted({name for h in hierarchies for name in os.listdir(h)
                    if re.fullmatch(re.escape(CGROUP_PREFIX) + r"(\d+)", name)
                    and not os.path.exists(f"/proc/{name[len(CGROUP_PREFIX):]}")})
    for name in stale:
        for h in hierarchies:
            events = os.path.join(h, name, "cgroup.events")
            if os.path.exists(events) and "populated 1" in open(events).read():
                say(f"warning: killing what a killed earlier run left in {os.path.join(h, name)}")
                with open(os.path.join(h, name, "cgroup.kill"), "w") as fp:
                    fp.write("1")
        # 5 s: killed processes leave their cgroups as soon as they are reaped.
        deadline = time.monotonic() + 5
        for h in hierarchies:
            while not remove_cgroup(os.path.join(h, name)) and time.monotonic() < deadline:
                time.sleep(0.1)


# ------------------------------------------------------------------ the container

class Container:
    def __init__(self, root, debs, scratch):
        self.name = f"{CGROUP_PREFIX}{os.getpid()}"
        self.root = root
        self.debs = debs
        self.log_path = os.path.join(scratch, "nspawn.log")
        self.hierarchies = cgroup_hierarchies()
        self.cgroups = [os.path.join(h, self.name) for h in self.hierarchies]
        self.nspawn = None
        self.leader = None

    def boot(self):
        remove_stale_cgroups(self.hierarchies)
        for cg in self.cgroups:
            os.mkdir(cg)
        cgroups = self.cgroups

        def own_cgroup():  # in the child, before exec: nspawn (--keep-unit) makes payload/ and supervisor/ below it
            for cg in cgroups:
                with open(os.path.join(cg, "cgroup.procs"), "w") as fp:
                    fp.write("0")

        cmd = ["systemd-nspawn", "--quiet", "--directory", self.root, "--machine", self.name, "--boot",
               "--volatile=overlay",          # the cached root stays as debootstrap made it
               "--register=no", "--keep-unit",  # no host systemd to register with or to make a scope
               "--private-network",           # loopback only: nothing of the test reaches the host's ports
               "--link-journal=no", "--console=read-only",
               f"--bind-ro={self.debs}:{DEBS_IN}"]
        self.log = open(self.log_path, "w")
        self.nspawn = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=self.log, stderr=subprocess.STDOUT,
                                       preexec_fn=own_cgroup)
        # 30 s: nspawn mounts the overlay and forks the container's init in
        # ~0.1 s idle; a loaded machine and a cold page cache take longer.
        deadline = time.monotonic() + 30
        while self.leader is None:
            if self.nspawn.poll() is not None:
                raise Failure(f"systemd-nspawn exited {self.nspawn.returncode} before the container's init started:\n"
                              + self.console_tail())
            check(time.monotonic() < deadline, "the container's init (PID 1 of its namespace) did not appear within 30 s:\n"
                  + self.console_tail())
            self.leader = self.find_leader()
            time.sleep(0.05)
        # 90 s: the boot takes 0.4-0.6 s, idle or beside stress-ng --cpu 2;
        # the bound is for a machine busier than that, or swapping. Until
        # systemd has its private socket systemctl fails at once: try again.
        deadline = time.monotonic() + 90
        while True:
            r = self.run(["systemctl", "is-system-running", "--wait"], timeout=max(1, deadline - time.monotonic()),
                         check_rc=False)
            state = r.stdout.strip().splitlines()[-1] if r.stdout.strip() else ""
            if state in ("running", "degraded"):
                break
            check(self.nspawn.poll() is None, f"the container stopped while booting (nspawn exit {self.nspawn.returncode}):\n"
                  + self.console_tail())
            check(time.monotonic() < deadline, f"the container's systemd did not finish booting within 90 s "
                  f"(is-system-running: '{state}'):\n" + self.console_tail())
            time.sleep(0.1)
        if state == "degraded":  # a unit that cannot work in a container: not ours; shown, not fatal
            say("container: degraded; failed units:\n" + self.run(["systemctl", "--failed", "--no-legend"]).stdout.rstrip())
        return state

    def find_leader(self):
        """The container's init: a child of nspawn that is PID 1 in its namespace."""
        for pid in os.listdir("/proc"):
            if not pid.isdigit():
                continue
            try:
                status = open(f"/proc/{pid}/status").read()
            except OSError:
                continue
            ppid = re.search(r"^PPid:\s*(\d+)", status, re.M)
            nspid = re.search(r"^NSpid:\s*(.*)$", status, re.M)
            if ppid and nspid and int(ppid.group(1)) == self.nspawn.pid and nspid.group(1).split()[-1] == "1":
                return int(pid)
        return None

    def run(self, argv, timeout=30, check_rc=True, what=None):
        """ARGV inside the container (its mount, pid, net, ipc, uts and cgroup
        namespaces, its root), with a clean environment. TIMEOUT in seconds:
        each caller says why its bound."""
        cmd = ["nsenter", "--target", str(self.leader), "--mount", "--uts", "--ipc", "--net", "--pid", "--cgroup",
               "--root", "--wd", "--", "/usr/bin/env", "-i"] + CONTAINER_ENV + list(argv)
        try:
            r = subprocess.run(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               text=True, timeout=timeout)
        except subprocess.TimeoutExpired:
            raise Failure(f"{what or ' '.join(argv)}: no answer within {timeout:.0f} s")
        if check_rc and r.returncode != 0:
            raise Failure(f"{what or ' '.join(argv)}: exit {r.returncode}\n{r.stdout}{r.stderr}".rstrip())
        return r

    def path(self, p):
        """A path inside the container, as this (host) process reaches it."""
        return f"/proc/{self.leader}/root{p}"

    def console_tail(self, n=25):
        try:
            text = open(self.log_path, errors="replace").read()
        except OSError:
            return ""
        text = re.sub(r"\x1b\[[0-9;]*[A-Za-z]", "", text).replace("\r", "\n")
        return "\n".join([line for line in text.splitlines() if line.strip()][-n:])

    def teardown(self):
        """Power off; kill what does not go; remove the cgroups. Safe to call
        twice. Returns (fatal, note) pairs: what is left behind fails the run."""
        notes = []
        if self.nspawn is not None and self.nspawn.poll() is None:
            # SIGTERM: nspawn asks the container's systemd to power off.
            # 20 s: its shutdown takes ~0.3 s idle (our units are stopped by then).
            self.nspawn.send_signal(signal.SIGTERM)
            try:
                self.nspawn.wait(20)
            except subprocess.TimeoutExpired:
                notes.append((False, "the container did not power off within 20 s: killed"))
                self.nspawn.kill()
        if self.nspawn is not None:
            try:
                self.nspawn.wait(10)  # 10 s: SIGKILL ends it at once
            except subprocess.TimeoutExpired:
                notes.append((True, f"systemd-nspawn (pid {self.nspawn.pid}) still there 10 s after SIGKILL"))
        # Whatever is left in our cgroups (an init whose nspawn was killed):
        # SIGKILL by cgroup, then the (now empty) tree goes.
        for cg in self.cgroups:
            kill = os.path.join(cg, "cgroup.kill")
            if os.path.exists(kill):
                try:
                    with open(kill, "w") as fp:
                        fp.write("1")
                except OSError:
                    pass
        # 10 s: killed processes leave their cgroups as soon as they are reaped.
        deadline = time.monotonic() + 10
        for cg in self.cgroups:
            while not remove_cgroup(cg) and time.monotonic() < deadline:
                time.sleep(0.1)
            if os.path.isdir(cg):
                notes.append((True, f"cgroup {cg} could not be removed"))
        self.cgroups = []
        if getattr(self, "log", None):
            self.log.close()
        return notes


# ------------------------------------------------------------------ the checks

def show(ct, unit, *props):
    r = ct.run(["systemctl", "show", "-p", ",".join(props), unit])
    return dict(line.split("=", 1) for line in r.stdout.splitlines() if "=" in line)


def cursor(ct):
    """The journal's current end: later reads show only what came after."""
    r = ct.run(["journalctl", "--no-pager", "--quiet", "--show-cursor", "-n", "0"], check_rc=False)
    m = re.search(r"^-- cursor: (\S+)", r.stdout, re.M)
    check(m is not None, f"journalctl --show-cursor -n 0: no cursor (exit {r.returncode}):\n{r.stdout}{r.stderr}".rstrip())
    return m.group(1)


def journal(ct, unit, after):
    return ct.run(["journalctl", "--no-pager", "--quiet", "-o", "cat", "-u", unit, "--after-cursor=" + after]).stdout


def wait_journal(ct, unit, after, pattern, bound, what):
    """The unit's journal since AFTER until PATTERN shows; a service's stderr
    reaches journald through a stream socket and is indexed a little later
    than the service wrote it: BOUND (seconds) says how long that may take."""
    deadline = time.monotonic() + bound
    while True:
        text = journal(ct, unit, after)
        m = re.search(pattern, text, re.M)
        if m:
            return m, text
        if time.monotonic() >= deadline:
            raise Failure(f"{what}: not in `journalctl -u {unit}` within {bound} s (pattern {pattern!r}); it has:\n"
                          + "\n".join(text.splitlines()[-20:]))
        time.sleep(0.2)


def proc_ids(ct, pid):
    """PID's four uids and four gids (real, effective, saved, filesystem)."""
    status = ct.run(["cat", f"/proc/{pid}/status"], what=f"/proc/{pid}/status").stdout
    uids = re.search(r"^Uid:\s*(.*)$", status, re.M).group(1).split()
    gids = re.search(r"^Gid:\s*(.*)$", status, re.M).group(1).split()
    return uids, gids


def user_ids(ct, name):
    r = ct.run(["getent", "passwd", name], check_rc=False)
    check(r.returncode == 0, f"getent passwd {name}: no such user (exit {r.returncode}); the postinst "
          "(systemd-sysusers stewart.conf) should have made it")
    f = r.stdout.strip().split(":")
    return f[2], f[3], r.stdout.strip()


def runs_as_stewart(ct, unit, uid, gid):
    p = show(ct, unit, "MainPID")
    pid = int(p.get("MainPID", "0"))
    check(pid > 0, f"{unit}: no main process (MainPID={p.get('MainPID')})")
    uids, gids = proc_ids(ct, pid)
    check(all(u == uid for u in uids) and all(g == gid for g in gids),
          f"{unit}: main process {pid} runs as uid {'/'.join(uids)} gid {'/'.join(gids)} (real/effective/saved/fs); "
          f"wanted the user stewart, uid {uid} gid {gid} (getent passwd stewart)")
    return pid


def write(ct, path, text):
    p = ct.path(path)
    os.makedirs(os.path.dirname(p), exist_ok=True)
    with open(p, "w") as fp:
        fp.write(text)


def daemon_reload(ct):
    ct.run(["systemctl", "daemon-reload"], timeout=60)  # 60 s: ~0.1 s idle, several s under load


def start(ct, unit):
    # 90 s: the units' TimeoutStartSec is 60 s (stewartd) or none needed
    # (Type=simple): systemctl has answered by then, success or failure.
    return ct.run(["systemctl", "start", unit], timeout=90, check_rc=False)


def stop(ct, unit):
    # 90 s: TimeoutStopSec=60s (stewartd parks first); systemctl has answered by then.
    ct.run(["systemctl", "stop", unit], timeout=90, what=f"systemctl stop {unit}")


def stop_exit(ct, unit, after):
    """systemctl stop UNIT; how its main process ended, from systemd's own
    "Main process exited, code=..., status=..." (logged at debug level when
    it is a success: the manager's log level is raised for the stop). An
    inactive unit is unloaded at once, so `systemctl show` afterwards gives
    a fresh unit's defaults, not what happened."""
    level = ct.run(["systemctl", "log-level"]).stdout.strip() or "info"
    ct.run(["systemctl", "log-level", "debug"])
    try:
        stop(ct, unit)
    finally:
        ct.run(["systemctl", "log-level", level])
    m, _ = wait_journal(ct, unit, after, r"Main process exited, code=(\w+), status=(\S+)", 10,
                        f"systemd's line on how {unit}'s main process ended")
    return m.group(1), m.group(2)


def step(title):
    say(f"--- {title}")
    return time.monotonic()


def checks(ct):
    t = step("install: dpkg -i of the four packages")
    debs = sorted(os.path.join(DEBS_IN, f) for f in os.listdir(ct.debs) if f.endswith(".deb"))
    # 180 s: ~0.5 s idle or loaded (dpkg's fsyncs go to a tmpfs); the bound is for a swapping machine.
    r = ct.run(["dpkg", "-i"] + debs, timeout=180, check_rc=False)
    check(r.returncode == 0, f"dpkg -i {' '.join(debs)}: exit {r.returncode} (the rootfs holds {', '.join(ROOTFS_PACKAGES)} "
          f"beyond minbase; a new Depends belongs in ROOTFS_PACKAGES)\n{r.stdout}{r.stderr}".rstrip())
    uid, gid, pw = user_ids(ct, "stewart")
    check(pw.endswith(":/var/lib/stewart:/usr/sbin/nologin"), f"getent passwd stewart: '{pw}'; wanted home /var/lib/stewart, "
          "shell /usr/sbin/nologin (sysusers.d/stewart.conf)")
    key = ct.run(["stat", "-c", "%s %a %U", "/etc/stewart/host.key"], check_rc=False)
    check(key.stdout.strip() == "32 600 stewart", f"/etc/stewart/host.key: '{key.stdout.strip() or key.stderr.strip()}' "
          "(size, mode, owner); wanted '32 600 stewart' (the controller's postinst)")
    daemon_reload(ct)  # the packages ship units but, like any CPack .deb, run no deb-systemd-helper
    for unit in ("stewartd.service", "stewart-drive-sim.service"):
        s = show(ct, unit, "LoadState", "ActiveState", "UnitFileState")
        check(s.get("LoadState") == "loaded" and s.get("ActiveState") == "inactive",
              f"{unit} after the install: {s}; wanted loaded and inactive (installing starts nothing)")
    say(f"ok: installed; user stewart uid {uid} gid {gid}, host.key 32 bytes 600 stewart; units loaded, inactive "
        f"({time.monotonic() - t:.1f} s)")

    t = step("systemctl start stewartd (sim backend, /etc/stewart/stewartd.toml)")
    c = cursor(ct)
    r = start(ct, "stewartd.service")
    s = show(ct, "stewartd.service", "ActiveState", "SubState", "Result", "StatusText", "WatchdogUSec", "ExecStart")
    check(r.returncode == 0 and s.get("ActiveState") == "active" and s.get("SubState") == "running",
          f"systemctl start stewartd: exit {r.returncode} {r.stderr.strip()}; unit {s}; wanted exit 0 and active/running "
          "(Type=notify: READY=1 arrived)\njournal:\n" + journal(ct, "stewartd.service", c))
    check("/etc/stewart/stewartd.toml" in s.get("ExecStart", ""), f"stewartd runs {s.get('ExecStart')}; wanted the "
          "shipped unit's --config /etc/stewart/stewartd.toml")
    pid = runs_as_stewart(ct, "stewartd.service", uid, gid)
    # stewartd's one STATUS= is "running", sent with READY=1: it says the loop
    # runs, not the platform's state. That nothing moves is in its journal: no
    # trajectory and no host, so nothing can engage it.
    check(s.get("StatusText") == "running", f"stewartd's StatusText is '{s.get('StatusText')}'; wanted 'running' "
          "(STATUS= sent with READY=1, firmware/stewartd/main.cpp)")
    wait_journal(ct, "stewartd.service", c, r"the platform stays parked until SIGTERM \(nothing can engage it\)", 10,
                 "stewartd's start-up line that the platform stays parked")
    check(s.get("WatchdogUSec") == "1s", f"WatchdogUSec={s.get('WatchdogUSec')}; wanted 1s (WatchdogSec=1s)")
    say(f"ok: active (READY=1), main process {pid} runs as stewart, STATUS=running, parked: nothing can engage it, "
        f"WatchdogUSec=1s ({time.monotonic() - t:.1f} s)")
    # The loop is running and pinging: stay up past two watchdog periods
    # before the stop, so a ping that never came would have shown.
    time.sleep(2.2)
    s = show(ct, "stewartd.service", "ActiveState", "Result")
    check(s.get("ActiveState") == "active", f"stewartd 2.2 s after its start: {s}; wanted still active (WATCHDOG=1 every 0.5 s)")

    t = step("systemctl stop stewartd")
    code, status = stop_exit(ct, "stewartd.service", c)
    check((code, status) == ("exited", "0/SUCCESS"), f"stewartd after systemctl stop: code={code}, status={status}; "
          "wanted code=exited, status=0/SUCCESS (SIGTERM handled: parked, then exit 0)\njournal:\n"
          + journal(ct, "stewartd.service", c))
    m, _ = wait_journal(ct, "stewartd.service", c, r"^stewartd: (\S+) after [0-9.]+ s .*$", 10, "stewartd's last line")
    check(m.group(1) == "PARKED" and "(it never tracked)" in m.group(0) and re.search(r", 0 faults(,|$)", m.group(0)) is not None,
          f"stewartd's last line: '{m.group(0)}'; wanted PARKED, it never tracked, 0 faults")
    say(f"ok: exit status 0; '{m.group(0)}' ({time.monotonic() - t:.1f} s)")

    t = step("the service watchdog: SIGSTOP of stewartd's main process")
    c = cursor(ct)
    r = start(ct, "stewartd.service")
    check(r.returncode == 0, f"systemctl start stewartd (second time): exit {r.returncode} {r.stderr.strip()}")
    pid = int(show(ct, "stewartd.service", "MainPID")["MainPID"])
    ct.run(["sh", "-c", 'kill -STOP "$1"', "sh", str(pid)], what=f"kill -STOP {pid}")  # minbase has no procps: sh's kill
    stopped = time.monotonic()
    # WatchdogSec=1s: systemd acts within 1 s of the last ping. 10 s: a
    # loaded machine delays systemd's own event loop and timers by seconds;
    # the time taken is printed.
    deadline = stopped + 10
    while True:
        s = show(ct, "stewartd.service", "Result", "ActiveState", "SubState")
        if s.get("Result") == "watchdog":
            break
        check(time.monotonic() < deadline, f"stewartd stopped (SIGSTOP) for 10 s: {s}; wanted Result=watchdog "
              "(WatchdogSec=1s)\njournal:\n" + journal(ct, "stewartd.service", c))
        time.sleep(0.05)
    took = time.monotonic() - stopped
    # systemd sent SIGABRT (and SIGCONT) to end it; wait until it is gone.
    # 70 s: a process that ignored both is SIGKILLed after TimeoutAbortSec
    # (= TimeoutStopSec, 60 s); ~0.1 s otherwise.
    deadline = time.monotonic() + 70
    while s.get("ActiveState") not in ("failed", "inactive"):
        check(time.monotonic() < deadline, f"stewartd after the watchdog fired: {s} for 70 s; wanted it ended")
        time.sleep(0.1)
        s = show(ct, "stewartd.service", "Result", "ActiveState", "SubState")
    wait_journal(ct, "stewartd.service", c, r"stewartd\.service: Watchdog timeout", 10, "systemd's watchdog message")
    ct.run(["systemctl", "reset-failed", "stewartd.service"])
    say(f"ok: Result=watchdog {took:.2f} s after SIGSTOP; then {s.get('ActiveState')} ({time.monotonic() - t:.1f} s)")

    t = step("a broken configuration: [loop] rate_hz = -5 in a copy of stewartd.toml")
    bad = "/etc/stewart/stewartd-bad-rate.toml"
    text = open(ct.path("/etc/stewart/stewartd.toml")).read()
    lines = text.splitlines(True)
    at = [i for i, line in enumerate(lines) if re.match(r"^rate_hz\s*=", line)]
    check(len(at) == 1, f"/etc/stewart/stewartd.toml: {len(at)} lines 'rate_hz = ...'; wanted one, in [loop]")
    lines[at[0]] = "rate_hz = -5\n"
    write(ct, bad, "".join(lines))  # in /etc/stewart: platform_file is relative to the configuration's folder
    dropin = "/run/systemd/system/stewartd.service.d/50-bad-config.conf"
    write(ct, dropin, f"[Service]\nExecStart=\nExecStart=/usr/bin/stewartd --config {bad}\n")
    daemon_reload(ct)
    c = cursor(ct)
    r = start(ct, "stewartd.service")
    s = show(ct, "stewartd.service", "ActiveState", "Result", "ExecMainCode", "ExecMainStatus")
    check(r.returncode != 0 and s.get("ActiveState") == "failed" and s.get("ExecMainStatus") == "2",
          f"systemctl start stewartd with {bad}: exit {r.returncode}, unit {s}; wanted the start refused (exit != 0), "
          "the unit failed, stewartd's exit status 2\njournal:\n" + journal(ct, "stewartd.service", c))
    want = re.escape(bad) + rf":{at[0] + 1}: loop\.rate_hz: .*-5"
    m, _ = wait_journal(ct, "stewartd.service", c, want, 10, f"stewartd's error {bad}:{at[0] + 1}: loop.rate_hz")
    os.remove(ct.path(dropin))
    os.remove(ct.path(bad))
    ct.run(["systemctl", "reset-failed", "stewartd.service"])
    daemon_reload(ct)
    say(f"ok: start refused (exit {r.returncode}, stewartd exit 2); journal: '{m.group(0)}' ({time.monotonic() - t:.1f} s)")

    t = step("stewart-drive-sim.service and stewartd on the user-space CAN bus")
    # This kernel has no AF_CAN: the rig's shipped configuration names can0
    # and can1, which cannot be opened here. Drop-ins point the rig and
    # stewartd at the user-space bus configuration (udp:/tmp/stewart-can/busN,
    # sockets in the /tmp both units share).
    udp = "/etc/stewart/stewartd-can-udp.toml"
    write(ct, "/run/systemd/system/stewart-drive-sim.service.d/50-user-space-bus.conf",
          f"[Service]\nExecStart=\nExecStart=/usr/bin/stewart-drive-sim --config {udp} --real-time\n")
    write(ct, "/run/systemd/system/stewartd.service.d/50-user-space-bus.conf",
          f"[Service]\nExecStart=\nExecStart=/usr/bin/stewartd --config {udp}\n")
    daemon_reload(ct)
    c = cursor(ct)
    r = start(ct, "stewart-drive-sim.service")
    s = show(ct, "stewart-drive-sim.service", "ActiveState", "SubState", "Result")
    check(r.returncode == 0 and s.get("ActiveState") == "active",
          f"systemctl start stewart-drive-sim: exit {r.returncode} {r.stderr.strip()}; unit {s}; wanted active"
          "\njournal:\n" + journal(ct, "stewart-drive-sim.service", c))
    rig = runs_as_stewart(ct, "stewart-drive-sim.service", uid, gid)
    # Type=simple is active once forked: its drives answer when it prints "ready".
    # 20 s: ~0.05 s idle; the bound is for a loaded machine.
    wait_journal(ct, "stewart-drive-sim.service", c, r"stewart-drive-sim: ready: ", 20, "the rig's 'ready' line")
    r = start(ct, "stewartd.service")
    s = show(ct, "stewartd.service", "ActiveState", "Result")
    check(r.returncode == 0 and s.get("ActiveState") == "active",
          f"systemctl start stewartd on the user-space bus: exit {r.returncode} {r.stderr.strip()}; unit {s}; wanted active "
          "(READY=1 after the rig's six drives booted)\njournal:\n" + journal(ct, "stewartd.service", c)
          + "\nthe rig's journal:\n" + journal(ct, "stewart-drive-sim.service", c))
    m, _ = wait_journal(ct, "stewartd.service", c, r"stewartd: can: 6 drives booted on 2 buses", 10,
                        "stewartd's line that the rig's drives booted")
    runs_as_stewart(ct, "stewartd.service", uid, gid)
    # No exit status asserted: on a bus without real time stewartd may latch
    # feedback-stale or loop-overrun, and then exits 1 by design.
    code, status = stop_exit(ct, "stewartd.service", c)
    s = show(ct, "stewartd.service", "ActiveState")
    check(s.get("ActiveState") in ("inactive", "failed"), f"stewartd (CAN) after systemctl stop: {s}; wanted it ended")
    can_exit = f"code={code}, status={status}"
    ct.run(["systemctl", "reset-failed", "stewartd.service"], check_rc=False)
    code, status = stop_exit(ct, "stewart-drive-sim.service", c)
    s = show(ct, "stewart-drive-sim.service", "ActiveState")
    check(s.get("ActiveState") == "inactive" and (code, status) == ("exited", "0/SUCCESS"),
          f"stewart-drive-sim after systemctl stop: {s}, code={code}, status={status}; wanted inactive, "
          "code=exited, status=0/SUCCESS\njournal:\n" + journal(ct, "stewart-drive-sim.service", c))
    restarts = re.findall(r"Scheduled restart job", journal(ct, "stewart-drive-sim.service", c))
    check(not restarts, f"stewart-drive-sim was restarted {len(restarts)} time(s) (Restart=on-failure): it failed "
          "while it served the drives\njournal:\n" + journal(ct, "stewart-drive-sim.service", c))
    say(f"ok: rig active as stewart (pid {rig}), stewartd READY with its 6 drives (on stop {can_exit}, not judged), "
        f"rig stopped with status 0 ({time.monotonic() - t:.1f} s)")


def build_debs(cpack, build, pkg):
    shutil.rmtree(pkg, ignore_errors=True)
    cpack_cfg = os.path.join(build, "CPackConfig.cmake")
    check(os.path.isfile(cpack_cfg), f"{cpack_cfg}: no such file (configure and build {build} first)")
    cmd = [cpack, "-G", "DEB", "--config", cpack_cfg, "-B", pkg]
    t0 = time.monotonic()
    # 300 s: 5-6 s idle, 9 s beside stress-ng --cpu 2 (strip, dpkg-shlibdeps); the bound is for worse.
    try:
        r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=300)
    except subprocess.TimeoutExpired:
        raise Failure(f"{' '.join(cmd)}: not done within 300 s")
    check(r.returncode == 0, f"{' '.join(cmd)}: exit {r.returncode}\n" + "\n".join(r.stdout.splitlines()[-20:]))
    found = {}
    for f in os.listdir(pkg):
        m = re.match(r"^([a-z0-9-]+)_[^_]+_[^_]+\.deb$", f)
        if m:
            found.setdefault(m.group(1), []).append(f)
    for name in DEBS:
        check(len(found.get(name, [])) == 1, f"cpack made {found.get(name, [])} for {name} in {pkg}; wanted one .deb")
    shutil.rmtree(os.path.join(pkg, "_CPack_Packages"), ignore_errors=True)  # the staging trees: ~100 MB
    say(f"debs: {', '.join(sorted(f for v in found.values() for f in v))} ({time.monotonic() - t0:.1f} s)")


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--build", required=True, help="the build tree (its CPackConfig.cmake)")
    ap.add_argument("--out", required=True, help="scratch folder (SCRATCH/pkg: the .debs; nspawn.log: the console)")
    ap.add_argument("--cpack", default="cpack", help="the cpack to run (default: cpack on PATH)")
    ap.add_argument("--timeout", type=int, default=540,
                    help="give up after this many seconds, tearing down (below CTest's TIMEOUT, whose kill would "
                         "leave the container running)")
    a = ap.parse_args(argv)
    t0 = time.monotonic()

    def interrupted(signum, frame):
        raise Interrupted("--timeout expired" if signum == signal.SIGALRM else f"signal {signum}")

    for sig in (signal.SIGTERM, signal.SIGINT, signal.SIGHUP, signal.SIGALRM):
        signal.signal(sig, interrupted)  # CTest's stop, ^C, our own --timeout: the teardown still runs
    signal.alarm(a.timeout)
    try:
        if os.geteuid() != 0:
            raise Skip("not root: systemd-nspawn and debootstrap need root")
        for tool, package in (("systemd-nspawn", "systemd-container"), ("nsenter", "util-linux"),
                              ("dpkg-deb", "dpkg")):
            if shutil.which(tool) is None:
                raise Skip(f"no {tool} (Debian package {package}; tools/deps installs it)")
        if not cgroup_hierarchies():
            raise Skip("no cgroup2 or name=systemd cgroup hierarchy mounted: the container's systemd needs one")
        info = os_release()
        suite = info.get("VERSION_CODENAME")
        if info.get("ID") != "debian" or not suite:
            raise Skip(f"not Debian ({info.get('PRETTY_NAME', 'no /etc/os-release')}): the container is a Debian "
                       "release matching the host's, whose libraries the binaries were built against")
        arch = subprocess.run(["dpkg", "--print-architecture"], stdout=subprocess.PIPE, text=True).stdout.strip()
        os.makedirs(a.out, exist_ok=True)
        pkg = os.path.join(a.out, "pkg")
        root = os.path.join(rootfs(suite, arch), "rootfs")  # first: a skip for want of a mirror builds nothing
        build_debs(a.cpack, a.build, pkg)
    except Skip as e:
        say(f"SKIP: {e}")
        return SKIP
    except (Failure, Interrupted) as e:
        say(f"FAIL: {e}")
        return 1

    ct = Container(root, pkg, a.out)
    rc = 1  # until every check has passed: an unforeseen exception also keeps the journal
    try:
        t = time.monotonic()
        state = ct.boot()
        say(f"container {ct.name}: booted ({state}) in {time.monotonic() - t:.1f} s")
        checks(ct)
        rc = 0
    except Failure as e:
        say(f"FAIL: {e}")
    except Interrupted as e:
        say(f"FAIL: interrupted ({e}) after {time.monotonic() - t0:.0f} s")
    finally:
        signal.alarm(0)
        if rc != 0 and ct.leader is not None:
            try:
                jr = ct.run(["journalctl", "--no-pager", "-b", "-o", "short-monotonic"], timeout=20, check_rc=False)
                with open(os.path.join(a.out, "journal.txt"), "w") as fp:
                    fp.write(jr.stdout)
                say(f"(the container's journal: {os.path.join(a.out, 'journal.txt')}; its console: {ct.log_path})")
            except Failure:
                pass
        for fatal, note in ct.teardown():
            say(f"{'FAIL' if fatal else 'warning'}: teardown: {note}")
            rc = 1 if fatal else rc
    if rc == 0:
        shutil.rmtree(pkg, ignore_errors=True)  # ~3 MB, rebuilt each run; on failure kept to look at
        say(f"PASS: the units under systemd in {time.monotonic() - t0:.1f} s")
    return rc


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
