import functools

import pytest

import sweepbeam as sb


@functools.lru_cache(maxsize=None)
def run(example, formulation, modes=None, integrator=None, constant_strain=None, dt=None):
    """Paper example runs shared by several test files (each costs up to a second); an option
    left None is not given (simulate refuses one a formulation does not take)."""
    return sb.simulate(sb.paper_example(example), formulation=formulation, modes=modes,
                       integrator=integrator, constant_strain=constant_strain, dt=dt)


@pytest.fixture(scope="session")
def paper_run():
    return run
