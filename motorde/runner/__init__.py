"""The run machinery: configs and their composition, limits, batches, parallel backends, the results store, doctor."""
