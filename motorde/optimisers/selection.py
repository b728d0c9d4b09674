"""Parent-versus-child selection of Algorithm 2: Pareto dominance plus feasibility rules."""
from __future__ import annotations

import numpy as np

from motorde.core.choices import choices
from motorde.core.problem import Population
from motorde.optimisers.pareto import dominates

TIE_RULES = ("coin", "parent", "child")
SURVIVAL = ("pareto", "j1")
# How NSGA-II and PSO compare two candidates under the constraints (Exp 4, reading note 16):
# constrained_domination, Deb et al. 2002 Sec. V (feasible first, smaller violation, Pareto
# dominance; two mutually non-dominated candidates are equal); feasibility_rules, the paper's
# Sec. III.B.2 / Algorithm 2 (the same, and a fair coin between two mutually non-dominated ones).
# Positions are the kernel's codes (kernels.dc_kernels.CH_*).
CONSTRAINT_HANDLING = choices("ConstraintHandling", "constrained_domination feasibility_rules")


def feasibility_rules_wins(J: np.ndarray, violation: np.ndarray, feasible: np.ndarray, a: np.ndarray,
                           b: np.ndarray, coin: np.ndarray) -> np.ndarray:
    """(n,) bool: member a[k] wins against b[k] by Sec. III.B.2's rules: feasible beats infeasible;
    two infeasible, the smaller violation; two feasible, the dominating one; otherwise (mutually
    non-dominated, or equal violations) ``coin[k]``."""
    fa, fb = feasible[a], feasible[b]
    va, vb = violation[a], violation[b]
    a_dom, b_dom = dominates(J[a], J[b]), dominates(J[b], J[a])
    both_feasible = a_dom | (~b_dom & coin)
    both_infeasible = (va < vb) | ((va == vb) & coin)
    return np.where(fa & fb, both_feasible, np.where(fa | fb, fa, both_infeasible))


def child_survives(parent: Population, child: Population, rng: np.random.Generator,
                   tie_rule: str = "coin", survival: str = "pareto") -> np.ndarray:
    """(NP,) bool, True where the child replaces its parent.

    * both feasible: the dominating one; if neither dominates, ``tie_rule`` decides
      (``coin``: 50 % each, Algorithm 2 lines 6-9; ``parent``: keep the parent, as the CVT
      paper's Fig. 3). With ``survival="j1"`` (the Table 4 caption's reading of Exp 3)
      dominance is replaced by the comparison of J1 alone, ties to the child.
    * exactly one feasible: that one.
    * both infeasible: the parent only if its violation is strictly smaller (line 14).

    The coin is always drawn for every pair so the random stream does not depend on the
    outcome of the comparisons.
    """
    coin = rng.random(len(parent)) <= 0.5
    pf, cf = parent.feasible, child.feasible
    if survival == "pareto":
        c_dom = dominates(child.J, parent.J)
        p_dom = dominates(parent.J, child.J)
        tie = ~c_dom & ~p_dom
        if tie_rule == "coin":
            tie_take = coin
        elif tie_rule == "parent":
            tie_take = np.zeros(len(parent), dtype=bool)
        elif tie_rule == "child":
            tie_take = np.ones(len(parent), dtype=bool)
        else:
            raise ValueError(f"tie rule {tie_rule!r}: allowed {TIE_RULES}")
        feasible_take = c_dom | (tie & tie_take)
    elif survival == "j1":
        feasible_take = child.J[:, 0] <= parent.J[:, 0]
    else:
        raise ValueError(f"survival {survival!r}: allowed {SURVIVAL}")
    infeasible_take = ~(parent.violation < child.violation)
    return np.where(pf & cf, feasible_take, np.where(pf | cf, cf, infeasible_take))


def merge(parent: Population, child: Population, take: np.ndarray) -> Population:
    """The next generation: child where ``take``, parent elsewhere."""
    t1 = take[:, None]
    return Population(np.where(t1, child.X, parent.X), np.where(t1, child.J, parent.J),
                      np.where(t1, child.G, parent.G), np.where(take, child.violation, parent.violation),
                      np.where(take, child.feasible, parent.feasible))
