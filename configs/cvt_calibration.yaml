experiment: cvt_calibration
description: "Fit the CVT constants the paper omits on Table IV rows 1,3,...,27; validate on 2,4,...,28 and Table I. Copy the result into the model: section of configs/cvt_*.yaml."
out: results
calibration:
  dt: 0.002
  # order: rho (kg/m^3), r_c (m), r_s (m), mu (-), log10 J_eq (kg m^2)
  x0_guess: [3000.0, 0.22, 0.02, 0.05, -5.0]
  lower: [1000.0, null, 0.005, 0.0, -8.0]   # r_c null: g8 limit of all Table IV designs + 0.5 mm
  upper: [8900.0, 0.5, 0.05, 0.3, -3.0]     # plastics..bronze; mu <= 0.3 (dry steel)
  phi2_half: [true, false]
  fit_rows: odd
