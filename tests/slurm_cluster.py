"""A real single-node SLURM cluster on this machine, for the tests of the SLURM path.

Installs Debian's ``slurm-wlm`` and ``munge`` when missing, starts ``munged``
(unless one runs), ``slurmctld`` and ``slurmd`` with state, spool and logs in a
temporary directory and the configuration at ``/etc/slurm/slurm.conf``, where
every SLURM client looks (the executor plugin strips ``SLURM_*`` variables,
``SLURM_CONF`` included, inside jobs). A machine that already has that file has
a SLURM of its own and is not touched. On exit it stops what it started,
removes the files it wrote and purges what it installed, so the machine is left
as it was found. No accounting database: job states come
from ``squeue --states=all``, which keeps finished jobs for ``MinJobAge``
(set to an hour here, far beyond the test, so no job can drop out of sight
while Snakemake still asks about it).

Raises :class:`ClusterUnavailable` with the reason when the cluster cannot
start (no root, no package source, daemons refused), for the test to skip with it.
"""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import tempfile
import time
from pathlib import Path

PACKAGES = ("slurm-wlm", "munge")
SLURM_CONF = Path("/etc/slurm/slurm.conf")
MUNGE_SOCKET_DIR = Path("/run/munge")


class ClusterUnavailable(RuntimeError):
    """The single-node cluster could not be started here; the message says why."""


def _installed_packages() -> set[str]:
    listed = subprocess.run(
        ["dpkg-query", "-W", "-f", "${Package} ${Status}\\n"], capture_output=True, text=True, check=False
    )
    return {line.split()[0] for line in listed.stdout.splitlines() if line.endswith("installed")}


def _run(command: list[str], **kwargs) -> subprocess.CompletedProcess:
    return subprocess.run(command, capture_output=True, text=True, check=False, **kwargs)


class SingleNodeSlurm:
    """Context manager: ``with SingleNodeSlurm() as cluster: cluster.env`` (environment for SLURM clients)."""

    def __init__(self, cpus: int = 2, memory_mb: int = 8000) -> None:
        self.cpus, self.memory_mb = cpus, memory_mb
        self.host = socket.gethostname()
        self.directory: Path | None = None
        self.added_packages: set[str] = set()
        self.started: list[str] = []  # pid files of the daemons this started
        self.env: dict[str, str] = {}
        self.wrote_conf = False
        self.made_conf_dir = False

    def __enter__(self) -> SingleNodeSlurm:
        try:
            self._install()
            self._configure()
            self._start()
        except BaseException:
            self.__exit__(None, None, None)
            raise
        return self

    def __exit__(self, *exc) -> None:
        for pid_file in reversed(self.started):
            self._stop(Path(pid_file))
        self.started.clear()
        if self.wrote_conf:
            SLURM_CONF.unlink(missing_ok=True)
            if self.made_conf_dir:
                shutil.rmtree(SLURM_CONF.parent, ignore_errors=True)
            self.wrote_conf = False
        if self.directory and self.directory.exists():
            shutil.rmtree(self.directory, ignore_errors=True)
        if self.added_packages:
            _run(["apt-get", "purge", "-y", "-qq", *sorted(self.added_packages)], env=self._apt_env())
            self.added_packages.clear()

    # Steps -------------------------------------------------------------------------------

    @staticmethod
    def _apt_env() -> dict[str, str]:
        return {**os.environ, "DEBIAN_FRONTEND": "noninteractive"}

    def _install(self) -> None:
        if os.geteuid() != 0:
            raise ClusterUnavailable("starting SLURM daemons needs root, and this test runs as a normal user")
        before = _installed_packages()
        missing = [p for p in PACKAGES if p not in before]
        if not missing:
            return
        installed = _run(["apt-get", "install", "-y", "-qq", *missing], env=self._apt_env())
        if installed.returncode != 0:
            _run(["apt-get", "update", "-qq"], env=self._apt_env())
            installed = _run(["apt-get", "install", "-y", "-qq", *missing], env=self._apt_env())
        self.added_packages = _installed_packages() - before
        if installed.returncode != 0:
            raise ClusterUnavailable(
                f"could not install {' '.join(missing)}: {installed.stderr.strip()[-500:]}"
            )

    def _configure(self) -> None:
        if SLURM_CONF.exists():
            raise ClusterUnavailable(
                f"{SLURM_CONF} exists: this machine has a SLURM of its own, left untouched"
            )
        self.directory = Path(tempfile.mkdtemp(prefix="gsl-slurm-"))
        d = self.directory
        for sub in ("state", "spool", "log"):
            (d / sub).mkdir()
        self.made_conf_dir = not SLURM_CONF.parent.exists()
        SLURM_CONF.parent.mkdir(exist_ok=True)
        self.wrote_conf = True
        SLURM_CONF.write_text(
            f"""ClusterName=gsltest
SlurmctldHost={self.host}
SlurmUser=root
SlurmctldPort=16817
SlurmdPort=16818
AuthType=auth/munge
StateSaveLocation={d}/state
SlurmdSpoolDir={d}/spool
SlurmctldPidFile={d}/slurmctld.pid
SlurmdPidFile={d}/slurmd.pid
SlurmctldLogFile={d}/log/slurmctld.log
SlurmdLogFile={d}/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
MinJobAge=3600
ReturnToService=2
MpiDefault=none
NodeName={self.host} CPUs={self.cpus} RealMemory={self.memory_mb} State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
"""
        )
        self.env = {k: v for k, v in os.environ.items() if k != "SLURM_CONF"}

    def _start(self) -> None:
        assert self.directory is not None
        if _run(["munge", "-n"]).returncode != 0:  # no munged answering yet: start one
            MUNGE_SOCKET_DIR.mkdir(exist_ok=True)
            shutil.chown(MUNGE_SOCKET_DIR, "munge", "munge")
            pid_file = self.directory / "munged.pid"
            started = _run(["runuser", "-u", "munge", "--", "/usr/sbin/munged", "--pid-file", str(pid_file)])
            if started.returncode != 0:
                raise ClusterUnavailable(f"munged did not start: {started.stderr.strip()}")
            self.started.append(str(pid_file))
        for daemon in ("slurmctld", "slurmd"):
            started = _run([f"/usr/sbin/{daemon}"], env=self.env)
            if started.returncode != 0:
                raise ClusterUnavailable(f"{daemon} did not start: {started.stderr.strip()}")
            self.started.append(str(self.directory / f"{daemon}.pid"))
        deadline = time.time() + 60
        while time.time() < deadline:
            state = _run(["sinfo", "--noheader", "--format=%T"], env=self.env).stdout.strip()
            if state == "idle":
                return
            time.sleep(0.5)
        log = (self.directory / "log" / "slurmd.log").read_text(errors="replace")[-800:]
        raise ClusterUnavailable(f"the node did not become idle (sinfo: {state!r}); slurmd log: {log}")

    @staticmethod
    def _stop(pid_file: Path) -> None:
        if not pid_file.exists():
            return
        try:
            pid = int(pid_file.read_text().split()[0])
        except (OSError, ValueError, IndexError):
            return
        for sig in (15, 9):
            try:
                os.kill(pid, sig)
            except ProcessLookupError:
                return
            for _ in range(50):
                try:
                    os.kill(pid, 0)
                except ProcessLookupError:
                    return
                time.sleep(0.1)

    # Queries -----------------------------------------------------------------------------

    def jobs(self) -> list[dict[str, str]]:
        """Every job the cluster knows of (finished ones included): id, state, comment."""
        listed = _run(["squeue", "--states=all", "--noheader", "--format=%i|%T|%k"], env=self.env)
        jobs = []
        for line in listed.stdout.splitlines():
            job_id, state, comment = line.split("|", 2)
            jobs.append({"id": job_id, "state": state, "comment": comment})
        return jobs
