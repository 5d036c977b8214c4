"""What auto decides and says: the model choice, its error estimate, a decision, the tolerance."""
from dataclasses import dataclass

from .._validation import positive_finite

AUTO = "auto"  # the formulation name that asks for a choice
EXACT = "exact"  # formulations.EXACT (not imported: formulations imports the kernels)
ELASTICA = "elastica"  # formulations.ELASTICA
DEFAULT_TOLERANCE = 0.01
# Below 1e-6 the modal model's own fidelity (condensation, round-off over 1e5 steps) is the
# floor; above a half, "within tolerance" would not say the run resembles the beam at all.
TOLERANCE_RANGE = (1e-6, 0.5)


def check_tolerance(tolerance):
    low, high = TOLERANCE_RANGE
    value = positive_finite("tolerance", tolerance)
    if not low <= value <= high:
        raise ValueError(f"tolerance must be a relative error in [{low:g}, {high:g}]; "
                         f"got {tolerance!r}")
    return value


def mode_set(support, mu1, mu2):
    """(mu1, mu2, nu1, nu2) with the strain functions each support needs (nu2 = mu2; nu1 = mu1
    on the cantilever, mu1 + 1 on the pinned beam for its constant strain)."""
    return (mu1, mu2, mu1 + (1 if support == "pinned" else 0), mu2)


@dataclass(frozen=True)
class ModelChoice:
    formulation: str
    modes: tuple
    axial: str
    integrator: str
    dt: float
    specialize: bool = False
    elements: object = None  # the exact beam's mesh (None: its default)

    @property
    def name(self):
        """e.g. 'proposed modes=2,3,2,3 axial=condensed rk4 dt=0.02' or 'exact elements=16
        generalized_alpha dt=0.00333333'; specialization is how it runs (same bits), not which
        model it is, so it is not in the name."""
        if self.formulation == EXACT:
            return f"exact elements={self.elements} {self.integrator} dt={self.dt:.6g}"
        if self.formulation == ELASTICA:  # modes: (mode count, Gauss points)
            n, points = self.modes
            return f"elastica modes={n} quadrature={points} {self.integrator} dt={self.dt:.6g}"
        return (f"{self.formulation} modes={','.join(map(str, self.modes))} axial={self.axial} "
                f"{self.integrator} dt={self.dt:.6g}")

    def simulate_options(self):
        if self.formulation == EXACT:
            return dict(formulation=EXACT, elements=self.elements, dt=self.dt)
        if self.formulation == ELASTICA:
            n, points = self.modes
            return dict(formulation=ELASTICA, modes=n, quadrature=points,
                        integrator=self.integrator, dt=self.dt, specialize=self.specialize)
        return dict(formulation=self.formulation, modes=self.modes, axial=self.axial,
                    integrator=self.integrator, dt=self.dt, specialize=self.specialize)


@dataclass(frozen=True)
class ErrorEstimate:
    """Relative error estimates of one run (to its probe's peak)."""

    step: float
    modes: float
    axial: float
    strain: float
    modes_source: str  # "shadow run" or "decision cache"; for the exact beam, its mesh
    # For the exact beam: the modal model's strain estimate that sent the scene to it.
    modal_strain: float = float("nan")

    @property
    def modal(self):
        """What a richer modal model at a finer step would remove: step + modes + axial."""
        return self.step + self.modes + self.axial

    @property
    def total(self):
        return self.modal + self.strain



@dataclass(frozen=True)
class Decision:
    choice: ModelChoice
    modes_error: float  # the shadow runs' truncation estimate of the choice
    step_error: float  # the step-halving estimate of the choice
    peak: float  # max |u2| / L of the chosen run: what a scene reusing the decision must match
    cost: float  # s of runs the decision took (the chosen run excluded)
    # The strain-model estimate of the best modal run: over its share, the choice is the exact
    # beam (whose estimates are then step_error and modes_error, the mesh's).
    modal_strain: float = 0.0

