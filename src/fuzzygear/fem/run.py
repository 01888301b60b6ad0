"""Running CalculiX and reading its results."""

import os
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..processes import pdeathsig_child

CCX_PACKAGE = "calculix-ccx"


def check_gmsh():
    """gmsh's Python SDK is importable, or a clear error naming the pip extra (before any
    worker starts)."""
    try:
        import gmsh  # noqa: F401
    except (ImportError, OSError) as exc:
        raise InputError("fem", f"the gmsh Python SDK cannot be loaded ({exc}): install the "
                         "fem extra (pip install 'fuzzygear[fem]') and the Debian libraries of "
                         "install-debian-deps.sh") from None


def ccx_path():
    """The ccx executable, or a clear error naming the Debian package."""
    exe = os.environ.get("FUZZYGEAR_CCX") or shutil.which("ccx")
    if not exe:
        raise InputError("fem", f"CalculiX 'ccx' not found: install the Debian package "
                         f"{CCX_PACKAGE} (apt-get install -y {CCX_PACKAGE}) or set FUZZYGEAR_CCX")
    return exe


def run_ccx(deck: Path, threads=1, timeout=3600):
    """Run ``ccx`` on ``deck`` (a .inp file) in its folder; returns the .dat path."""
    env = dict(os.environ, OMP_NUM_THREADS=str(threads), CCX_NPROC_EQUATION_SOLVER=str(threads))
    job = deck.with_suffix("")
    # killed with the process that runs it, however that ends: a worker killed by a stopped
    # command, or the command itself (``processes.pdeathsig_child``)
    p = subprocess.run([ccx_path(), "-i", job.name], cwd=deck.parent, env=env,
                       capture_output=True, text=True, timeout=timeout,
                       preexec_fn=pdeathsig_child)
    (deck.parent / f"{job.name}.log").write_text(p.stdout + p.stderr)
    dat = deck.with_suffix(".dat")
    if p.returncode != 0 or "*ERROR" in p.stdout or not dat.exists():
        tail = "\n".join(p.stdout.strip().splitlines()[-5:])
        raise RuntimeError(f"ccx failed on {deck.name} (rc {p.returncode}): {tail}")
    return dat


_BLOCK = re.compile(r"(forces|displacements) \(\w+,\w+,\w+\) for set (\S+) and time\s+(\S+)")


def read_node_prints(dat: Path):
    """``*NODE PRINT`` blocks of a .dat file: list per step of {(kind, set): {node: (x, y)}}, kind
    "forces" or "displacements"."""
    steps, cur, last_time = [], None, None
    for line in Path(dat).read_text().splitlines():
        m = _BLOCK.search(line)
        if m:
            if m.group(3) != last_time:
                steps.append({})
                last_time = m.group(3)
            cur = steps[-1].setdefault((m.group(1), m.group(2)), {})
            continue
        parts = line.split()
        if cur is not None and len(parts) == 4:
            try:
                cur[int(parts[0])] = (float(parts[1]), float(parts[2]))
            except ValueError:
                cur = None
        elif cur is not None and parts:
            cur = None
    return steps


def read_reactions(dat: Path):
    """Reaction forces per step: list of {node: (fx, fy)} (the first printed force set)."""
    return [next(v for (k, _), v in st.items() if k == "forces")
            for st in read_node_prints(dat)]


_CF = re.compile(r"statistics for slave set (\S+), master set (\S+) and time\s+(\S+)")


def read_contact_forces(dat: Path):
    """Total contact force of each pair (``*CONTACT PRINT`` / ``CF``), per step: list of
    {slave set: (force (fx, fy) N on the slave, its point of application (x, y) mm)}."""
    steps, last_time = [], None
    lines = Path(dat).read_text().splitlines()
    for i, line in enumerate(lines):
        m = _CF.search(line)
        if not m:
            continue
        if m.group(3) != last_time:
            steps.append({})
            last_time = m.group(3)
        force = [float(v) for v in lines[i + 4].split()[:2]]
        point = [float(v) for v in lines[i + 8].split()[:2]]
        steps[-1][m.group(1)] = (force, point)
    return steps


def read_contact_file(frd: Path):
    """Nodal contact pressures (MPa) written by ``*CONTACT FILE`` / ``CSTR`` into a .frd file:
    one {node: pressure} per output (step), the slave nodes' CPRESS values."""
    steps, cur = [], None
    with Path(frd).open() as fh:
        for line in fh:
            if line.startswith(" -4  CONTACT"):
                cur = {}
                steps.append(cur)
            elif cur is not None and line.startswith(" -1"):
                p = float(line[49:61])  # fields: node (10), COPEN, CSLIP1, CSLIP2, CPRESS, ...
                if p != 0.0:
                    cur[int(line[3:13])] = p
            elif cur is not None and line.startswith(" -3"):
                cur = None
    return steps


def hub_moment(reactions: dict, nodes, centre):
    """Moment (N mm, CCW) of nodal reactions about ``centre``."""
    ids = np.array(sorted(reactions))
    f = np.array([reactions[i] for i in ids])
    r = nodes[ids - 1] - np.asarray(centre)
    return float(np.sum(r[:, 0] * f[:, 1] - r[:, 1] * f[:, 0]))
