"""Controllers: plain functions of the measured state and the controller's parameters."""
