"""The generic on-line tuning family (``family: online``): the DC-motor paper's method for any plant
and controller a plugin registers (docs/plugins.md)."""
