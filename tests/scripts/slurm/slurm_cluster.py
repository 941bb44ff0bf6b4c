"""A throw-away single-node Slurm cluster on loopback, for the slurm backend's test.

Installs Debian's slurm-wlm and munge when they are missing, writes every file (slurm.conf, the
munge key, state, spool, logs) into one temporary folder, runs munged, slurmctld and slurmd in the
foreground as our own children, and stops exactly those PIDs on the way out. Nothing listens on
anything but 127.0.0.1. The choices below were each needed on Debian 12 / Slurm 22.05 as root
without systemd (see issue 9):
  - proctrack/linuxproc and task/none: with proctrack/cgroup the node looks idle but every job
    fails ("cgroup namespace 'freezer' not mounted");
  - CommunicationParameters=NoInAddrAny,NoCtldInAddrAny, else slurmctld binds to all addresses
    (this needs the host name to resolve to a 127.x address);
  - munged in the foreground (-F): orphans are not reaped here; its key 0400 and owned by munge;
  - batch_sched_delay=0,sched_min_interval=0: array waves 1 s apart instead of 3 s;
  - slurmd deletes its own pid file on exit, so the PIDs are kept here.

  with SlurmCluster() as cluster:      # raises Skip when Slurm cannot be had here
      subprocess.run(["sbatch", ...], env=cluster.env)
"""
import ctypes
import os
import pwd
import shutil
import signal
import socket
import subprocess
import tempfile
import time

PACKAGES = ["slurm-wlm", "munge"]
TOOLS = ["slurmctld", "slurmd", "munged", "sbatch", "squeue", "sinfo"]
PR_SET_PDEATHSIG = 1


class Skip(Exception):
    """Slurm cannot run here (not root, no apt, no network, no loopback host name)."""


def _missing_tools():
    return [t for t in TOOLS if shutil.which(t, path="/usr/sbin:/usr/bin:/sbin:/bin") is None]


def ensure_installed(log):
    missing = _missing_tools()
    if not missing:
        return 0.0
    if os.geteuid() != 0:
        raise Skip("slurm-wlm/munge are not installed (%s missing) and we are not root to install them"
                   % ", ".join(missing))
    if shutil.which("apt-get") is None:
        raise Skip("slurm-wlm/munge are not installed and there is no apt-get")
    start = time.monotonic()
    env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
    with open(log, "w") as f:
        for argv in (["apt-get", "install", "-y", "--no-install-recommends"] + PACKAGES,
                     ["apt-get", "update"], ["apt-get", "install", "-y", "--no-install-recommends"] + PACKAGES):
            code = subprocess.run(argv, stdout=f, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, env=env).returncode
            if argv[1] == "install" and code == 0:
                break
    if _missing_tools():
        raise Skip("apt-get could not install %s (no network or no repository?); see %s" % (" ".join(PACKAGES), log))
    return time.monotonic() - start


def _loopback_hostname():
    """The short host name, which slurmctld insists on, when it resolves to 127.x."""
    name = socket.gethostname().split(".")[0]
    try:
        addresses = {info[4][0] for info in socket.getaddrinfo(name, None, socket.AF_INET)}
    except socket.gaierror:
        addresses = set()
    if not addresses or not all(a.startswith("127.") for a in addresses):
        raise Skip("host name %r resolves to %s, not to 127.x; NoCtldInAddrAny needs it on loopback "
                   "(add '127.0.1.1 %s' to /etc/hosts)" % (name, sorted(addresses) or "nothing", name))
    return name


def _free_port():
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _die_with_parent():
    """Runs in the child: if the test process is killed (ctest timeout), the kernel stops the daemon."""
    try:
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGTERM)
    except (OSError, AttributeError):
        pass


def _node_line(name):
    """`slurmd -C` describes this machine; NodeAddr pins it to loopback."""
    out = subprocess.run(["slurmd", "-C"], capture_output=True, text=True, check=True).stdout
    line = next(l for l in out.splitlines() if l.startswith("NodeName="))
    fields = [f for f in line.split() if not f.startswith("NodeName=")]
    return "NodeName=%s NodeAddr=127.0.0.1 %s State=UNKNOWN" % (name, " ".join(fields))


class SlurmCluster:
    def __init__(self, keep=False):
        self.keep = keep
        self.dir = None
        self.procs = []           # [(name, Popen)] in start order
        self.env = None
        self.timings_s = {}

    # --- files ---------------------------------------------------------------------------------
    def _write_munge(self):
        munge = pwd.getpwnam("munge")
        d = os.path.join(self.dir, "munge")
        os.mkdir(d)
        os.chmod(d, 0o755)            # the socket must be reachable by every job's process
        os.chown(d, munge.pw_uid, munge.pw_gid)
        key = os.path.join(d, "munge.key")
        with open(key, "wb") as f:
            f.write(os.urandom(1024))
        os.chmod(key, 0o400)
        os.chown(key, munge.pw_uid, munge.pw_gid)
        self.munge_socket = os.path.join(d, "munge.socket.2")
        return munge, ["munged", "-F", "--key-file=" + key, "--socket=" + self.munge_socket,
                       "--pid-file=" + os.path.join(d, "munged.pid"), "--log-file=" + os.path.join(d, "munged.log"),
                       "--seed-file=" + os.path.join(d, "munged.seed"), "--num-threads=2"]

    def _write_conf(self, host):
        for sub in ("state", "spool", "log", "run"):
            os.mkdir(os.path.join(self.dir, sub))
        self.ctld_port, self.slurmd_port = _free_port(), _free_port()
        p = lambda *parts: os.path.join(self.dir, *parts)  # noqa: E731
        lines = [
            "ClusterName=loopbench",
            "SlurmctldHost=%s(127.0.0.1)" % host,
            "SlurmctldPort=%d" % self.ctld_port,
            "SlurmdPort=%d" % self.slurmd_port,
            "SlurmUser=root",
            "SlurmdUser=root",
            "AuthType=auth/munge",
            "CredType=cred/munge",
            "AuthInfo=socket=%s" % self.munge_socket,
            "CommunicationParameters=NoInAddrAny,NoCtldInAddrAny",
            "ProctrackType=proctrack/linuxproc",
            "TaskPlugin=task/none",
            "SchedulerType=sched/backfill",
            "SchedulerParameters=batch_sched_delay=0,sched_min_interval=0",
            "SelectType=select/cons_tres",
            "SelectTypeParameters=CR_Core",
            "MailProg=/bin/true",
            "ReturnToService=2",
            "MpiDefault=none",
            "JobAcctGatherType=jobacct_gather/none",
            "AccountingStorageType=accounting_storage/none",
            "JobCompType=jobcomp/none",
            "StateSaveLocation=%s" % p("state"),
            "SlurmdSpoolDir=%s" % p("spool"),
            "SlurmctldPidFile=%s" % p("run", "slurmctld.pid"),
            "SlurmdPidFile=%s" % p("run", "slurmd.pid"),
            "SlurmctldLogFile=%s" % p("log", "slurmctld.log"),
            "SlurmdLogFile=%s" % p("log", "slurmd.log"),
            "SlurmdDebug=info",
            "SlurmctldDebug=info",
            _node_line(host),
            "PartitionName=test Nodes=%s Default=YES MaxTime=INFINITE State=UP" % host,
        ]
        self.conf = p("slurm.conf")
        with open(self.conf, "w") as f:
            f.write("\n".join(lines) + "\n")

    # --- processes -----------------------------------------------------------------------------
    def _start(self, name, argv, user=None):
        out = open(os.path.join(self.dir, "log", name + ".stdout"), "w")
        kwargs = {}
        if user is not None:
            kwargs = dict(user=user.pw_uid, group=user.pw_gid, extra_groups=[])
        proc = subprocess.Popen(argv, stdout=out, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                env=self.env, preexec_fn=_die_with_parent, **kwargs)
        out.close()
        self.procs.append((name, proc))
        return proc

    def _wait_for(self, what, check, timeout_s=30):
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            for name, proc in self.procs:
                if proc.poll() is not None:
                    raise RuntimeError("%s exited with %s while waiting for %s; see %s" % (
                        name, proc.returncode, what, os.path.join(self.dir, "log")))
            if check():
                return
            time.sleep(0.1)
        raise RuntimeError("timed out waiting for %s; see %s" % (what, os.path.join(self.dir, "log")))

    def _quiet(self, argv):
        return subprocess.run(argv, capture_output=True, text=True, env=self.env, check=False)

    def start(self):
        if os.geteuid() != 0:
            raise Skip("the test cluster runs slurmctld/slurmd/munged as root; we are uid %d" % os.geteuid())
        self.timings_s["install"] = ensure_installed(os.path.join(tempfile.gettempdir(), "loopbench_slurm_apt.log"))
        host = _loopback_hostname()
        self.dir = tempfile.mkdtemp(prefix="loopbench_slurm_")
        os.chmod(self.dir, 0o755)
        start = time.monotonic()
        munge_user, munged = self._write_munge()
        self._write_conf(host)
        self.env = dict(os.environ, SLURM_CONF=self.conf)
        for k in [k for k in self.env if k.startswith(("SLURM_", "SBATCH_", "SQUEUE_", "SACCT_")) and k != "SLURM_CONF"]:
            del self.env[k]  # an outer Slurm job's settings must not leak into this cluster
        self._start("munged", munged, user=munge_user)
        self._wait_for("munged's socket", lambda: os.path.exists(self.munge_socket))
        self._start("slurmctld", ["slurmctld", "-D", "-f", self.conf])
        self._wait_for("slurmctld", lambda: self._quiet(["squeue", "-h"]).returncode == 0)
        self._start("slurmd", ["slurmd", "-D", "-f", self.conf, "-N", host])
        self._wait_for("the node to be idle",
                       lambda: self._quiet(["sinfo", "-h", "-N", "-o", "%T"]).stdout.strip() == "idle")
        self.timings_s["start"] = time.monotonic() - start
        return self

    def listening(self):
        """[(pid name, local address)] of TCP listeners owned by our daemons (via ss, when present)."""
        if shutil.which("ss") is None:
            return None
        out = self._quiet(["ss", "-ltnpH"]).stdout
        pids = {str(proc.pid): name for name, proc in self.procs}
        found = []
        for line in out.splitlines():
            parts = line.split()
            for pid, name in pids.items():
                if "pid=%s," % pid in line:
                    found.append((name, parts[3]))
        return found

    def stop(self):
        """Cancels what is left, then stops exactly the daemons started here, last started first."""
        if self.env is not None and any(n == "slurmctld" and p.poll() is None for n, p in self.procs):
            self._quiet(["scancel", "--full", "--user=root"])
            deadline = time.monotonic() + 10
            while time.monotonic() < deadline and self._quiet(["squeue", "-h"]).stdout.strip():
                time.sleep(0.2)
        for name, proc in reversed(self.procs):
            if proc.poll() is None:
                proc.terminate()
                try:
                    proc.wait(timeout=10)
                except subprocess.TimeoutExpired:
                    proc.kill()
                    proc.wait()
        still = [name for name, proc in self.procs if proc.poll() is None]
        self.procs_stopped = not still
        if self.dir and not self.keep:
            shutil.rmtree(self.dir, ignore_errors=True)
        return still

    def __enter__(self):
        try:
            return self.start()
        except BaseException:
            self.stop()
            raise

    def __exit__(self, *exc):
        self.stop()
        return False


def stray_slurm_processes():
    """PIDs of slurmctld/slurmd/slurmstepd/munged processes still alive anywhere on the machine."""
    found = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open("/proc/%s/comm" % entry) as f:
                comm = f.read().strip()
            with open("/proc/%s/stat" % entry) as f:
                state = f.read().rsplit(")", 1)[1].split()[0]
        except OSError:
            continue
        if comm in ("slurmctld", "slurmd", "slurmstepd", "munged") and state != "Z":
            found.append((int(entry), comm))
    return found
