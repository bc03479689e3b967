"""Per-run metrics (post/metrics.py) on synthetic results files whose lines are known exactly (independent
references: the amplitudes written by tests/helpers.synthetic_results)."""

import numpy as np
import pytest

from gearbox_mbs.errors import ParameterError
from gearbox_mbs.post.metrics import run_metrics
from gearbox_mbs.post.results import Results
from helpers import synthetic_results


def test_run_metrics_of_contract_channels(tmp_path):
    synthetic_results(tmp_path / "r.npz", 250.0, 3000.0, 2000.0, (3.0, 4.0, 12.0), 4e-6, 5e4)
    m = run_metrics(Results.load(tmp_path / "r.npz"))
    # a window of 199.6 mesh periods with a 2×GMF line beside the GMF one: fitted together, each within 0.1 %
    assert m["mesh_force_amp_L_n"] == pytest.approx(3000.0, rel=1e-3)
    assert m["mesh_force_amp_R_n"] == pytest.approx(2000.0, rel=1e-3)
    assert m["housing_acc_amp_ms2"] == pytest.approx(13.0, rel=1e-3)  # |(3, 4, 12)|, the louder sensor
    assert m["dte_pp_m"] == pytest.approx(4e-6, rel=1e-4)  # sampled cosine: p-p within 1e-4 of 2·amplitude
    assert m["bearing_force_max_n"] == pytest.approx(5e4, rel=1e-12)  # |(0.6, 0.8, 0)| · 5e4
    with pytest.raises(ParameterError, match="mesh_frequency_hz"):
        run_metrics(Results(time=np.arange(10.0), channels={}))


def test_a_short_last_step_and_an_early_glitch_leave_the_lines_unchanged(tmp_path):
    # a solver that ends with a short step to t_end (after an adaptive step) and skipped one output sample
    # early on: the metrics are read on the longest uniform stretch of the window, the same lines
    synthetic_results(tmp_path / "r.npz", 250.0, 3000.0, 2000.0, (3.0, 4.0, 12.0), 4e-6, 5e4)
    res = Results.load(tmp_path / "r.npz")
    keep = np.ones(res.time.size, bool)
    keep[40] = False                                               # one sample missing at t ≈ 4.9 ms
    t = np.r_[res.time[keep], res.time[-1] + 0.3 * (res.time[1] - res.time[0])]
    ch = {k: np.r_[v[keep], v[-1]] for k, v in res.channels.items()}
    m = run_metrics(Results(time=t, channels=ch, metadata=res.metadata))
    assert m["mesh_force_amp_L_n"] == pytest.approx(3000.0, rel=1e-3)
    assert m["housing_acc_amp_ms2"] == pytest.approx(13.0, rel=1e-3)
