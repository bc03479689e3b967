"""Thread count of NumPy's dense algebra (OpenBLAS) around hot loops of small or skinny products."""

from __future__ import annotations

from threadpoolctl import ThreadpoolController


def serial_blas():
    """Context: OpenBLAS on one thread inside, as before outside (other BLAS libraries and PARDISO's MKL threads
    are not limited).

    Measured on a 2-core machine: the housing reduction's tall, skinny products (183k × 54 on the full housing)
    are up to 20× slower on two OpenBLAS threads under load (full tet10 reduction 50 → 32 s with one, its FFRF
    phase 10 → 0.7 s); the harmonic speed sweep's many small solves and products 12.2 → 7.9 s idle.
    """
    return ThreadpoolController().select(internal_api="openblas").limit(limits=1)
