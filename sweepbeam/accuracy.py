"""How far a probe history is from a reference: the relative error every accuracy figure of the
project is measured by (auto's estimates, the benchmarks, the validation)."""
import numpy as np

# A history smaller than this (times L) counts as zero: relative errors of a beam that barely
# moves are measured against this scale instead (1e-6 L is 10 um on a 10 m beam).
ZERO_DEFLECTION = 1e-6


def relative_error(u, reference, length, every=1):
    """max |u - reference| / max |reference| where both are sampled (u at every ``every``-th
    sample of the reference, over the samples both have); inf if u has a NaN (diverged)."""
    u, reference = np.asarray(u), np.asarray(reference)
    r = reference[::every]
    n = min(u.size, r.size)
    scale = max(float(np.nanmax(np.abs(reference))), ZERO_DEFLECTION * length)
    d = np.abs(u[:n] - r[:n])
    return float(np.inf if np.isnan(d).any() else d.max() / scale)


def history_error(run, reference, length):
    """relative_error of two simulate Datasets whose sample intervals are multiples."""
    every = int(round(_sample_interval(run) / _sample_interval(reference)))
    if every < 1:
        raise ValueError("the reference must be sampled at least as often as the run")
    return relative_error(run.u2_probe.values, reference.u2_probe.values, length, every)


def _sample_interval(ds):
    return ds.attrs["dt"] * ds.attrs["output_every"]


def peak_deflection(ds):
    """max |u2_probe| of a simulate Dataset (m); of a diverged run, the peak of what it ran
    before its NaN tail (inf if nothing)."""
    size = np.abs(ds.variables["u2_probe"].values)  # not ds.u2_probe: no DataArray to build
    peak = size.max()
    if np.isnan(peak):  # a diverged run's NaN tail: the peak of what it ran, if anything
        return float(np.nanmax(size)) if np.isfinite(size).any() else np.inf
    return float(peak)
