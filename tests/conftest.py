"""Test set-up: compile the Numba kernels into a cache private to this test session.

Numba's on-disk cache tracks only each kernel's own source file, so a kernel that inlines a
function from another, edited file could be served stale; a fresh cache rules that out.
"""

import os
import tempfile

os.environ.setdefault("NUMBA_CACHE_DIR", tempfile.mkdtemp(prefix="swarmhunt-numba-"))
# One general kernel for the whole suite instead of one per (strategy, obstacles, faults,
# grid) combination (engine.loop.switches); tests/test_kernel_switches.py checks that the
# specialised kernels give the same runs bit for bit.
os.environ.setdefault("SWARMHUNT_KERNELS", "general")
