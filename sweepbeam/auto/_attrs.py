"""The attrs that say what auto chose and how far off it believes the run is."""
from functools import lru_cache

from ._choice import ELASTICA, EXACT
from ._estimates import STRAIN_CALIBRATION


def auto_attrs(choice, est, tolerance, decision_cost, cached, basis="calibrated"):
    """The attrs that say what auto chose and how far off it believes the run is; ``basis`` is
    the scene's calibration_basis (whether the strain estimate is on calibrated ground)."""
    attrs = dict(_estimate_attrs(choice, est, tolerance, cached, basis))
    attrs["decision_cost"] = decision_cost
    return attrs


@lru_cache(maxsize=4096)
def _estimate_attrs(choice, est, tolerance, cached, basis):
    strain_ok = est.strain <= tolerance
    if choice.formulation == EXACT:
        strain_note = (f"exact beam: the von Karman strain was out of its depth here (its "
                       f"estimate {est.modal_strain:.3g} over what the modal estimates left of "
                       f"the tolerance {tolerance:g}, or the modal model diverged; "
                       f"calibration {STRAIN_CALIBRATION})")
    elif choice.formulation == ELASTICA:
        strain_note = (f"elastica: the von Karman strain was out of its depth here (its "
                       f"estimate {est.modal_strain:.3g}, or the modal model diverged; "
                       f"calibration {STRAIN_CALIBRATION}); the elastica's kinematics are "
                       f"exact, its strain term ({est.strain:.3g}) the stretch it neglects "
                       f"(docs/elastica.md)")
    elif strain_ok:
        strain_note = (f"von Karman strain within tolerance by the rotation and stretch "
                       f"measures (calibration {STRAIN_CALIBRATION})")
    else:
        strain_note = (f"von Karman strain OUT OF ITS DEPTH: its estimate is "
                       f"{est.strain:.3g} > tolerance {tolerance:g}; only the exact "
                       f"formulation can meet it (calibration {STRAIN_CALIBRATION})")
    return dict(
        model=choice.name, tolerance=tolerance, error_estimate=est.total,
        error_estimate_modal=est.modal, error_estimate_step=est.step,
        error_estimate_modes=est.modes, error_estimate_axial=est.axial,
        error_estimate_strain=est.strain, error_estimate_modes_source=est.modes_source,
        within_tolerance=estimate_values(est, tolerance)["within_tolerance"],
        strain_model_check=strain_note,
        decision_cached=int(cached), error_estimate_basis=basis,
    )



def estimate_values(est, tolerance):
    """The numbers of an estimate that a sweep keeps per scene, by variable name."""
    return dict(error_estimate=est.total, error_estimate_modal=est.modal,
                error_estimate_step=est.step, error_estimate_modes=est.modes,
                error_estimate_axial=est.axial, error_estimate_strain=est.strain,
                within_tolerance=int(est.total <= tolerance))
