"""Compiled (numba) kernels; they import nothing else of motorde (numpy, numba, stdlib only).

:mod:`.dc_kernels`: the DC-motor on-line tuning loop for algorithm "mde", driven by
``motorde.families.dc_motor.fast`` (which turns a config into the kernels' option codes);
:mod:`.moo_kernels`: the NSGA-II / PSO ranking of the Exp-4 loop.
"""
