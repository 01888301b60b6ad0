"""Influence coefficients computed once a gear: kept in this process and on disk.

A gear's coefficients depend on its tooth outline (teeth, module, pressure angle, tip and root,
profile shift, thinning, fillet), its hub radius, Poisson's ratio and the mesh and load sizes;
not on E or the face width, which only scale them, nor on the load, the flank modifications or
the mate. They are stored as ``<key>.npz`` under ``$FUZZYGEAR_CACHE`` (default
``$XDG_CACHE_HOME/fuzzygear``, else ``~/.cache/fuzzygear``), in ``ltca/``, written under a
temporary name and renamed into place: a kill leaves the file whole or absent. A file that
cannot be read or belongs to another key is computed again.
"""

import hashlib
import json
import os
import tempfile
from dataclasses import asdict, fields, replace
from pathlib import Path

import numpy as np

from . import influence
from .mesh import GearMeshSizes

FORMAT = 4  # of the stored coefficients; a change of the computation bumps it
_MEMORY = {}  # key -> Influence
_SEEN = {}  # (gear, bore, nu, settings) -> Influence


def folder() -> Path:
    base = os.environ.get("FUZZYGEAR_CACHE") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"), "fuzzygear")
    return Path(base) / "ltca"


def key(gear, bore_radius, nu, settings) -> str:
    """What the coefficients depend on, hashed: the outline (the face width aside), the hub,
    nu, the sizes, the number of load points."""
    shape = replace(gear, face_width=1.0, name="")
    data = [repr(shape), float(bore_radius), float(nu), asdict(settings), FORMAT]
    return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()[:20]


def gear_influence(gear, bore_radius, nu, settings) -> influence.Influence:
    """The ``Influence`` of ``gear`` at ``bore_radius`` with ``settings`` (resolved, mm):
    from this process's memory, the disk cache, or computed (and stored)."""
    found = _SEEN.get((gear, bore_radius, nu, settings))
    if found is not None:  # asked before here: no hash of the outline again
        return found
    k = key(gear, bore_radius, nu, settings)
    if k in _MEMORY:
        _SEEN[(gear, bore_radius, nu, settings)] = _MEMORY[k]
        return _MEMORY[k]
    path = folder() / f"{k}.npz"
    inf = _read(path, k)
    if inf is None:
        sizes = GearMeshSizes(settings.flank_size, settings.near_size, settings.far_size,
                              settings.body_size)
        inf = influence.compute(gear, bore_radius, nu, settings.patch, sizes, settings.points)
        _write(path, k, inf)
    _MEMORY[k] = _SEEN[(gear, bore_radius, nu, settings)] = inf
    return inf


def _read(path, k):
    try:
        with np.load(path) as data:
            if str(data["key"]) != k:
                return None
            return influence.Influence(**{f.name: (data[f.name] if data[f.name].ndim
                                                   else data[f.name].item())
                                          for f in fields(influence.Influence)})
    except (OSError, KeyError, ValueError, EOFError):
        return None  # absent, or not a whole file of this format: computed again


def _write(path, k, inf):
    """Store ``inf`` whole or not at all; an unwritable cache only costs the next run time."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=".npz", dir=path.parent)
        with os.fdopen(fd, "wb") as fh:
            np.savez(fh, key=k, **asdict(inf))
        os.replace(tmp, path)
    except OSError:
        if "tmp" in locals():
            Path(tmp).unlink(missing_ok=True)
