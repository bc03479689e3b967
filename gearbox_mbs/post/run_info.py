"""The typed view of a results file's metadata (:class:`RunInfo`) and the operating point read from it: the
one place where post-processing reads the metadata's contract keys (docs/architecture.md)."""

from __future__ import annotations

from dataclasses import dataclass, field


def _number(value) -> float | None:
    return float(value) if isinstance(value, (int, float)) and not isinstance(value, bool) else None


@dataclass(frozen=True)
class RunInfo:
    """The typed view of a results file's metadata: the keys of the results-file contract
    (docs/architecture.md) that post-processing reads; the full metadata stays in ``Results.metadata``.

    Attributes
    ----------
    mesh_frequency_hz : mesh frequency at the final speed [Hz] (None when the file does not hold it)
    speed_rpm : drive-shaft speed of the scenario [1/min]
    steady_start_s : start of the steady-state window [s] (None when the metadata does not hold it)
    t_reached_s : time the run reached [s]
    shaft_speed_ratios : shaft name → speed / drive-shaft speed [-] (signed)
    status, message : run status ('ok', 'failed', 'interrupted') and its one-line reason
    formulation, housing, housing_element, housing_formulation : model choices of the run (None if absent)
    """

    mesh_frequency_hz: float | None = None
    speed_rpm: float | None = None
    steady_start_s: float | None = None
    t_reached_s: float | None = None
    shaft_speed_ratios: dict = field(default_factory=dict)
    status: str = "ok"
    message: str = ""
    formulation: str | None = None
    housing: str | None = None
    housing_element: str | None = None
    housing_formulation: str | None = None

    @classmethod
    def from_metadata(cls, meta: dict) -> "RunInfo":
        """Read the contract keys of ``meta``; a missing or non-numeric value stays at its default."""
        sc = meta.get("scenario") if isinstance(meta.get("scenario"), dict) else {}
        ratios = meta.get("shaft_speed_ratios")
        gmf = _number(meta.get("mesh_frequency_hz"))
        t0 = _number(meta.get("steady_start", sc.get("steady_start")))
        return cls(mesh_frequency_hz=gmf if gmf and gmf > 0 else None,
                   speed_rpm=_number(sc.get("speed_rpm")),
                   steady_start_s=t0 if t0 is not None and t0 >= 0 else None,
                   t_reached_s=_number(meta.get("t_reached")),
                   shaft_speed_ratios={str(k): float(v) for k, v in ratios.items()} if isinstance(ratios, dict) else {},
                   status=str(meta.get("status", "ok")), message=str(meta.get("message", "")),
                   **{k: (str(meta[k]) if meta.get(k) is not None else None)
                      for k in ("formulation", "housing", "housing_element", "housing_formulation")})

    def shaft_frequency_hz(self, shaft: str) -> float | None:
        """Rotation frequency of ``shaft`` [Hz] (None without a speed or a ratio for it)."""
        if self.speed_rpm is None or shaft not in self.shaft_speed_ratios:
            return None
        return abs(self.shaft_speed_ratios[shaft]) * self.speed_rpm / 60.0


def shaft_order(ratios: dict) -> list:
    """Shaft names with the drive shaft (speed ratio ±1) first, the others in the order of ``ratios``: the
    order of the labels ``f1``, ``f2``, … of the results files and of the harmonic sweep."""
    return sorted(ratios, key=lambda k: (abs(float(ratios[k])) != 1.0, list(ratios).index(k)))


def operating_point(meta: dict) -> dict:
    """The operating point of a results ``metadata`` dict, as :func:`gearbox_mbs.post.field_data.results_hints`
    gives it: ``mesh_frequency_hz`` [Hz], ``speed_rpm`` [1/min] of the drive shaft, ``shaft_frequencies_hz``
    {"f1": drive shaft, "f2", … the others in the order of ``shaft_speed_ratios``} [Hz], ``shaft_names``
    {"f1": "input", …}, ``t_steady_s`` [s], ``status`` and ``status_message`` — each where the metadata has it."""
    info = RunInfo.from_metadata(meta)
    out = {}
    if info.mesh_frequency_hz:
        out["mesh_frequency_hz"] = info.mesh_frequency_hz
    if info.speed_rpm and info.speed_rpm > 0:
        out["speed_rpm"] = info.speed_rpm
        ratios = info.shaft_speed_ratios
        if ratios:
            names = shaft_order(ratios)
            out["shaft_frequencies_hz"] = {f"f{i + 1}": info.shaft_frequency_hz(n) for i, n in enumerate(names)}
            out["shaft_names"] = {f"f{i + 1}": n for i, n in enumerate(names)}
    if info.steady_start_s is not None:
        out["t_steady_s"] = info.steady_start_s
    if isinstance(meta.get("status"), str):
        out["status"] = meta["status"]
        out["status_message"] = str(meta.get("message", ""))
    return out
