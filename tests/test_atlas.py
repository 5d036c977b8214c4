"""auto's error atlas (sweepbeam/auto/atlas.json, made by sweeps/auto_atlas.py): its axes are the
module's, its lookups bound the cells around a scene, and cells recomputed now give the stored
errors, so that a change of the kernels under the atlas fails here, by name, instead of
silently skewing auto's decisions."""
import math

import numpy as np
import pytest

import sweepbeam as sb
from sweepbeam.accuracy import relative_error
from sweepbeam.auto import _atlas as atlas_module
from sweepbeam.auto._atlas import (HORIZONS, MODE_COUNTS, RAMP, REFERENCE, SAMPLE, SPEED,
                                   STEP_REFERENCE, bound, cell_indices, load_atlas, paper_beam)
from sweepbeam.auto import first_frequencies

ATLAS = load_atlas()


def test_the_atlas_is_shipped_with_its_provenance_and_the_modules_axes():
    assert ATLAS is not None, "sweepbeam/auto/atlas.json is missing: python sweeps/auto_atlas.py"
    np.testing.assert_allclose(ATLAS["speed"], SPEED)
    np.testing.assert_allclose(ATLAS["ramp"], RAMP)
    np.testing.assert_allclose(ATLAS["horizons"], HORIZONS)
    assert ATLAS["provenance"]["command"] == "python sweeps/auto_atlas.py"
    for support in ("cantilever", "pinned"):
        tables = ATLAS["tables"][support]
        assert len(tables["modes"]) == len(MODE_COUNTS)
        shape = (len(SPEED), len(RAMP), len(HORIZONS))
        assert all(table.shape == shape for table in tables["modes"].values())
        assert tables["peak"].shape == shape


def test_a_lookup_bounds_the_cells_around_the_numbers():
    table = ATLAS["tables"]["cantilever"]["modes"][(2, 3, 2, 3)]
    between = (math.sqrt(SPEED[3] * SPEED[4]), 0.5 * (RAMP[2] + RAMP[3]), 20.0)
    cell = cell_indices(*between)
    assert cell[:2] == ((3, 4), (2, 3)) and cell[2] == 1  # horizon 20 reads the 30 column
    corners = [table[i, j, 1] for i in (3, 4) for j in (2, 3)]
    assert bound(table, cell) == max(corners)
    on_node = cell_indices(SPEED[5], RAMP[4], HORIZONS[2])
    assert on_node[:3] == ((5,), (4,), 2)
    # past the last horizon an error is taken to grow in proportion (a phase error)
    assert cell_indices(SPEED[5], RAMP[4], 2 * HORIZONS[-1])[3] == pytest.approx(2.0)
    assert cell_indices(1.5 * SPEED[-1], RAMP[4], 10.0) is None  # outside: decided by runs


@pytest.mark.slow
@pytest.mark.parametrize("support,counts,i,j", [("cantilever", (2, 3), 5, 3),
                                                ("pinned", (3, 2), 4, 2)])
def test_recomputed_cells_give_the_atlas_errors(support, counts, i, j):
    """One candidate against the reference in one cell, by simulate (which gives the sweep's
    bits), to the first horizon: the atlas stores 3 significant digits."""
    beam = paper_beam(support)
    w1 = first_frequencies(sb.Scene(beam, support, sb.ConstantSpin(1.0), 1.0))[0]
    ramp, horizon = RAMP[j], HORIZONS[0]
    dt = STEP_REFERENCE / w1
    interval = max(SAMPLE, STEP_REFERENCE) / w1
    steps_per_sample = max(1, round(interval / dt))
    interval = steps_per_sample * dt
    n_samples = math.ceil((ramp + horizon) / w1 / interval)
    spin = sb.SpinUp(SPEED[i] * w1, ramp / w1) if ramp > 0 else sb.ConstantSpin(SPEED[i] * w1)
    scene = sb.Scene(beam, support, spin, n_samples * interval)

    def run(modes):
        return sb.simulate(scene, "proposed", modes=modes, axial="condensed",
                           integrator="etdrk4", dt=dt,
                           output_interval=interval).u2_probe.values

    full = atlas_module.mode_set(support, *counts)
    n_ref = int(math.floor((ramp + horizon) / (interval * w1))) + 1
    reference = run(REFERENCE[support])[:n_ref]
    error = relative_error(run(full)[:n_ref], reference, beam.L)
    stored = ATLAS["tables"][support]["modes"][full][i, j, 0]
    # 3 significant digits stored; a kernel change that moves the error beyond them fails.
    assert error == pytest.approx(stored, rel=6e-3)
