"""Published design data that problems and experiments read, stored beside this module.

``cvt_tables.yaml`` holds the CVT paper's Tables I-IV (designs and objectives as printed); it is
read by :func:`motorde.families.cvt.family.published` (warm starts, Table II starts,
calibration) and by the CVT report. It lives below ``experiments/`` so that experiments never
read data owned by ``analysis/``.
"""
