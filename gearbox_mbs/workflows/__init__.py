"""Workflows over many runs: the error study, parameter sweeps, the validation registry, the ROSS benchmark."""
