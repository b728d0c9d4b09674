# The first fitted reading of the reading study (kept by hand; docs/readings.md, "paper_fit_v1").
# It is the follow-up point f05 of the study's first run, chosen by the lowest fit loss on Tables 2
# and 3. Its follow-up factors were ranked with every response, the hold-out ones included
# (Tables 4-5, the claims), so its "hold-out" is not one: seed_previous: none ranked 2nd on them and
# would rank 11th on the fit loss alone, and it is the level that decides claims C1 and C3. The
# study's protocol (configs/readings/study.yaml, `protocol`) replaced that ranking; paper_fit.yaml
# is the fit made under it. Run it by name: `motorde run configs/expN.yaml --reading paper_fit_v1`.
reading:
  name: paper_fit_v1
  family: dc_motor
  about: 'The first fitted reading (design point f05 of the first study, fit loss 0.5211 on Tables
    2 and 3), whose follow-up was chosen with hold-out responses included: a fitted reading whose
    hold-out leaked into its choice, kept for comparison. Not the default, and not the study''s fit
    under its protocol (paper_fit).'
filter:
  init: zero
window:
  constraint_u_over: window
  quadrature: trapezoid
memory:
  seed_previous: none
  nds_count: start
optimiser:
  ranking: j1
  current_to_rand_bin_base: best
plant:
  clip_u: true
