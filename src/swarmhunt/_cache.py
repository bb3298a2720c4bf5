"""Keep Numba's on-disk kernel cache consistent with the package's source.

Numba (``cache=True``) checks only each kernel's own source file, so a kernel that inlines a
function or constant from another, changed module (say ``params.P_GAMMA``) could be served
stale and silently wrong. On first import of any kernel module this compares a hash of every
source file of the package with the one stamped beside the cache, and clears the package's
cached kernels when they differ. It touches nothing but swarmhunt's own cache files.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

_PKG = Path(__file__).resolve().parent


def _cache_dirs() -> list[Path]:
    from numba.core import config

    dirs = [_PKG / "__pycache__"]
    if config.CACHE_DIR:
        dirs += [p for p in Path(config.CACHE_DIR).rglob(_PKG.name) if p.is_dir()]
    return dirs


def guard() -> None:
    import numba

    h = hashlib.sha1(numba.__version__.encode())
    for f in sorted(_PKG.glob("*.py")):
        h.update(f.name.encode())
        h.update(f.read_bytes())
    digest = h.hexdigest()
    for d in _cache_dirs():
        stamp = d / "swarmhunt-kernels.sha1"
        try:
            if stamp.is_file() and stamp.read_text() == digest:
                continue
            for f in list(d.glob("*.nbi")) + list(d.glob("*.nbc")):
                f.unlink()
            d.mkdir(parents=True, exist_ok=True)
            stamp.write_text(digest)
        except OSError:  # a read-only install: nothing to clear, nothing to stamp
            pass


guard()
