"""The table of twins: each compiled kernel, the numpy reference it mirrors, and the test that ties them.

One row per kernel (``TWINS``), the way pymoo keeps a table of its functions. A compiled
function that is only a building block of a kernel, with no reference of its own, is listed in
``PARTS`` with the kernel whose test covers it. ``tests/kernels/test_twins.py`` fails when a
compiled function of this package has neither a row nor a part entry, when a row's reference
or test does not exist, or when a part names a kernel that has no row.

Names are dotted paths written as text (this package imports nothing else of the project): the
kernel relative to ``motorde.kernels``, the reference absolute, the test as a pytest node
(``path::function``, parameters left out).
"""
from __future__ import annotations

from typing import NamedTuple


class Twin(NamedTuple):
    kernel: str      # module.function under motorde.kernels
    reference: str   # the numpy (or plain Python) function it mirrors
    test: str        # the test that compares the two


_KM = "tests/kernels/test_kernels_match_reference.py::"
_RUN = _KM + "test_tiny_runs_agree_for_every_option"
_NSGA = "tests/kernels/test_nsga2_kernels.py::"
_PSO = "tests/kernels/test_pso_kernels.py::"
_EXP4 = "tests/families/dc_motor/test_exp4_whole_run.py::test_whole_run_equals_the_python_loop"
_ENG = "tests/families/dc_motor/test_exp4_engines.py::"
_DC = "motorde.families.dc_motor"

TWINS: tuple[Twin, ...] = (
    # --- DC motor: plant, controller, filter (DC eqs. 1, 2, 28) ---
    Twin("dc_kernels.plant_step", "motorde.plants.dc_motor.euler_step", _KM + "test_plant_step_bit_for_bit"),
    Twin("dc_kernels.control_u", "motorde.controllers.inverse_dynamics.control", _RUN),
    Twin("dc_kernels.eq28_filter", "motorde.controllers.parameter_filter.eq28_filter", _RUN),
    Twin("dc_kernels.filter_state", "motorde.controllers.parameter_filter.filter_state", _RUN),
    # --- the window problem ---
    Twin("dc_kernels.evaluate_window", "motorde.problems.dc_window.DCWindowProblem.evaluate",
         _KM + "test_window_objectives_constraints_violation"),
    Twin("dc_kernels.evaluate_window_simd", "motorde.kernels.dc_kernels.evaluate_window",
         "tests/kernels/test_dc_simd_constraints.py::test_lockstep_constraints_equal_candidate_by_candidate"),
    Twin("dc_kernels.evaluate_window_into", "motorde.kernels.dc_kernels.evaluate_window",
         "tests/kernels/test_dc_simd.py::test_lockstep_objectives_equal_candidate_by_candidate"),
    Twin("dc_kernels.window_problem", _DC + ".loop.closed_loop", _RUN),
    Twin("dc_kernels.evaluate_rows", "motorde.core.problem.evaluate_population", _RUN),
    # --- random streams ---
    Twin("dc_kernels.pcg_permutation", "numpy.random.Generator.permutation",
         "tests/kernels/test_pcg_permutation.py::test_permutations_and_integer_blocks_follow_the_generator"),
    Twin("dc_kernels.pcg_next64", "numpy.random.Generator.random",
         "tests/kernels/test_pcg_stream.py::test_inline_stream_equals_generator"),
    # --- powers that do not depend on the CPU ---
    Twin("dc_kernels.np_scalar_power", "motorde.core.portable.power",
         "tests/core/test_portable.py::test_kernel_power_is_the_reference"),
    Twin("dc_kernels.power_into", "motorde.core.portable.power",
         "tests/core/test_portable.py::test_kernel_power_is_the_reference"),
    # --- DE operators (DC eq. 26) ---
    Twin("dc_kernels.distinct_indices", "motorde.optimisers.de_variants.distinct_indices",
         _KM + "test_distinct_indices_same_stream"),
    Twin("dc_kernels.distinct_indices_pcg", "motorde.kernels.dc_kernels.distinct_indices",
         "tests/kernels/test_dc_simd.py::test_branch_free_distinct_indices_equal_the_reference_loop"),
    Twin("dc_kernels.distinct_indices_lanes", "motorde.kernels.dc_kernels.distinct_indices",
         "tests/kernels/test_distinct_indices_lanes.py::test_lanes_equal_the_reference_loop_for_every_population_size"),
    Twin("dc_kernels.pcg_jump", "numpy.random.PCG64.advance", "tests/kernels/test_distinct_indices_lanes.py::test_jump_is_d_steps"),
    Twin("dc_kernels.binomial_mask", "motorde.optimisers.de_variants.binomial_mask",
         _KM + "test_crossover_masks_same_stream"),
    Twin("dc_kernels.exponential_mask", "motorde.optimisers.de_variants.exponential_mask",
         _KM + "test_crossover_masks_same_stream"),
    # the reference is the variant's own mutation, get_variant(name).mutate
    Twin("dc_kernels.mutate", "motorde.optimisers.de_variants.get_variant", _KM + "test_operators_bit_for_bit"),
    Twin("dc_kernels.distinct_indices_sequential", "motorde.optimisers.de_variants.distinct_indices_sequential",
         _KM + "test_sequential_sampler_same_stream_for_every_population_size"),
    Twin("dc_kernels.dir_before", "motorde.optimisers.mde.dir_precedence",
         _KM + "test_tiny_rand2dir_runs_agree_for_every_dir_order"),
    Twin("dc_kernels.trial_vectors", "motorde.optimisers.de_variants.trial_vectors", _KM + "test_trial_vectors_same_stream"),
    Twin("dc_kernels.repair", "motorde.optimisers.de_variants.repair", _KM + "test_repair_same_stream"),
    # --- ranking, decision (DC eq. 27), selection (Alg. 2), archive ---
    Twin("dc_kernels.rank_secondary", "motorde.optimisers.decision.ranking_key",
         _KM + "test_rank_order_matches_constrained_order"),
    Twin("dc_kernels.lp_distance", "motorde.optimisers.decision.lp_distance", _KM + "test_lp_distance_bit_for_bit"),
    Twin("dc_kernels.choose", "motorde.optimisers.decision.choose", _KM + "test_choose_same_index"),
    Twin("dc_kernels.child_survives", "motorde.optimisers.selection.child_survives", _KM + "test_selection_same_coins"),
    Twin("dc_kernels.merge", "motorde.optimisers.selection.merge", _KM + "test_selection_same_coins"),
    Twin("dc_kernels.archive_update", "motorde.optimisers.archive.update_archive",
         _KM + "test_archive_update_same_members_in_order"),
    Twin("dc_kernels.archive_insert", "motorde.optimisers.archive.update_archive",
         "tests/kernels/test_archive_changed_rows.py::test_replaced_rows_only_give_the_same_memory"),
    Twin("dc_kernels.front_mask", "motorde.optimisers.pareto.nondominated_mask", _RUN),
    # --- the on-line window solve (Alg. 1 lines 7-30) ---
    Twin("dc_kernels.mde_generation", "motorde.optimisers.mde.mde_optimise", _RUN),
    Twin("dc_kernels.reevaluate_memory", _DC + ".online.solve_window", _RUN),
    Twin("dc_kernels.lp_best_mask", _DC + ".online.solve_window", _RUN),
    Twin("dc_kernels.cap_memory", _DC + ".online.solve_window", _RUN),
    Twin("dc_kernels.induced_population", _DC + ".online.solve_window", _RUN),
    Twin("dc_kernels.decide", _DC + ".online.solve_window", _RUN),
    Twin("dc_kernels.solve_window", _DC + ".online.solve_window", _RUN),
    Twin("dc_kernels.run_closed_loop", _DC + ".loop.closed_loop", _KM + "test_short_horizon_rows_identical_to_numpy_engine"),
    # --- NSGA-II and PSO of Exp 4 ---
    Twin("dc_kernels.constrained_rank_into", "motorde.optimisers.nsga2.constrained_rank",
         _NSGA + "test_constrained_rank_equals_the_reference"),
    Twin("dc_kernels.crowding_into", "motorde.optimisers.nsga2.crowding_distance",
         _NSGA + "test_crowding_distance_equals_the_reference"),
    Twin("dc_kernels.survivor_order", "motorde.optimisers.nsga2.survive", _NSGA + "test_survivor_order_is_the_reference_lexsort"),
    Twin("dc_kernels.tournament_into", "motorde.optimisers.nsga2.tournament", _NSGA + "test_tournament_equals_the_reference"),
    Twin("dc_kernels.rules_tournament_into", "motorde.optimisers.nsga2.rules_tournament",
         _NSGA + "test_rules_tournament_equals_the_reference"),
    Twin("dc_kernels.sbx_into", "motorde.optimisers.nsga2.sbx", _NSGA + "test_sbx_equals_the_reference"),
    Twin("dc_kernels.polynomial_mutation_into", "motorde.optimisers.nsga2.polynomial_mutation",
         _NSGA + "test_polynomial_mutation_equals_the_reference"),
    Twin("dc_kernels.nsga2_generation", "motorde.optimisers.nsga2.nsga2_optimise", _EXP4),
    Twin("dc_kernels.truncate_leaders", "motorde.optimisers.pso.truncate_by_crowding",
         _PSO + "test_truncation_by_crowding_equals_the_reference"),
    Twin("dc_kernels.choose_leaders_into", "motorde.optimisers.pso.choose_leaders",
         _PSO + "test_choose_leaders_equals_the_reference"),
    Twin("dc_kernels.best_leaders_into", "motorde.optimisers.pso.best_leaders",
         _PSO + "test_best_and_ring_leaders_equal_the_reference"),
    Twin("dc_kernels.ring_leaders_into", "motorde.optimisers.pso.local_leaders",
         _PSO + "test_best_and_ring_leaders_equal_the_reference"),
    Twin("dc_kernels.pso_generation", "motorde.optimisers.pso.pso_optimise", _EXP4),
    Twin("dc_kernels.moo_generations", "motorde.optimisers.nsga2.nsga2_optimise", _EXP4),
    Twin("dc_kernels.nondominated_rank", "motorde.optimisers.pareto.nondominated_sort",
         _ENG + "test_numba_nondominated_rank_equals_numpy_sort"),
    Twin("dc_kernels.crowding_finite", "motorde.optimisers.nsga2.crowding_distance",
         _ENG + "test_numba_crowding_distance_is_bit_identical"),
    Twin("dc_kernels.run_closed_loop_moo", _DC + ".loop.closed_loop", _EXP4),
    # --- CVT (CVT eqs. 15-22) ---
    Twin("cvt.simulate_kernel", "motorde.plants.cvt.reference",
         "tests/plants/test_cvt.py::test_integrator_matches_radau_within_0p1_percent"),
    Twin("cvt.simulate_population", "motorde.kernels.cvt.simulate_kernel",
         "tests/kernels/test_cvt.py::test_population_kernel_equals_sequential_on_feasible_designs"),
    Twin("cvt.sincos_wrapped", "math.cos",
         "tests/kernels/test_cvt.py::test_sincos_polynomial_within_one_ulp_of_libm_on_the_wrapped_range"),
    Twin("cvt.rotor_acceleration", "motorde.plants.cvt.rhs", "tests/kernels/test_cvt.py::test_compiled_equations_equal_their_python_source"),
    Twin("cvt.phi1_integrand", "motorde.plants.cvt.closed_loop_rhs",
         "tests/kernels/test_cvt.py::test_compiled_equations_equal_their_python_source"),
    Twin("cvt.theta_R", "motorde.plants.cvt.rhs", "tests/kernels/test_cvt.py::test_compiled_equations_equal_their_python_source"),
    Twin("cvt.inertias", "motorde.plants.cvt.plant_params", "tests/kernels/test_cvt.py::test_compiled_equations_equal_their_python_source"),
    Twin("cvt.pi_control", "motorde.plants.cvt.closed_loop_rhs",
         "tests/kernels/test_cvt.py::test_compiled_equations_equal_their_python_source"),
    Twin("cvt.r_dynamics", "motorde.plants.cvt.plant_params", "tests/plants/test_cvt.py::test_integrator_matches_radau_within_0p1_percent"),
)

# building blocks: {kernel module.function: the twin whose test covers it}
PARTS: dict[str, str] = {
    "dc_kernels.pcg_next32": "dc_kernels.pcg_next64",
    "dc_kernels.pcg_interval": "dc_kernels.pcg_permutation",
    "dc_kernels.nan_last_less": "dc_kernels.crowding_into",
    "dc_kernels.dominates2": "dc_kernels.front_mask",
    "dc_kernels.window_acceleration": "dc_kernels.control_u",
    "dc_kernels.control_with": "dc_kernels.control_u",
    "dc_kernels.window_objectives_chunk": "dc_kernels.evaluate_window_simd",
    "dc_kernels.window_constraints_chunk": "dc_kernels.evaluate_window_simd",
    "dc_kernels.rank_before": "dc_kernels.mutate",
    "dc_kernels.crossover": "dc_kernels.trial_vectors",
    "dc_kernels.column_max": "dc_kernels.lp_distance",
    "dc_kernels.feasible_indices": "dc_kernels.choose",
    "dc_kernels.rows_equal": "dc_kernels.archive_update",
    "dc_kernels.copy_row": "dc_kernels.nsga2_generation",
    "dc_kernels.np_clip": "dc_kernels.pso_generation",
    "dc_kernels.np_maximum": "dc_kernels.pso_generation",
    "dc_kernels.front_ranks": "dc_kernels.constrained_rank_into",
    "dc_kernels.by_rank": "dc_kernels.constrained_rank_into",
    "dc_kernels.rank_and_crowding_into": "dc_kernels.nsga2_generation",
    "dc_kernels.moo_workspace": "dc_kernels.run_closed_loop_moo",
    "dc_kernels.closed_loop": "dc_kernels.run_closed_loop",
    "dc_kernels.con_width": "dc_kernels.run_closed_loop",
    "dc_kernels.tournament_draws": "dc_kernels.rules_tournament_into",
    "dc_kernels.constrained_dominates2": "dc_kernels.ring_leaders_into",
}
