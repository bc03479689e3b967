"""Does Exudyn's ``ObjectBeamGeometricallyExact`` use ``BeamSection.dampingMatrix``? A ringing cantilever.

A steel cantilever Ø 50 mm × 1 m of 8 geometrically exact beam elements on Euler-parameter nodes (as the
nonlinear formulation's shafts, ``gearbox_mbs/mbs/builder.py``), clamped at one end, is pushed by a 1 kN tip
force for 2 ms and then rings for 0.3 s (generalized-α, 3000 steps). The sectional damping is β × the sectional
stiffness (as ``mbs/shaft.py`` sets it). With β = 10⁻³ s the first bending mode (≈ 35 Hz) has ζ ≈ βω/2 ≈ 0.11
and its amplitude should fall by e⁻⁶ over the run; the script prints the peak tip deflection over the first and
the last 30 ms for each β. Equal figures for every β mean the damping matrix is not used.
Result with Exudyn 1.13.6 (validation/linear_formulation.md): 2.4755e-3 m in both windows for every β.

    python validation/exudyn_beam_damping.py
"""

from __future__ import annotations

import numpy as np


def ring(beta: float, n_elements: int = 8) -> tuple[float, float]:
    """Peak |tip deflection| [m] over the first and the last 30 ms for sectional damping β [s]."""
    import exudyn as exu
    from exudyn.itemInterface import (Force, GenericJoint, MarkerBodyRigid, MarkerNodePosition, MarkerNodeRigid,
                                      NodeRigidBodyEP, ObjectBeamGeometricallyExact, ObjectGround, SensorNode)

    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    L, E, d, rho = 1.0, 2e11, 0.05, 7850.0
    A, I = np.pi * d * d / 4, np.pi * d ** 4 / 64
    G = E / 2.6
    sec = exu.BeamSection()
    K = np.diag([E * A, G * A, G * A, G * 2 * I, E * I, E * I])
    sec.stiffnessMatrix = K
    sec.dampingMatrix = beta * K
    sec.massPerLength = rho * A
    sec.inertia = rho * np.diag([2 * I, I, I])
    nodes = [mbs.AddNode(NodeRigidBodyEP(referenceCoordinates=[i * L / n_elements, 0, 0, 1, 0, 0, 0]))
             for i in range(n_elements + 1)]
    for a, b in zip(nodes[:-1], nodes[1:]):
        mbs.AddObject(ObjectBeamGeometricallyExact(nodeNumbers=[a, b], physicsLength=L / n_elements, sectionData=sec))
    ground = mbs.AddMarker(MarkerBodyRigid(bodyNumber=mbs.AddObject(ObjectGround())))
    mbs.AddObject(GenericJoint(markerNumbers=[ground, mbs.AddMarker(MarkerNodeRigid(nodeNumber=nodes[0]))],
                               constrainedAxes=[1] * 6))
    tip = mbs.AddMarker(MarkerNodePosition(nodeNumber=nodes[-1]))
    mbs.AddLoad(Force(markerNumber=tip, loadVector=[0, 0, 0],
                      loadVectorUserFunction=lambda mbs, t, load: [0, 1000.0 if t < 0.002 else 0.0, 0]))
    sensor = mbs.AddSensor(SensorNode(nodeNumber=nodes[-1], outputVariableType=exu.OutputVariableType.Position,
                                      storeInternal=True))
    mbs.Assemble()
    st = exu.SimulationSettings()
    st.timeIntegration.endTime = 0.3
    st.timeIntegration.numberOfSteps = 3000
    st.timeIntegration.newton.relativeTolerance = 1e-6
    st.solutionSettings.writeSolutionToFile = False
    st.timeIntegration.verboseMode = 0
    exu.SolveDynamic(mbs, st)
    y = mbs.GetSensorStoredData(sensor)[:, 2]
    return float(np.abs(y[:300]).max()), float(np.abs(y[-300:]).max())


if __name__ == "__main__":
    for beta in (0.0, 1e-4, 1e-3):
        first, last = ring(beta)
        print(f"beta = {beta:g} s: peak tip deflection first 30 ms {first:.6e} m, last 30 ms {last:.6e} m")
