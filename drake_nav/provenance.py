"""Which drake_nav code runs: a digest of the package's files and robot models.

``drake-nav bench`` records the digest of the code it starts with in ``bench.json``; each
worker checks that the code it imported has the same digest before an episode runs (a bench
started from one copy of the code while another is first on ``sys.path``, or whose files
changed while it ran, is told apart), and a resume with other code is refused.

:func:`platform_info` names what else decides an episode's last bits: numpy picks its kernels
by the CPU's instruction sets (AVX-512 or not), and the closed loop carries a last-bit
difference into a different episode. The same seed gives the same episode where the code and
this record are the same.
"""

import functools
import hashlib
import platform
from importlib import metadata
from pathlib import Path

__all__ = ["PACKAGE", "code_digest", "package_code", "platform_info"]

#: The directory of the drake_nav package this process imported.
PACKAGE = Path(__file__).resolve().parent


def _files(root: Path, prefix: str = "") -> list:
    """[(name, path)] of every file under root, named prefix + its path relative to root;
    ``__pycache__`` directories and compiled files left out."""
    return [
        (prefix + p.relative_to(root).as_posix(), p)
        for p in root.rglob("*")
        if p.is_file() and "__pycache__" not in p.parts and p.suffix not in (".pyc", ".pyo")
    ]


def code_digest(files) -> str:
    """The sha256 over [(name, path)] files, in the order of their names: each name and its
    file's bytes (length-prefixed, so no two lists give the same stream)."""
    h = hashlib.sha256()
    for name, path in sorted(files):
        rel, data = name.encode("utf-8"), Path(path).read_bytes()
        h.update(len(rel).to_bytes(8, "little") + rel + len(data).to_bytes(8, "little") + data)
    return h.hexdigest()


@functools.cache
def package_code() -> dict:
    """{"path": the imported package's directory, "sha256": the :func:`code_digest` of its
    files and of the robot models, named as in an installed package (``models/...``, which
    sits beside the package in a source tree)}, taken once per process (the code a process
    imported does not change under it)."""
    from drake_nav.resources import models_dir

    files = _files(PACKAGE)
    models = models_dir().resolve()
    if PACKAGE not in models.parents:
        files += _files(models, "models/")
    return {"path": str(PACKAGE), "sha256": code_digest(files)}


def _version(dist: str) -> str:
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return "not installed"


@functools.cache
def platform_info() -> dict:
    """{"python", "numpy", "scipy", "drake": versions; "cpu_features": the instruction sets
    numpy dispatches its kernels to on this CPU (``NPY_DISABLE_CPU_FEATURES`` removes some;
    empty where numpy does not say)}, taken once per process."""
    import numpy as np

    try:
        from numpy._core import _multiarray_umath as umath

        features = [k for k in umath.__cpu_dispatch__ if umath.__cpu_features__.get(k)]
        features = list(umath.__cpu_baseline__) + features
    except (ImportError, AttributeError):
        features = []
    return {
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": _version("scipy"),
        "drake": _version("drake"),
        "cpu_features": features,
    }
