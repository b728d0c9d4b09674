"""Every DC-motor reading option is checked by at least one constructed-case test (issue 11, item 7).

A reading option is a schema key that chooses between readings of the paper: every string
option with choices (except ``optimiser.engine``, an implementation choice whose two engines
are tied together by test_kernels_match_reference), every boolean, and the memory's seed
fraction and cap. Each maps to tests whose expected outcome is derived by hand or from the
paper's text, and which fail when the numpy reference's branch is swapped for another choice's
(the kernel's branches are tied to the reference by the engine-agreement tests). A new reading
option without an entry here fails ``test_every_reading_option_is_listed``.
"""
from __future__ import annotations

import re
from pathlib import Path

import pytest

from motorde.families.dc_motor import loop as dc_motor

TESTS = Path(__file__).resolve().parents[2]
NOT_READINGS = {"optimiser.engine"}
NUMERIC_READINGS = {"memory.seed_fraction", "memory.cap"}

CONSTRUCTED = {
    "plant.clip_u": ["families/dc_motor/test_plant_input_readings.py::test_plant_sees_the_clipped_or_the_commanded_input"],
    "controller.p1p6_sign": ["plants/test_controller.py::test_derived_sign_linearises_the_speed_loop",
                             "plants/test_controller.py::test_printed_sign_misses_by_two_p1_p6"],
    "controller.acceleration": ["plants/test_controller.py::test_acceleration_estimates"],
    "controller.timing": ["families/dc_motor/test_closed_loop.py::test_literal_delayed_timing_destabilises_even_the_oracle",
                          "families/dc_motor/test_closed_loop.py::test_oracle_is_stable_with_current_timing"],
    "window.quadrature": ["problems/test_quadrature_reading.py::test_j1_by_hand"],
    "window.constraint_u_over": ["problems/test_window_constraints.py::test_next_only_range_is_the_next_control",
                                 "problems/test_window_constraints.py::test_window_range_covers_every_sample"],
    "window.constraint_u": [
        "problems/test_violation_and_constraint_u_by_hand.py::test_g1_on_the_filtered_or_the_raw_candidate",
        "families/dc_motor/test_plant_input_readings.py::test_window_problem_gets_the_filter_state_or_none"],
    "optimiser.ranking": ["optimisers/test_ranking_reading.py::test_rank_order"],
    "optimiser.tie_rule": ["optimisers/test_selection.py::test_nondominated_pair_is_a_fair_coin",
                           "optimisers/test_selection.py::test_tie_rule_parent_keeps_parent"],
    "optimiser.survival": ["optimisers/test_selection.py::test_j1_survival_ignores_j2"],
    "optimiser.bounds_handling": ["optimisers/test_de_operators.py::test_repair_stays_in_box",
                                  "optimisers/test_de_operators.py::test_reflect_mirrors_about_the_bound",
                                  "problems/test_window_constraints.py::test_problem_marks_bound_and_u_violations"],
    "optimiser.violation_measure": ["problems/test_violation_and_constraint_u_by_hand.py::test_violation_values"],
    "optimiser.current_to_rand_bin_base": ["optimisers/test_de_operators.py::test_printed_current_to_rand_bin_uses_best"],
    "optimiser.index_sampler": ["optimisers/test_de_operators.py::test_index_pairs_are_uniform",
                                "optimisers/test_de_operators.py::test_sequential_sampler_draws_k_bounded_integers_per_member"],
    "optimiser.dir_order": ["optimisers/test_de_operators.py::test_rand_2_dir_readings_of_f"],
    "memory.enabled": ["families/dc_motor/test_online_decision_set.py::test_decision_set"],
    "memory.reevaluate": [
        "families/dc_motor/test_online_memory_reevaluation.py::test_reevaluation_decides_which_stale_member_is_chosen",
        "families/dc_motor/test_closed_loop.py::test_full_runs_beat_the_untuned_controller_only_with_a_fresh_memory"],
    "memory.seed_fraction": ["families/dc_motor/test_online_seeding.py::test_half_of_NP_from_a_memory_of_20_chosen_by_lp"],
    "memory.seed_previous": ["families/dc_motor/test_seed_previous_reading.py::test_each_window_is_seeded_as_the_reading_says",
                             "families/dc_motor/test_online_seeding.py::test_without_memory_the_previous_choice_or_nothing_carries_over"],
    "memory.cap": ["families/dc_motor/test_online_memory_cap.py::test_cap_keeps_the_lp_best_members"],
    "memory.nds_count": ["families/dc_motor/test_online_memory_cap.py::test_nds_count_start_is_the_memory_carried_in"],
    "decision.rule": ["optimisers/test_decision.py::test_choose_ignores_infeasible_and_min_j1",
                      "optimisers/test_decision.py::test_choose_lp_prefers_weighted_compromise"],
    "decision.set": ["families/dc_motor/test_online_decision_set.py::test_decision_set"],
    "filter.kind": ["plants/test_parameter_filter.py::test_step_response"],
    "filter.init": ["families/dc_motor/test_filter_init_reading.py::test_first_applied_vector"],
}


# Exp 4's readings are params of its algorithms (reading note 16), each with its constructed test
PARAM_READINGS = {
    ("nsga2", "constraint_handling"): ["optimisers/test_nsga2.py::test_rules_tournament_follows_the_papers_feasibility_rules"],
    ("pso", "constraint_handling"): ["optimisers/test_pso.py::test_constrained_domination_keeps_a_non_dominated_personal_best"],
    ("pso", "form"): ["optimisers/test_pso.py::test_ring_and_best_leaders_by_hand"],
    ("pso", "topology"): ["optimisers/test_pso.py::test_ring_and_best_leaders_by_hand"],
    ("pso", "leader"): ["optimisers/test_pso.py::test_ring_and_best_leaders_by_hand",
                        "optimisers/test_pso.py::test_leader_is_least_crowded_or_least_violating"],
}


def test_every_string_param_of_nsga2_and_pso_is_listed():
    from motorde.optimisers import registry

    have = {(a, k) for a, o in registry.ONLINE_OPTIMISERS.items() for k, f in o.params_schema.items() if f.choices}
    assert have == set(PARAM_READINGS)


@pytest.mark.parametrize("param", sorted(PARAM_READINGS))
def test_listed_param_tests_exist(param):
    for node in PARAM_READINGS[param]:
        path, name = node.split("::")
        assert re.search(rf"^def {name}\(", (TESTS / path).read_text(), re.M), node


def reading_options(schema: dict) -> set[str]:
    out = set()
    for section, fields in schema.items():
        for key, field in fields.items():
            dotted = f"{section}.{key}"
            if (field.choices or field.kind is bool or dotted in NUMERIC_READINGS) and dotted not in NOT_READINGS:
                out.add(dotted)
    return out


def test_every_reading_option_is_listed():
    assert reading_options(dc_motor.SCHEMA) == set(CONSTRUCTED)


@pytest.mark.parametrize("option", sorted(CONSTRUCTED))
def test_listed_tests_exist(option):
    for node in CONSTRUCTED[option]:
        path, name = node.split("::")
        source = (TESTS / path).read_text()
        assert re.search(rf"^def {name}\(", source, re.M), node
