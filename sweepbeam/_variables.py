"""Every variable that sweepbeam puts in a Dataset, described once: dims, dtype, units, meaning.

Each builder (``simulate``, ``sweep``, ``classify``, ``campbell``, the SciPy baseline) makes its
variables with :func:`variable` and its Dataset with :func:`make_dataset`, so a name means one
thing in every file and a units or long_name string is written in one place only.

``dims`` are a variable's own dims within one scene (``u2_probe`` is over ``time``); a sweep puts
its grid dims in front (``over=``).  dtypes are the netCDF types CF 1.8 allows (no int64): the
data are cast on the way in, and an integer that does not fit is an error, not a wrap-around.
"""
import datetime as _dt
from dataclasses import dataclass

import numpy as np
import xarray as xr

from .stability import INSTABILITY_NAMES
from .status import STATUS_NAMES, flag_attrs
from ._compat import XARRAY_MOVED, direct_history_dataset
from ._version import __version__, provenance

CONVENTIONS = "CF-1.8"


@dataclass(frozen=True)
class Spec:
    dims: tuple
    dtype: str | None  # None: strings, stored as they are
    long_name: str
    units: str | None = None
    standard_name: str | None = None
    flags: tuple | None = None  # flag meanings of codes 0, 1, ...
    comment: str | None = None
    axis: str | None = None

    def attrs(self):
        attrs = {"long_name": self.long_name}
        for key in ("units", "standard_name", "axis", "comment"):
            if getattr(self, key) is not None:
                attrs[key] = getattr(self, key)
        if self.flags is not None:
            attrs.update(flag_attrs(self.flags, np.dtype(self.dtype)))
        return attrs


_F8, _I1, _I4 = "float64", "int8", "int32"
_VS_REFERENCE = "fraction of the reference's peak |u2|"

VARIABLES = {
    # coordinates
    "time": Spec(("time",), _F8, "time since the start of the scene", "s", standard_name="time",
                 axis="T"),
    "formulation": Spec(("formulation",), None, "elastic formulation"),
    "omega_s": Spec(("omega_s",), _F8, "final spin speed Omega_s", "rad/s"),
    "T_s": Spec(("T_s",), _F8, "spin-up time T_s (0: constant spin at omega_s from t = 0)", "s"),
    "L": Spec(("L",), _F8, "beam length", "m"),
    # the other scalars of a scene, coordinates of a sweep that varies them (engine/_grid.py)
    "rho": Spec(("rho",), _F8, "mass per length", "kg/m"),
    "E": Spec(("E",), _F8, "Young's modulus", "Pa"),
    "A": Spec(("A",), _F8, "cross-section area", "m^2"),
    "I": Spec(("I",), _F8, "second moment of area", "m^4"),
    "hub_radius": Spec(("hub_radius",), _F8, "hub radius R: distance of the root from the spin "
                                             "axis", "m"),
    "tip_mass": Spec(("tip_mass",), _F8, "tip mass m_t", "kg"),
    "tip_inertia": Spec(("tip_inertia",), _F8, "moment of inertia J_t of the tip body about the "
                                               "tip", "kg m^2"),
    "damping_ratio": Spec(("damping_ratio",), _F8, "damping ratio zeta of the first bending mode "
                                                   "at rest (stiffness proportional)", "1"),
    "T_coast": Spec(("T_coast",), _F8, "coast time of the slew at omega_s", "s"),
    "ripple_amplitude": Spec(("ripple_amplitude",), _F8, "relative amplitude of the speed ripple",
                             "1"),
    "ripple_frequency": Spec(("ripple_frequency",), _F8, "angular frequency of the speed ripple",
                             "rad/s"),
    "base_ax": Spec(("base_ax",), _F8, "amplitude of the base acceleration along inertial x",
                    "m/s^2"),
    "base_ay": Spec(("base_ay",), _F8, "amplitude of the base acceleration along inertial y",
                    "m/s^2"),
    "base_az": Spec(("base_az",), _F8, "amplitude of the base acceleration along the spin axis",
                    "m/s^2"),
    "base_frequency": Spec(("base_frequency",), _F8, "angular frequency of the base acceleration "
                                                     "(0: constant)", "rad/s"),
    "mode": Spec(("mode",), _I4, "mode number, by increasing frequency", "1"),
    # the history of one scene
    "u2_probe": Spec(("time",), _F8, "lateral deflection of the probe", "m"),
    "u1_probe": Spec(("time",), _F8, "axial deflection of the probe", "m"),
    "omega": Spec(("time",), _F8, "angular speed of the base (the scene's spin history)",
                  "rad/s"),
    # what a sweep keeps of each scene
    "u2_min": Spec((), _F8, "minimum lateral deflection of the probe", "m"),
    "u2_max": Spec((), _F8, "maximum lateral deflection of the probe", "m"),
    "t_u2_min": Spec((), _F8, "time of the minimum lateral deflection of the probe", "s"),
    # The steady part starts once the spin is steady (sweepbeam/drive.steady_time): T_s of a
    # spin-up or a ripple, the stop of a slew, the end of a table, 0 for constant spin.
    "steady_mean": Spec((), _F8, "mean lateral deflection of the probe once the spin is steady "
                                 "(t >= T_s; slew: after its stop; table: after its end)", "m"),
    "steady_std": Spec((), _F8, "standard deviation of the lateral deflection of the probe once "
                                "the spin is steady (t >= T_s; slew: after its stop; table: "
                                "after its end)", "m"),
    "status": Spec((), _I1, "outcome of the scene", "1", flags=STATUS_NAMES,
                   comment="inaccurate, unstable_step and unverified are set by the stability "
                           "classification; a sweep itself sets ok or diverged"),
    "t_diverged": Spec((), _F8, "time at which the scene was found diverged (NaN if it did not "
                                "diverge)", "s"),
    "steps": Spec((), _I4, "time steps taken", "1"),
    "kernel_time": Spec((), _F8, "time the compiled loop spent on the scene (measured: differs "
                                 "between runs)", "s"),
    "dt": Spec((), _F8, "time step", "s"),
    "omega_axial_max": Spec((), _F8, "upper estimate of the highest axial frequency (0 with "
                                     "condensed axial modes)", "rad/s"),
    "omega_bending_max": Spec((), _F8, "upper estimate of the highest bending frequency at "
                                       "omega_s", "rad/s"),
    # the choice of formulation "auto" (sweepbeam/auto/), per scene
    "model": Spec((), None, "the model the scene ran (formulation, modes, axial model, "
                            "integrator, dt): auto's choice at its tolerance; a fixed "
                            "formulation's own settings (dt=default: steps.py's, per scene)"),
    "error_estimate": Spec((), _F8, "a posteriori estimate of the relative error of the probe "
                                    "history against the exact beam, to its peak (auto only; "
                                    "NaN for fixed formulations)", "1",
                           comment="step + mode truncation + axial condensation + strain model "
                                   "(sweepbeam/auto/, docs/auto.md)"),
    "error_estimate_strain": Spec((), _F8, "strain-model part of error_estimate (the von "
                                           "Karman strain against the exact beam; auto only)",
                                  "1"),
    "within_tolerance": Spec((), _I1, "the run's error estimate is within auto's tolerance "
                                      "(auto only)", "1", flags=("no", "yes", "not_auto"),
                             comment="auto's tolerance (the attr tolerance) is of the probe "
                                     "history; not classify's peak_tolerance, which judges a "
                                     "run against a reference"),
    "decision_kernel_time": Spec((), _F8, "time the compiled loops spent on the runs that "
                                          "decided the scene besides its own (auto only; "
                                          "measured)", "s"),
    # added by classify
    "omega_max": Spec((), _F8, "highest frequency of the linearized modal model the scene ran",
                      "rad/s", comment="over the spin from rest to the scene's peak speed; NaN "
                                       "where the scene ran the exact beam (its implicit "
                                       "integrator has no step limit)"),
    "stable_physics": Spec((), _I1, "the steady state at the scene's peak spin speed is stable "
                                    "(linearized)", "1", flags=("unstable", "stable"),
                           comment="of the scene's own modal model; where it ran the exact "
                                   "beam, of the proposed method with converged modes"),
    "dt_omega_max": Spec((), _F8, "time step times the highest frequency", "1"),
    "peak_deflection": Spec((), _F8, "peak lateral deflection of the probe", "m"),
    "error": Spec((), _F8, "departure of the probe deflection from the reference (judged "
                           "against the attr peak_tolerance)", "1", comment=_VS_REFERENCE),
    "error_spin_up": Spec((), _F8, "departure of the probe history from the reference's during "
                                   "the spin-up", "1", comment=_VS_REFERENCE),
    "error_steady": Spec((), _F8, "departure of the extremes and of the steady mean and std "
                                  "from the reference's", "1", comment=_VS_REFERENCE),
    # Campbell diagrams and critical speeds (over constant spin speeds "omega")
    "frequency": Spec(("omega", "mode"), _F8, "natural frequency in the spinning frame", "rad/s"),
    "growth_rate": Spec(("omega", "mode"), _F8, "growth rate |Re(lambda)| of unstable modes",
                        "1/s"),
    "bending_share": Spec(("omega", "mode"), _F8, "share of the modal mass in bending "
                                                  "coordinates", "1"),
    "branch": Spec(("omega",), _I1, "steady state followed", "1", flags=("straight", "buckled")),
    "instability": Spec(("omega",), _I1, "stability of the state, or its kind of instability",
                        "1", flags=INSTABILITY_NAMES),
    "u1_static": Spec(("omega",), _F8, "axial deflection of the probe at rest in the spinning "
                                       "frame", "m"),
    "u2_static": Spec(("omega",), _F8, "lateral deflection of the probe at rest in the spinning "
                                       "frame", "m"),
    "critical_speed": Spec(("L",), _F8, "lowest spin speed at which the straight state is "
                                        "unstable", "rad/s"),
    "ratio": Spec(("L",), _F8, "critical speed / first bending frequency at rest", "1"),
    "omega_1": Spec(("L",), _F8, "first bending frequency at rest", "rad/s"),
}

# The outcome of a scene: a sweep stores these as variables over its grid, simulate as
# attributes of its Dataset (status there by its meaning, "ok" or "diverged").
SCENE_OUTCOMES = ("status", "steps", "t_diverged", "kernel_time")


def _cast(name, data, dtype):
    if type(data) is np.ndarray and data.dtype == dtype:
        return data  # as it is (the float histories of every simulate call)
    data = np.asarray(data)
    if dtype is None:
        return data
    dtype = np.dtype(dtype)
    if dtype.kind in "iu" and data.size:
        info = np.iinfo(dtype)
        low, high = data.min(), data.max()
        if low < info.min or high > info.max:
            raise ValueError(f"{name} holds values in [{low}, {high}], beyond the range of its "
                             f"netCDF type {dtype} [{info.min}, {info.max}]")
    return data.astype(dtype, copy=False)


def variable(name, data, over=(), dims=None):
    """The table's variable ``name`` holding ``data``.

    ``over``: the dims put in front of the variable's own (a sweep's grid); ``dims``: its own dims
    where they differ from the table's (``omega`` is over ``time`` in a history, over ``omega``
    in a Campbell diagram).  A DataArray keeps its dims and coords and gets the table's dtype and
    attrs.
    """
    spec = VARIABLES[name]
    if isinstance(data, xr.DataArray):
        return data.copy(data=_cast(name, data.values, spec.dtype)).assign_attrs(spec.attrs())
    dims = tuple(over) + (spec.dims if dims is None else tuple(dims))
    return xr.Variable(dims, _cast(name, data, spec.dtype), spec.attrs())


def make_dataset(data_vars, coords, attrs=None):
    """A Dataset of table variables: values of ``data_vars`` and ``coords`` are either made with
    :func:`variable` or plain data over the table's own dims."""
    def made(items):
        return {name: value if isinstance(value, (xr.Variable, xr.DataArray))
                else variable(name, value) for name, value in items.items()}

    return xr.Dataset(made(data_vars), coords=made(coords), attrs=dict(attrs or {}))


# Every variable's attrs, formed once: a history Dataset copies them instead of building them.
_ATTRS = {name: spec.attrs() for name, spec in VARIABLES.items()}


def history_dataset(histories, times, attrs):
    """One scene's histories over ``time``: the same Dataset as ``make_dataset(histories,
    {"time": times}, attrs)`` (values, dims, dtypes, index, attrs and empty encodings;
    tests/test_whole_call.py compares the two), built directly for the one case of
    ``simulate``.

    xarray's constructor aligns, merges and re-checks every variable, which for three
    histories over one index cost some 0.25 ms a call, more than half of simulate's work
    outside its kernel (docs/speed.md, "The whole call").  Here each variable is made with
    ``fastpath`` (the data are already arrays of the table's dtype), the time index comes from
    sweepbeam._compat.time_index, and the Dataset from ``Dataset._construct_direct``: xarray's
    own private route (sweepbeam/_compat.py), so an xarray that changes it falls back to
    :func:`make_dataset` rather than fail.
    """
    try:
        return _direct_history_dataset(histories, times, attrs)
    except XARRAY_MOVED:  # xarray's private constructors moved (sweepbeam/_compat.py)
        return make_dataset(histories, {"time": times}, attrs)


def _direct_history_dataset(histories, times, attrs):
    dims = ("time",)
    data = {}
    for name, values in histories.items():
        spec = VARIABLES[name]
        if spec.dims != dims:
            raise ValueError(f"{name} is over {spec.dims}, not a history over time")
        data[name] = (_cast(name, values, spec.dtype), _ATTRS[name])
    return direct_history_dataset(data, _cast("time", times, VARIABLES["time"].dtype),
                                  _ATTRS["time"], attrs)


def now():
    return _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")


def dataset_attrs(title, action, created=None):
    """The global attributes of every Dataset sweepbeam makes: CF's Conventions, title and
    history, when it was made and by what code (:func:`sweepbeam._version.provenance`)."""
    created = created or now()
    return dict(Conventions=CONVENTIONS, title=title,
                history=f"{created} sweepbeam {__version__}: {action}", created=created,
                **provenance())
