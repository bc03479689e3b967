"""Period detection, Lyapunov test, cell mapping (fractions, resume), random draws."""

import math

import numpy as np
import pytest

from gearbox_mbs.reduced.cell_mapping import MapSpec, compute_map
from gearbox_mbs.reduced.dynamics_classify import (CLASS_CODES, classify_samples, detect_period_1d,
                                                   largest_lyapunov_map)
from gearbox_mbs.reduced.random_excitation import RandomSpec, draw, draw_cells
from gearbox_mbs.reduced.planetary import StarTrainParameters


def _logistic(r, n=600, x0=0.3):
    x = np.empty(n)
    x[0] = x0
    for k in range(1, n):
        x[k] = r * x[k - 1] * (1 - x[k - 1])
    return x[-64:]


@pytest.mark.parametrize("r, period", [(2.8, 1), (3.2, 2), (3.5, 4), (3.83, 3), (3.56, 8), (4.0, 0)])
def test_period_detection_on_logistic_map(r, period):
    # known attractors of x → r x (1 − x): fixed point, 2-, 4-, 8-cycles, the period-3 window, chaos at r = 4
    assert detect_period_1d(_logistic(r), tol=1e-6, k_max=16) == period


def test_classes_from_known_sequences():
    n = np.arange(64)
    seqs = np.stack([np.cos(2 * math.pi * n / k) for k in (1, 2, 4, 5)] + [np.sin(math.sqrt(2) * n)])
    codes, per = classify_samples(seqs[:, :, None], tol=1e-9, k_max=16)
    assert list(per) == [1, 2, 4, 5, 0]
    assert list(codes) == [CLASS_CODES[c] for c in ("P1", "P2", "P4", "Pn", "chaotic")]
    # quasi-periodic sin(√2 n) is non-periodic; a non-positive exponent makes it "quasi", not chaos
    codes, _ = classify_samples(seqs[:, :, None], tol=1e-9, k_max=16, lyap=np.array([0, 0, 0, 0, 0.0]))
    assert codes[-1] == CLASS_CODES["quasi"]


def test_lyapunov_chaotic_vs_stable_maps():
    lg = lambda r: (lambda x: r * x * (1 - x))  # noqa: E731
    # logistic r = 4: λ = ln 2 exactly; r = 2.8: stable fixed point, λ = ln|2 − r| = ln 0.8
    assert largest_lyapunov_map(lg(4.0), 0.3, 20000) == pytest.approx(math.log(2), abs=0.02)
    assert largest_lyapunov_map(lg(2.8), 0.3, 2000) == pytest.approx(math.log(0.8), abs=1e-3)
    henon = lambda z: np.array([1 - 1.4 * z[0] ** 2 + z[1], 0.3 * z[0]])  # noqa: E731
    # Hénon (a = 1.4, b = 0.3): λ1 ≈ 0.42 (Sprott, Chaos and Time-Series Analysis, 0.41922)
    assert largest_lyapunov_map(henon, [0.1, 0.1], 20000) == pytest.approx(0.4192, abs=0.02)


def _small_spec(**kw):
    d = dict(plane="speed-power", grid=5, n_periods=40, n_steps=16, n_keep=8, k_max=4,
             x_range=(8000.0, 12000.0), y_range=(2.8e6, 3.2e6))
    d.update(kw)
    return MapSpec(**d)


def test_map_fractions_sum_to_one_and_resume_gives_same_map(tmp_path):
    p = StarTrainParameters()
    spec = _small_spec()
    full = compute_map(p, spec, chunk_cells=6, quiet=True)
    assert sum(full.fractions.values()) == pytest.approx(1.0, abs=1e-12)
    ck = tmp_path / "map.npz"
    part = compute_map(p, spec, checkpoint=ck, chunk_cells=6, quiet=True, max_chunks=2)   # "interrupted"
    assert not part.meta["complete"]
    res = compute_map(p, spec, checkpoint=ck, chunk_cells=6, quiet=True)
    assert res.resumed == 12 and res.meta["complete"]
    assert np.array_equal(res.codes, full.codes)
    assert np.array_equal(res.last_point, full.last_point)
    with pytest.raises(ValueError, match="checkpoint"):
        compute_map(p, _small_spec(n_periods=41), checkpoint=ck, quiet=True)


def test_truncated_normal_draws_match_scipy_moments_and_are_chunk_independent():
    from scipy.stats import truncnorm
    s = RandomSpec("zeta", 0.1, 0.0002, 0.0994, 0.1006)
    a, b = (s.lo - s.mean) / s.std, (s.hi - s.mean) / s.std
    ref = truncnorm(a, b, loc=s.mean, scale=s.std)
    for method in ("normal", "scipy"):
        x = draw(RandomSpec(**{**s.__dict__, "method": method}), np.random.default_rng(3), 40000)
        assert x.min() >= s.lo and x.max() <= s.hi
        # 40000 draws: standard error of the mean σ/200 = 1e-6; 5 standard errors
        assert abs(x.mean() - ref.mean()) < 5e-6
        assert abs(x.std() / ref.std() - 1) < 0.02
    # the seed's 12-uniform sum has unit variance (wide limits: no truncation)
    c = draw(RandomSpec("speed", 9000.0, 3.0, 8000.0, 10000.0, method="clt12"), np.random.default_rng(4), 40000)
    assert abs(c.std() / 3.0 - 1) < 0.02
    d = draw_cells(s, np.arange(6), 5)
    assert np.array_equal(draw_cells(s, np.array([3, 4]), 5), d[3:5])


def test_cli_basin_json_fractions(capsys):
    import json

    from gearbox_mbs.cli import main
    assert main(["basin", "--grid", "4", "--periods", "40", "--steps", "16", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["grid"] == 4 and sum(out["fractions"].values()) == pytest.approx(1.0, abs=1e-12)
    assert main(["basin", "--grid", "0", "--json"]) == 2


@pytest.mark.parametrize("parameter, values, field", [("speed", [float("nan"), 9000.0], "speed_rpm"),
                                                      ("power", [-1e3, 1e6], "power"),
                                                      ("backlash", [-1.0, 1.0], "backlash"),
                                                      ("damping", [0.1, -0.1], "zeta")])
def test_bifurcation_rejects_invalid_swept_values_naming_the_field(parameter, values, field):
    from gearbox_mbs.reduced.cell_mapping import bifurcation
    with pytest.raises(ValueError, match=field):
        bifurcation(StarTrainParameters(), parameter, values, n_periods=4, n_keep=2, k_max=1, lyapunov=False)


def test_cli_bifurcation_bad_value_is_one_line_exit_2(capsys):
    from gearbox_mbs.cli import main
    assert main(["bifurcation", "--parameter", "backlash", "--start", "-1", "--stop", "1", "-n", "3",
                 "--periods", "64", "--keep", "32", "--json"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "backlash" in err


def test_cli_bifurcation_intervals_partition_the_sweep_and_plot_is_written(tmp_path, capsys):
    import json

    from gearbox_mbs.cli import main
    png = tmp_path / "bif.png"
    assert main(["bifurcation", "--parameter", "speed", "--start", "6000", "--stop", "9000", "-n", "4",
                 "--periods", "64", "--keep", "32", "--steps", "16", "--plot", str(png), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    iv = out["intervals"]
    # contiguous runs of one class: they start at the first value, end at the last, and adjacent runs differ
    assert iv[0]["from"] == 6000.0 and iv[-1]["to"] == 9000.0
    assert all(a["class"] != b["class"] for a, b in zip(iv, iv[1:]))
    assert sum(out["fractions"].values()) == pytest.approx(1.0, abs=1e-12)
    assert png.stat().st_size > 1000


def test_cli_bifurcation_rejects_a_value_count_that_cannot_be_stored(capsys):
    from gearbox_mbs.cli import main
    # 10⁹ values × 64 kept Poincaré states would need terabytes: refused before any allocation
    assert main(["bifurcation", "-n", "1000000000", "--json"]) == 2
    assert "num" in capsys.readouterr().err
    assert main(["bifurcation", "-n", "0", "--json"]) == 2
