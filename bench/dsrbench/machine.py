"""The description of the machine and build that heads every results file (and `results.json`'s "machine").

CPU model from /proc/cpuinfo (else lscpu), memory from /proc/meminfo, the
commit (marked when the tree has uncommitted changes) and branch, the dsr
and rustc versions, and the load average at the start: what a reader needs
to judge whether two results files are comparable.
"""

import datetime
import os
import platform
import re
import shutil
import socket
import subprocess
from pathlib import Path

from . import REPO
from .report import md_table


def machine_info(dsr):
    """A dict describing the machine, the checkout and the toolchain (`dsr`: the binary that is measured)."""
    cpu = None
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    if cpu is None and shutil.which("lscpu"):
        out = subprocess.run(["lscpu"], capture_output=True, text=True).stdout
        m = re.search(r"Model name:\s*(.+)", out)
        cpu = m.group(1).strip() if m else None
    mem = None
    try:
        m = re.search(r"MemTotal:\s*(\d+) kB", Path("/proc/meminfo").read_text())
        mem = f"{int(m.group(1)) / 1048576:.1f} GiB" if m else None
    except OSError:
        pass

    def git(*args):
        r = subprocess.run(["git", "-C", str(REPO), *args], capture_output=True, text=True)
        return r.stdout.strip() if r.returncode == 0 else None

    commit = git("rev-parse", "HEAD")
    dirty = git("status", "--porcelain", "--untracked-files=no")
    dsr_version = subprocess.run([dsr, "--version"], capture_output=True, text=True).stdout.strip()
    rustc = shutil.which("rustc")
    rustc_v = subprocess.run([rustc, "--version"], capture_output=True, text=True).stdout.strip() if rustc else None
    try:
        affinity = len(os.sched_getaffinity(0))
    except AttributeError:
        affinity = os.cpu_count()
    return {
        "date": datetime.datetime.now().astimezone().isoformat(timespec="seconds"),
        "host": socket.gethostname(),
        "cpu": cpu or platform.processor() or "unknown",
        "cores": os.cpu_count(),
        "cores_usable": affinity,
        "memory": mem,
        "os": platform.platform(),
        "commit": (commit or "unknown") + (" (with uncommitted changes)" if dirty else ""),
        "branch": git("rev-parse", "--abbrev-ref", "HEAD"),
        "dsr": dsr_version,
        "rustc": rustc_v,
        "python": platform.python_version(),
        "load": " ".join(f"{x:.2f}" for x in os.getloadavg()),
    }


def machine_md(m, args):
    """The machine description `m` (and the run's threads and runs) as a two-column markdown table."""
    rows = [
        ("Date", m["date"]),
        ("Host", m["host"]),
        ("CPU", m["cpu"]),
        ("Cores", f"{m['cores']} ({m['cores_usable']} usable by this process); threads used: {args.threads}"),
        ("Memory", m["memory"]),
        ("OS", m["os"]),
        ("dsr commit", f"{m['commit']} on {m['branch']}"),
        ("dsr", m["dsr"]),
        ("rustc", m["rustc"]),
        ("Load average at start (1, 5, 15 min)", m["load"]),
        ("Runs per measurement (median)", args.runs),
    ]
    return md_table(["", ""], rows)
