"""The sliced mesh contact law: forces, Jacobian and its numba kernel."""
