"""Every string option of the DC-motor schema reaches the numba kernel with the code it compares with.

An option list is defined once (``dc_motor_fast.KERNEL_CODED`` names where); the kernel keeps
plain int constants because it imports nothing of motorde. These tests tie the two together:
each constant equals its value's position in the list, each value has a constant, the encoder
writes that code into the option's slot and nowhere else, and every string option of the
schema is either kernel-coded or listed as encoded in Python.
"""
from __future__ import annotations

import copy

import pytest

from motorde.families.dc_motor import loop as dm
from motorde.families.dc_motor.fast import (ENCODED_IN_PYTHON, KERNEL_CODED, MOO_CODED, VARIANT_CODED,
                                                encode_moo_options, encode_options)
from motorde.core.schema import Field, resolve
from motorde.kernels import dc_kernels as K
from motorde.optimisers import de_variants as dv

CTR = {"name": "current-to-rand/1", "F": 0.5, "K": 0.4}
CODED = {**KERNEL_CODED, **{("variant", attr): entry for attr, entry in VARIANT_CODED.items()},
         **{("params", name): entry for name, entry in MOO_CODED.items()}}


def uncoded_string_options(schema: dict) -> list[tuple[str, str]]:
    """(section, key) of the schema's string options that neither table accounts for."""
    return [(section, key) for section, fields in schema.items() for key, field in fields.items()
            if field.choices and (section, key) not in KERNEL_CODED and (section, key) not in ENCODED_IN_PYTHON]


def test_every_string_option_is_accounted_for():
    assert uncoded_string_options(dm.SCHEMA) == []
    for section, key in {**KERNEL_CODED, **ENCODED_IN_PYTHON}:  # no stale entries either
        assert dm.SCHEMA[section][key].choices, (section, key)


def test_a_new_option_without_a_kernel_code_is_caught():
    schema = copy.deepcopy(dict(dm.SCHEMA))
    schema["filter"] = {**schema["filter"], "made_up": Field(str, "a", "", choices=("a", "b"))}
    assert uncoded_string_options(schema) == [("filter", "made_up")]


@pytest.mark.parametrize("path", list(KERNEL_CODED), ids=".".join)
def test_schema_choices_are_the_coded_list(path):
    section, key = path
    assert tuple(dm.SCHEMA[section][key].choices) == tuple(KERNEL_CODED[path][0])


@pytest.mark.parametrize("path", list(CODED), ids=".".join)
def test_kernel_constants_are_the_positions(path):
    values, _, prefix = CODED[path]
    constants = {name: getattr(K, name) for name in dir(K) if name.startswith(prefix)}
    # one constant per value (a value without one, or a stale constant, fails) ...
    assert sorted(constants) == sorted(prefix + v.upper() for v in values)
    # ... equal to the value's position
    for position, value in enumerate(values):
        assert constants[prefix + value.upper()] == position, value


def _slots_that_differ(a, b) -> set[int]:
    return {int(i) for i in (a != b).nonzero()[0]}


@pytest.mark.parametrize("path", list(KERNEL_CODED), ids=".".join)
def test_encoder_writes_each_choice_into_its_slot(path):
    values, slot, prefix = KERNEL_CODED[path]
    section, key = path
    base = resolve(dm.SCHEMA, {})
    iopt0, fopt0 = encode_options(base, CTR)
    for value in values:
        cfg = copy.deepcopy(base)
        cfg[section][key] = value
        iopt, fopt = encode_options(cfg, CTR)
        assert iopt[slot] == getattr(K, prefix + value.upper())
        assert _slots_that_differ(iopt, iopt0) <= {slot}
        assert (fopt == fopt0).all()


@pytest.mark.parametrize("name", list(dv.VARIANTS) + ["current-to-rand/1/bin:best"])
def test_encoder_writes_the_variant_codes(name):
    vname, _, base = name.partition(":")
    cfg = resolve(dm.SCHEMA, {"optimiser": {"current_to_rand_bin_base": base or "r3"}})
    var = dv.get_variant(vname, base or "r3")
    iopt, _ = encode_options(cfg, {"name": vname, "F": 0.5, "K": 0.4})
    assert iopt[K.I_MUT] == getattr(K, "MUT_" + var.mutation.upper())
    assert iopt[K.I_CROSS] == getattr(K, "CROSS_" + var.crossover.upper())
    assert iopt[K.I_NIDX] == var.n_indices


@pytest.mark.parametrize("name", list(MOO_CODED))
def test_every_moo_param_value_reaches_its_slot(name):
    """Each value of an NSGA-II / PSO string param is written as its position into its mopt slot."""
    from motorde.runner.config import resolve_config
    import yaml

    raw = yaml.safe_load(open("configs/exp4.yaml"))
    values, slot, _ = MOO_CODED[name]
    for alg in ("nsga2", "pso"):
        entry = next(a for a in raw["algorithms"] if a["name"] == alg)
        from motorde.optimisers import registry
        if name not in registry.ONLINE_OPTIMISERS[alg].params_schema:
            continue
        for pos, value in enumerate(values):
            cfg = resolve_config({**raw, "algorithms": [{**entry, "params": {**entry["params"], name: value}}]})
            mopt = encode_moo_options(cfg, alg, cfg["algorithms"][0]["params"])
            assert mopt[slot] == pos, (alg, value)
