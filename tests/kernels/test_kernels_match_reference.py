"""The numba kernels of ``motorde.kernels`` against the numpy reference, kernel by kernel.

Bit-for-bit (``np.array_equal``) wherever the kernel performs the same floating-point operations
in the same order; J1/J2 use the relative tolerance J_RTOL because the reference sums over the
window's time steps with ``np.einsum``, whose internal (SIMD) accumulation order differs from the
kernel's sequential sum by a few ulps. Random draws: the kernel and the reference get
Generators with the same seed, so "same coin draws / same indices" means same stream.
Whole runs: a shortened horizon keeps the numpy engine affordable. Every data set comes from a
fixed seed, so a failure reproduces.
"""
from __future__ import annotations

import copy

import numpy as np
import pytest
from numba import njit

from motorde.controllers.inverse_dynamics import ACCELERATION_ESTIMATES
from motorde.core.problem import Population, violation
from motorde.core.schema import resolve
from motorde.families.dc_motor import loop as dm
from motorde.kernels import dc_kernels as K
from motorde.families.dc_motor.fast import fast_closed_loop
from motorde.optimisers import de_variants as dv
from motorde.optimisers.archive import update_archive
from motorde.optimisers.decision import choose, lp_distance, rank_positions
from motorde.optimisers.selection import SURVIVAL, TIE_RULES, child_survives
from motorde.plants.dc_motor import euler_step, nominal_parameters, true_parameters
from motorde.problems.dc_window import QUADRATURES, ControlContext, DCWindowProblem, WindowData

# every test builds its own data from a fixed seed
pytestmark = pytest.mark.spread

LOWER = np.array([0.0, 0.0, 0.0, 0.0, 0.0, -150.0])
UPPER = np.array([2.0, 1200.0, 5.0, 100.0, 10.0, 150.0])
U_MIN, U_MAX = 0.0, 36.0
CTR = {"name": "current-to-rand/1", "F": 0.5, "K": 0.4}
NW = 10  # samples per window (dw / dt with the defaults)
# J1 and J2 are sums of NW + 1 non-negative terms that both engines compute identically, summed
# in a different order: two orders of such a sum differ by at most 2 NW unit roundoffs relative
# (2 NW * 2**-53 = 2.2e-15), doubled in case einsum fuses multiply and add. Observed: 4.4e-16.
J_RTOL = 4 * NW * 2.0**-53


# --- window objectives, constraints, violation ------------------------------------------

def _window_case(seed: int, n: int = 10):
    r = np.random.default_rng(seed)
    dt = 0.005
    x_start = np.array([0.3, 30.0, 1.5]) + r.normal(0, 0.1, 3)
    u = 20.0 + r.normal(0, 3.0, n)
    x_meas = x_start + np.cumsum(r.normal(0, 0.2, (n, 3)), axis=0)
    window = WindowData(x_start, u, x_meas, dt)
    span = UPPER - LOWER
    P = LOWER - 0.2 * span + r.random((40, 6)) * 1.4 * span     # some rows outside the box
    P[3, 1] = 0.0        # pb2 = 0: u = +-inf, maximally infeasible
    P[5, 4] = 0.0        # pb5 = 0
    P[7, 0] = 1e200      # overflow in the model: J = inf / NaN
    # rows near the nominal motor, whose control at ctx_x is ~22 V: feasible candidates
    near = nominal_parameters() * (1.0 + 0.02 * r.uniform(-1, 1, (10, 6))) + [0, 0, 0, 0, 0, 1.0]
    P[10:20] = np.clip(near, LOWER, UPPER)
    ctx_x = np.array([0.3, 52.0, 0.1])
    p_ref = np.clip(nominal_parameters() * 1.01, LOWER, UPPER)   # filter state / true p
    return window, P, ctx_x, 51.9, p_ref, p_ref * 0.99


@pytest.mark.parametrize("acc", ACCELERATION_ESTIMATES)
@pytest.mark.parametrize("quadrature", ["rectangle", "trapezoid"])
@pytest.mark.parametrize("use_filter", [False, True])
@pytest.mark.parametrize("u_over", ["next", "window"])
def test_window_objectives_constraints_violation(acc, quadrature, use_filter, u_over):
    seed = 100 + 4 * ACCELERATION_ESTIMATES.index(acc) + 2 * QUADRATURES.index(quadrature) + int(use_filter)
    window, P, xc, x2_prev, p_true, p_prev = _window_case(seed)
    ctx = ControlContext(x=xc, x2_prev=x2_prev, p_true=p_true, p_prev=p_prev if use_filter else None,
                         alpha=0.5, kp=34524.0, kd=368.0, w_ref=52.35, p1p6_sign=-1.0, acceleration=acc,
                         dt=window.dt)
    m = window.u.size
    xw, x2pw, ptw = np.empty((0, 3)), np.empty(0), np.empty((0, 6))
    if u_over == "window":
        # states near xc so that the near-nominal rows stay (mostly) feasible over the window
        xw = xc + np.linspace(-0.02, 0.02, m)[:, None] * [1.0, 10.0, 1.0]
        x2pw = xw[:, 1] - 0.05
        ptw = p_true * (1.0 + 0.01 * np.linspace(0, 1, m))[:, None]
        ctx.x_window, ctx.x2_prev_window, ctx.p_true_window = xw, x2pw, ptw
    problem = DCWindowProblem(window, ctx, LOWER, UPPER, U_MIN, U_MAX, quadrature)
    ev = problem.evaluate(P)
    wq = np.full(window.u.size + 1, window.dt)
    if quadrature == "rectangle":
        wq[0] = 0.0
    else:
        wq[0] = wq[-1] = 0.5 * window.dt
    N = P.shape[0]
    for code, measure in enumerate(("count", "magnitude")):
        J, G, v, f = np.empty((N, 2)), np.empty((N, 14)), np.empty(N), np.empty(N, bool)
        K.evaluate_window(P, N, window.x_start, window.u, window.x_meas, wq, window.dt, xc, x2_prev, p_true,
                          p_prev, use_filter, 0.5, 34524.0, 368.0, 52.35, -1.0,
                          ACCELERATION_ESTIMATES.index(acc), LOWER, UPPER, U_MIN, U_MAX, code,
                          problem.constraint_scale, u_over == "window", xw, x2pw, ptw, J, G, v, f)
        ref_v = violation(ev.G, problem.constraint_groups, measure, problem.constraint_scale, ev.J)
        finite = np.isfinite(ev.J)
        assert np.array_equal(finite, np.isfinite(J))
        np.testing.assert_allclose(J[finite], ev.J[finite], rtol=J_RTOL, atol=0.0)
        assert np.array_equal(G, ev.G, equal_nan=True)
        assert np.array_equal(v, ref_v)
        assert np.array_equal(f, ref_v == 0.0)
        assert 0 < f.sum() < N and (v > 0).any()  # the case exercises both outcomes


# --- DE operators ---------------------------------------------------------------------------

def _population(seed: int, NP: int = 12, n_infeasible: int = 3) -> Population:
    r = np.random.default_rng(seed)
    X = LOWER + r.random((NP, 6)) * (UPPER - LOWER)
    J = r.random((NP, 2)) * [1e-3, 5.0]
    G = -r.random((NP, 14))
    bad = r.choice(NP, n_infeasible, replace=False)
    G[bad, 0] = 1.0
    v = violation(G, np.array([0, 1] + [2] * 6 + [3] * 6), "count")
    v[bad[:1]] = 2.0
    return Population(X, J, G, v, v == 0.0)


def _pareto_of(pop: Population):
    """The constrained ranks and crowding of pop by the kernel (rand/2/dir's pareto_crowding)."""
    NP = len(pop)
    prank, pcrowd = np.zeros(NP, np.int64), np.zeros(NP)
    rk = tuple(np.zeros(NP + 1, np.int64) for _ in range(4))
    cw = (np.empty((NP, 2)), np.zeros(NP + 1, np.int64), np.zeros(NP + 1, np.int64), np.zeros(NP + 2, np.int64))
    K.constrained_rank_into(pop.J, pop.violation, pop.feasible, NP, prank, rk)
    K.crowding_into(pop.J, prank, NP, pcrowd, cw)
    return prank, pcrowd


@pytest.mark.parametrize("name", list(dv.VARIANTS) + ["current-to-rand/1/bin:best"]
                         + [f"rand/2/dir;{m}" for m in dv.DIR_ORDERS if m != dv.DIR_ORDERS.ranking])
def test_operators_bit_for_bit(name):
    from motorde.optimisers.mde import dir_precedence
    from motorde.optimisers.nsga2 import rank_and_crowding

    name, _, dmode = name.partition(";")
    vname, _, base = name.partition(":")
    var = dv.get_variant(vname, base or "r3")
    pop = _population(1)
    NP = len(pop)
    r = np.random.default_rng(2)
    R = dv.distinct_indices(NP, var.n_indices, r)
    order = rank_positions(pop, "lp", np.array([0.8, 0.2]), 2.0)
    best = int(np.argmin(order))
    mask = r.random((NP, 6)) < 0.5
    dmode = dmode or dv.DIR_ORDERS.ranking
    V_ref = var.mutate(pop.X, R, pop.X[best], dir_precedence(pop, dmode, order), 0.7, 0.4)
    U_ref = np.where(mask, V_ref, pop.X) if var.crossover != "none" else V_ref

    sec = np.zeros(NP)
    kb = K.rank_secondary(pop.J, pop.violation, pop.feasible, NP, K.RANK_LP, 0.8, 0.2, 2.0, sec)
    assert kb == best
    R4 = np.zeros((NP, 4), np.int64)
    R4[:, :var.n_indices] = R
    V = np.empty((NP, 6))
    prank, pcrowd = _pareto_of(pop)
    ref_rank, ref_crowd = rank_and_crowding(pop)
    assert np.array_equal(prank, ref_rank) and np.array_equal(pcrowd, ref_crowd)
    K.mutate(getattr(K, "MUT_" + var.mutation.upper()), pop.X, R4, kb, pop.feasible, sec, 0.7, 0.4, V,
             dv.DIR_ORDERS.index(dmode), pop.violation, pop.J, prank, pcrowd)
    assert np.array_equal(V, V_ref)
    if var.crossover != "none":
        U = np.empty((NP, 6))
        K.crossover(mask, V, pop.X, U)
        assert np.array_equal(U, U_ref)


@pytest.mark.parametrize("sampler", dv.INDEX_SAMPLERS)
@pytest.mark.parametrize("name", list(dv.VARIANTS))
def test_trial_vectors_same_stream(name, sampler):
    var = dv.get_variant(name)
    pop = _population(14)
    NP = len(pop)
    order = rank_positions(pop, "lp", np.array([0.8, 0.2]), 2.0)
    g1, g2 = np.random.default_rng(15), np.random.default_rng(15)
    ref = dv.trial_vectors(var, pop.X, order, 0.7, 0.4, 0.8, g2, sampler)
    sec = np.zeros(NP)
    best = K.rank_secondary(pop.J, pop.violation, pop.feasible, NP, K.RANK_LP, 0.8, 0.2, 2.0, sec)
    R, V, M, U = np.zeros((NP, 4), np.int64), np.empty((NP, 6)), np.empty((NP, 6), bool), np.empty((NP, 6))
    prank, pcrowd = _pareto_of(pop)
    K.trial_vectors(g1, getattr(K, "MUT_" + var.mutation.upper()), getattr(K, "CROSS_" + var.crossover.upper()),
                    var.n_indices, dv.INDEX_SAMPLERS.index(sampler), pop.X, best, pop.feasible, sec, 0.7, 0.4, 0.8,
                    R, V, M, U, K.DIR_RANKING, pop.violation, pop.J, prank, pcrowd)
    assert np.array_equal(U, ref)
    assert g1.random() == g2.random()


def test_plant_step_bit_for_bit():
    r = np.random.default_rng(16)
    x = np.empty((2, 3))
    for k in range(20):
        x[0] = r.normal(0.0, 30.0, 3)
        u, p = r.uniform(0.0, 36.0), true_parameters(r.uniform(0.0, 3.0))
        K.plant_step(x, 0, u, p, 0.005)
        assert np.array_equal(x[1], euler_step(x[0], u, p, 0.005))


@pytest.mark.parametrize("mode", ["lp", "j1"])
def test_rank_order_matches_constrained_order(mode):
    pop = _population(3, NP=15, n_infeasible=5)
    pos = rank_positions(pop, mode, np.array([0.8, 0.2]), 2.0)
    sec = np.zeros(len(pop))
    best = K.rank_secondary(pop.J, pop.violation, pop.feasible, len(pop), ("lp", "j1").index(mode), 0.8, 0.2,
                            2.0, sec)
    assert best == int(np.argmin(pos))
    for a in range(len(pop)):
        for b in range(len(pop)):
            assert K.rank_before(a, b, pop.feasible, sec) == (pos[a] < pos[b])


@pytest.mark.parametrize("NP,k", [(5, 4), (25, 3), (25, 2), (50, 4)])
def test_distinct_indices_same_stream(NP, k):
    R = np.zeros((NP, 4), np.int64)
    g1, g2 = np.random.default_rng(11), np.random.default_rng(11)
    K.distinct_indices(g1, NP, k, R)
    assert np.array_equal(R[:, :k], dv.distinct_indices_argsort(NP, k, g2))
    assert g1.random() == g2.random()  # the same number of draws was consumed


@njit(cache=False)
def _draw_distinct(g, n_pop, k, R, sampler):
    K.draw_distinct(g, n_pop, k, R, sampler)


@pytest.mark.parametrize("k", [2, 3, 4])
def test_sequential_sampler_same_stream_for_every_population_size(k):
    # the kernel's sampler on the Generator and on the inline PCG64 state, against the reference,
    # NP = k + 1 (the last column forced: integers(1) draws nothing) to 200, over consecutive
    # generations, from a state with a buffered 32-bit half (integers draws 32 bits at a time)
    for NP in range(k + 1, 201):
        g_ref, g_gen, g_st = (np.random.default_rng(NP * 7 + k) for _ in range(3))
        for g in (g_ref, g_gen, g_st):
            g.integers(5)  # leaves a buffered half
        st = K.pcg_state(g_st)
        R_gen, R_st = np.full((NP, 4), -1, np.int64), np.full((NP, 4), -1, np.int64)
        for _ in range(3):
            ref = dv.distinct_indices_sequential(NP, k, g_ref)
            _draw_distinct(g_gen, NP, k, R_gen, K.SAMPLER_SEQUENTIAL)
            _draw_distinct(st, NP, k, R_st, K.SAMPLER_SEQUENTIAL)
            assert np.array_equal(R_gen[:, :k], ref), NP
            assert np.array_equal(R_st[:, :k], ref), NP
        K.set_pcg_state(g_st, st)
        assert g_st.bit_generator.state == g_ref.bit_generator.state == g_gen.bit_generator.state, NP


@pytest.mark.parametrize("kind", ["bin", "exp"])
@pytest.mark.parametrize("CR", [0.0, 0.5, 0.8, 1.0])
def test_crossover_masks_same_stream(kind, CR):
    g1, g2 = np.random.default_rng(5), np.random.default_rng(5)
    M = np.empty((25, 6), bool)
    if kind == "bin":
        K.binomial_mask(g1, 25, 6, CR, M)
        ref = dv.binomial_mask(25, 6, CR, g2)
    else:
        K.exponential_mask(g1, 25, 6, CR, M)
        ref = dv.exponential_mask(25, 6, CR, g2)
    assert np.array_equal(M, ref)
    assert g1.random() == g2.random()


@pytest.mark.parametrize("mode", dv.BOUNDS_HANDLING)
def test_repair_same_stream(mode):
    r = np.random.default_rng(4)
    span = UPPER - LOWER
    U = LOWER - 0.5 * span + r.random((25, 6)) * 2.0 * span
    U[0, 0] = np.nan
    g1, g2 = np.random.default_rng(6), np.random.default_rng(6)
    out = U.copy()
    K.repair(out, LOWER, UPPER, dv.BOUNDS_HANDLING.index(mode), g1)
    assert np.array_equal(out, dv.repair(U, LOWER, UPPER, mode, g2), equal_nan=True)
    assert g1.random() == g2.random()


@pytest.mark.parametrize("tie_rule", TIE_RULES)
@pytest.mark.parametrize("survival", SURVIVAL)
def test_selection_same_coins(tie_rule, survival):
    parent, child = _population(7, NP=30, n_infeasible=10), _population(8, NP=30, n_infeasible=10)
    child.J[:5] = parent.J[:5] * 0.5       # child dominates
    child.J[5:8] = parent.J[5:8]           # equal J: a tie
    both_bad = np.flatnonzero(~parent.feasible & ~child.feasible)
    child.violation[both_bad[:1]] = parent.violation[both_bad[:1]]   # equal violation: the child
    g1, g2 = np.random.default_rng(9), np.random.default_rng(9)
    take = np.empty(30, bool)
    K.child_survives(g1, parent.J, parent.violation, parent.feasible, child.J, child.violation, child.feasible,
                     TIE_RULES.index(tie_rule), SURVIVAL.index(survival), take)
    ref = child_survives(parent, child, g2, tie_rule, survival)
    assert np.array_equal(take, ref)
    assert 0 < take.sum() < 30


# --- archive, L_p, decision -------------------------------------------------------------------

def test_archive_update_same_members_in_order():
    r = np.random.default_rng(12)
    archive = Population.empty(6, 2, 14)
    aX, aJ, na = np.empty((4, 6)), np.empty((4, 2)), 0
    for step in range(30):
        pop = _population(100 + step, NP=20, n_infeasible=4)
        # non-trivial fronts: J on a noisy trade-off curve; duplicates of archive members and
        # within the population, as survivors produce in the real loop
        a = r.random(20)
        pop.J[:] = np.stack([a, 1.0 - a + 0.3 * r.random(20)], axis=1)
        if len(archive):
            m = min(len(archive), 5)
            pop.X[:m] = archive.X[:m]
            pop.J[:m] = archive.J[:m]
            pop.feasible[:m] = True
        pop.X[-1], pop.J[-1], pop.feasible[-1] = pop.X[-2], pop.J[-2], pop.feasible[-2]
        archive = update_archive(archive, pop)
        aX, aJ, na = K.archive_update(aX, aJ, na, pop.X, pop.J, pop.feasible, len(pop))
        assert na == len(archive)
        assert np.array_equal(aX[:na], archive.X) and np.array_equal(aJ[:na], archive.J)
    assert na > 4  # the capacity grew


@pytest.mark.parametrize("eta", [1.0, 2.0, 3.0])
def test_lp_distance_bit_for_bit(eta):
    J = np.random.default_rng(13).random((17, 2)) * [1e-4, 3.0]
    J[4, 1] = 0.0
    ref = lp_distance(J, np.array([0.8, 0.2]), eta)
    out = np.empty(17)
    idx = np.arange(17)
    K.lp_distance(J, idx, 17, 0.8, 0.2, eta, J[:, 0].max(), J[:, 1].max(), out)
    _assert_lp_equal(out, ref, eta)
    # a zero-range objective contributes 0
    J0 = J.copy()
    J0[:, 1] = 0.0
    K.lp_distance(J0, idx, 17, 0.8, 0.2, eta, J0[:, 0].max(), 0.0, out)
    _assert_lp_equal(out, lp_distance(J0, np.array([0.8, 0.2]), eta), eta)


def _assert_lp_equal(out, ref, eta):
    if eta in (1.0, 2.0):
        # numpy computes ``** 2.0`` / ``** 0.5`` as square / sqrt; the kernel does the same
        assert np.array_equal(out, ref)
    else:
        # other exponents go through pow: numpy may use its SIMD (SVML) pow, the kernel libm's,
        # which differ in the last bit
        np.testing.assert_allclose(out, ref, rtol=4e-16 * 4, atol=0.0)


@pytest.mark.parametrize("rule", ["lp", "min_j1"])
@pytest.mark.parametrize("n_infeasible", [0, 6, 12])
def test_choose_same_index(rule, n_infeasible):
    for seed in range(10):
        pop = _population(200 + seed, NP=12, n_infeasible=n_infeasible)
        if n_infeasible == 12:
            pop.violation[:] = np.random.default_rng(seed).integers(1, 3, 12).astype(float)
        ref = choose(pop, rule, np.array([0.8, 0.2]), 2.0)
        got = K.choose(pop.J, pop.violation, pop.feasible, 12, ("lp", "min_j1").index(rule), 0.8, 0.2, 2.0)
        assert got == ref


# --- whole runs --------------------------------------------------------------------------------

def _cfg(**sections) -> dict:
    return resolve(dm.SCHEMA, sections)


def _run(cfg, seed, engine="numba", variant=CTR):
    c = copy.deepcopy(cfg)
    c["optimiser"]["engine"] = engine
    return dm.closed_loop(c, "mde", variant, seed, 2017)


def test_same_result_structure_and_determinism():
    cfg = _cfg(plant={"t_final": 0.3})
    a, b = _run(cfg, 1), _run(cfg, 1)
    ref = _run(cfg, 1, "numpy")
    assert a.row.keys() == ref.row.keys()
    assert a.arrays.keys() == ref.arrays.keys()
    for key in ref.arrays:
        assert a.arrays[key].shape == ref.arrays[key].shape, key
        assert a.arrays[key].dtype == ref.arrays[key].dtype or key.startswith("window_"), key
        assert np.array_equal(a.arrays[key], b.arrays[key], equal_nan=True), key
    assert {k: v for k, v in a.row.items() if k != "wall_seconds"} == \
        {k: v for k, v in b.row.items() if k != "wall_seconds"}
    assert a.row["n_evaluations"] == ref.row["n_evaluations"]


@pytest.mark.parametrize("seed", [0, 1])
def test_full_default_run_is_stable(seed):
    # Full t_f = 3 s runs with the current defaults (violation_measure "magnitude"). With the
    # earlier default "count", about half of the seeds diverged (|e| > 1000 rad/s after a few
    # infeasible choices) in BOTH engines, at the same step: a property of that reading, not of
    # the kernels, so a failure here should be checked against the numpy engine first.
    res = _run(_cfg(), seed)
    assert not res.row["diverged"]
    assert np.isfinite(res.arrays["x"]).all() and np.isfinite(res.arrays["u"]).all()
    # the bar is the untuned controller (Table 1's nominal p, test_nominal_baseline): ~0.87 rad/s
    nominal = dm.closed_loop(_cfg(), "nominal", None, 0, 2017).row["mean_abs_error"]
    assert res.row["mean_abs_error"] < nominal
    # g1/g2 hold u in its bounds but for a step or two in some runs (Exp 1 at 30 seeds: 44 of 270
    # runs, 52 of their ~780,000 steps, claim C6); a broken constraint path exceeds them at many
    assert res.row["u_violations"] <= 3


def _result_columns(row: dict) -> dict:
    return {k: v for k, v in row.items() if k != "wall_seconds"}


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_short_horizon_rows_identical_to_numpy_engine(seed):
    # The engines draw the same random numbers and do the same arithmetic on the states, the
    # controls and the filter; only J1/J2 are summed in another order (J_RTOL). A J reaches the
    # trajectory only through comparisons, so the rows are identical unless two candidates tie
    # to within a few ulps, which these fixed seeds do not hit. A failure here: check the
    # windows' J1 for such a near-tie before suspecting the kernel.
    cfg = _cfg(plant={"t_final": 0.6})
    fast, ref = _run(cfg, seed), _run(cfg, seed, "numpy")
    assert np.isfinite(fast.row["mean_abs_error"])
    assert _result_columns(fast.row) == _result_columns(ref.row)


# Every option of SCHEMA on a tiny run (NP 8, G_max 6, 12 windows): the random streams are the
# same, so the engines agree bit for bit except J1/J2's summation order (J_RTOL), unless a
# comparison flips, which these fixed seeds do not hit. A wiring mistake in any option shows up
# as a difference.
OPTION_CASES = [
    {},
    {"controller": {"timing": "delayed"}},
    {"controller": {"acceleration": "difference"}},
    {"controller": {"acceleration": "plant", "p1p6_sign": "printed"}},
    {"plant": {"clip_u": True, "noise_std": [0.001, 0.05, 0.01]}},
    {"window": {"quadrature": "trapezoid", "constraint_u": "raw"}},
    {"optimiser": {"bounds_handling": "clip", "violation_measure": "magnitude"}},
    {"optimiser": {"bounds_handling": "reflect", "ranking": "j1"}},
    {"optimiser": {"bounds_handling": "resample", "tie_rule": "parent"}},
    {"optimiser": {"tie_rule": "child", "survival": "j1"}},
    {"memory": {"enabled": False}, "decision": {"rule": "min_j1"}},
    {"memory": {"enabled": False, "seed_previous": "raw"}},
    {"memory": {"enabled": False, "seed_previous": "none"}, "decision": {"rule": "min_j1"}},
    {"memory": {"seed_previous": "none", "cap": 3, "nds_count": "start"}},
    {"memory": {"cap": 1}, "decision": {"set": "population"}},
    {"memory": {"reevaluate": False, "seed_fraction": 0.2}},
    {"memory": {"seed_fraction": 0.0}, "decision": {"set": "population", "eta": 3.0}},
    {"filter": {"kind": "two_tap", "init": "zero"}},
    {"filter": {"kind": "none"}},
    {"filter": {"init": "zero", "alpha": 0.7}},
    {"window": {"constraint_u_over": "window"}},
    {"window": {"constraint_u_over": "window"}, "controller": {"timing": "delayed", "acceleration": "difference"}},
    {"optimiser": {"violation_measure": "count"}},
    {"optimiser": {"index_sampler": "argsort"}},
    {"optimiser": {"index_sampler": "argsort", "NP": 5}},
]
VARIANT_CASES = [{"name": n, "F": 0.6, "K": 0.3} for n in dv.VARIANTS]
# every variant under both index samplers (the default, sequential, and argsort)
N_CASES = len(OPTION_CASES) + 2 * len(VARIANT_CASES) + 1


@pytest.mark.parametrize("case", range(N_CASES))
def test_tiny_runs_agree_for_every_option(case):
    base = {"plant": {"t_final": 0.11}, "optimiser": {"NP": 8, "G_max": 6}}
    variant = CTR
    nv = len(VARIANT_CASES)
    if case < len(OPTION_CASES):
        extra = OPTION_CASES[case]
    elif case < len(OPTION_CASES) + 2 * nv:
        j = case - len(OPTION_CASES)
        extra, variant = ({} if j < nv else {"optimiser": {"index_sampler": "argsort"}}), VARIANT_CASES[j % nv]
    else:
        extra, variant = {"optimiser": {"current_to_rand_bin_base": "best"}}, \
            {"name": "current-to-rand/1/bin", "F": 0.5, "K": 0.4}
    given = copy.deepcopy(base)
    for sec, vals in extra.items():
        given.setdefault(sec, {}).update(vals)
    cfg = _cfg(**given)
    # the kernel is called directly: dc_motor.closed_loop may route some options to numpy
    fast = fast_closed_loop(cfg, "mde", variant, 3, 2017)
    ref = _run(cfg, 3, "numpy", variant=variant)
    for key in ("x", "y", "u", "p_raw", "p_applied", "window_n_front", "window_n_feasible",
                "window_chosen_feasible", "front_X"):
        assert np.array_equal(fast.arrays[key], ref.arrays[key], equal_nan=True), key
    for key in ("window_J1", "window_J2", "front_J"):
        np.testing.assert_allclose(fast.arrays[key], ref.arrays[key], rtol=J_RTOL, atol=0.0, err_msg=key)
    assert _result_columns(fast.row) == _result_columns(ref.row)


@pytest.mark.parametrize("dir_order", [m for m in dv.DIR_ORDERS if m != dv.DIR_ORDERS.ranking])
def test_tiny_rand2dir_runs_agree_for_every_dir_order(dir_order):
    """rand/2/dir's readings of "f(w1) < f(w2)" (optimiser.dir_order): kernel and reference give
    the same run."""
    variant = {"name": "rand/2/dir", "F": 0.6, "K": 0.0}
    cfg = _cfg(plant={"t_final": 0.11}, optimiser={"NP": 8, "G_max": 6, "dir_order": dir_order})
    fast = fast_closed_loop(cfg, "mde", variant, 3, 2017)
    ref = _run(cfg, 3, "numpy", variant=variant)
    for key in ("x", "y", "u", "p_raw", "p_applied", "window_n_front", "front_X"):
        assert np.array_equal(fast.arrays[key], ref.arrays[key], equal_nan=True), key
    assert _result_columns(fast.row) == _result_columns(ref.row)
