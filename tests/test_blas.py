"""gearbox_mbs.blas: the thread limit holds inside the context only."""

import threadpoolctl

from gearbox_mbs.blas import serial_blas


def test_serial_blas_limits_openblas_to_one_thread_inside_only():
    def openblas_threads():
        return {c.get_num_threads() for c in threadpoolctl.ThreadpoolController().lib_controllers
                if c.internal_api == "openblas"}

    before = openblas_threads()
    with serial_blas():
        assert openblas_threads() in ({1}, set())       # set(): no OpenBLAS loaded (another BLAS)
    assert openblas_threads() == before

