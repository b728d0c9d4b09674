"""The DC-motor reading options whose meaning lives in the closed loop itself.

Each list is defined once, here or in the module whose code interprets it; the schema of
:mod:`motorde.families.dc_motor.loop` takes its ``choices`` from these names, and the numba
encoder (:mod:`motorde.families.dc_motor.fast`) turns a value into its position, which is
the integer code the kernel compares with (``tests/families/dc_motor/test_dc_option_codes.py``
checks every code). The other lists of the schema live where they are interpreted:

=====================================  =====================================================
option                                 list
=====================================  =====================================================
controller.acceleration                ``controllers.inverse_dynamics.ACCELERATION_ESTIMATES``
controller.p1p6_sign                   ``controllers.inverse_dynamics.P1P6_SIGNS`` (a sign)
filter.kind, filter.init               ``controllers.parameter_filter.FILTER_KINDS, FILTER_INITS``
window.quadrature                      ``problems.dc_window.QUADRATURES``
optimiser.engine                       ``problems.dc_window.ENGINES``
optimiser.violation_measure            ``core.problem.VIOLATION_MEASURES``
optimiser.bounds_handling              ``optimisers.de_variants.BOUNDS_HANDLING``
optimiser.current_to_rand_bin_base     ``optimisers.de_variants.CTR_BIN_BASES``
optimiser.index_sampler                ``optimisers.de_variants.INDEX_SAMPLERS``
optimiser.ranking, decision.rule       ``optimisers.decision.RANKINGS, DECISION_RULES``
optimiser.tie_rule, optimiser.survival ``optimisers.selection.TIE_RULES, SURVIVAL``
=====================================  =====================================================

Adding a reading option (or a value to one): define or extend its list in its home, use it as
the schema's ``choices`` (``dc_motor.SCHEMA``) and branch on it in the numpy reference; then
either give it a kernel code (an ``I_*`` slot and ``<PREFIX>_<VALUE>`` constants in
``kernels/dc_kernels.py``, a row of ``dc_motor_fast.KERNEL_CODED``, the branch in the kernel)
or say in ``dc_motor_fast.ENCODED_IN_PYTHON`` what it becomes instead.
``tests/families/dc_motor/test_dc_option_codes.py`` fails until one of the two is done.
"""
from __future__ import annotations

from motorde.core.choices import choices

# controller.timing (reading note 0): the window ends at t_{k+1} and u_{k+1} uses x_{k+1}
# (current), or Algorithm 1 read literally, the window ends at t_k and u_{k+1} uses x_k (delayed)
TIMINGS = choices("Timings", "current delayed")
# window.constraint_u_over (reading note 3): g1/g2 on the next control only, or also at every
# window sample (DC eqs. 15-16, "t_n in Omega")
CONSTRAINT_U_OVER = choices("ConstraintUOver", "next window")
# window.constraint_u (reading note 3): the u of g1/g2 after the DC eq. 28 filter, or the raw one
CONSTRAINT_U = choices("ConstraintU", "applied raw")
# memory.seed_previous (reading note 8, issue 11): the previous filtered (applied) or raw p_bar
# seeds the population when the memory has no member, or nothing does (none: NP random
# individuals, one reading of Exp 2/3's "the external memory is removed")
SEED_PREVIOUS = choices("SeedPrevious", "filtered raw none")
# decision.set (reading notes 7, 12): the decision maker picks from the memory or the population
DECISION_SETS = choices("DecisionSets", "archive population")
# memory.nds_count (issue 11, mean_nds readings): the memory size a window reports (its
# ``window_n_front``, averaged into mean_nds) is counted after the last generation (end), or as
# the memory the window starts from, after re-evaluation and re-filtering (start)
NDS_COUNTS = choices("NdsCounts", "end start")
