"""Compiled (numba) kernels; they import nothing else of motorde (numpy, numba, stdlib only).

:mod:`.dc`: the DC-motor on-line tuning loop (MDE, and NSGA-II / PSO for Exp 4), one module per
job, driven by ``motorde.families.dc_motor.fast`` (which turns a config into the kernels' option
codes); :mod:`.moo_kernels`: the NSGA-II ranking of the Exp-4 Python loop; :mod:`.cvt`: the CVT
simulation; :mod:`.libm`: the C library's math functions as ufuncs. :mod:`.twins` lists each
kernel with its numpy reference and its test; :mod:`.warm` fills numba's cache.

Importing this package points numba's on-disk cache at a directory keyed on all its sources
(:mod:`.cache`), before any kernel is decorated.
"""
from pathlib import Path as _Path

# numba names a cache folder after the directory of each kernel file as it was imported, without
# resolving links, so a tree reached by two spellings (a symlink, as in a worktree's PYTHONPATH)
# would compile once for each; loading the kernel modules from the resolved folder gives one.
__path__[:] = [str(_Path(p).resolve()) for p in __path__]

from motorde.kernels.cache import configure as _configure_cache  # noqa: E402

_configure_cache()
