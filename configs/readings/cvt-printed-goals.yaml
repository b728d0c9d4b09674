# Eq. (25) as printed: the goal constraints on the raw Phi_i - w_i lambda - Phi_i^d with the
# printed Phi^d = [1, 1] (Sec. 3 calls these goals for the W-normalised objectives; read
# literally they are 1 on Phi1 ~ 0.6 and Phi2 ~ 800). Measured in docs/reproduction-cvt.md.
reading:
  name: cvt-printed-goals
  family: cvt
  about: "Eq. (25) on the raw Phi with Phi^d = [1, 1] as printed."
goal_attainment:
  objective_space: printed
