"""The table of options (sweepbeam/_options.py) drives simulate, the sweep config, sweep's own
options and the CLI: every option is honoured where it applies and refused by name elsewhere, a
wrong type is a TypeError (and a ValueError), the renamed options keep working with a
FutureWarning, and docs/options.md is the table as the module prints it."""
import inspect
import os
import warnings

import numpy as np
import pytest

import sweepbeam as sb
from sweepbeam import _options
from sweepbeam._options import AUTO, EVERY, SIMULATE_OPTIONS, applies_of, rows
from sweepbeam._validation import ParameterTypeError
from sweepbeam.steps import default_step, dividing_step
from sweepbeam.cli import build_parser, main
from sweepbeam.engine import parse_config
from sweepbeam.engine import _run as SWEEP_MODULE  # noqa: N812

# A short scene: every run here takes a few hundred steps of generic kernels.
SCENE = sb.paper_example(1, t_end=0.2)
CONFIG = dict(support="cantilever", formulations=["proposed"], t_end=1.0,
              grid=dict(omega_s=[2.0], T_s=[1.0], L=[10.0]))
# A value of each option that its check accepts, to give it where it does not apply.
ACCEPTED = dict(modes=(2, 3, 2, 3), integrator="rk4", axial="dynamic", dt=0.01,
                output_interval=0.01, constant_strain=True, initial_state=np.zeros(10),
                specialize=False, elements=8, quadrature=10, tolerance=0.01, max_steps=10**9,
                output_every=1)


def test_the_docs_table_is_the_modules():
    path = os.path.join(os.path.dirname(__file__), "..", "docs", "options.md")
    with open(path) as f:
        assert f.read() == _options.markdown(), ("docs/options.md is stale: run "
                                                 "python -m sweepbeam._options > docs/options.md")


def test_simulate_takes_the_tables_options_keyword_only():
    params = inspect.signature(sb.simulate).parameters
    assert list(params)[:2] == ["scene", "formulation"]
    keyword = [name for name, p in params.items() if p.kind is p.KEYWORD_ONLY]
    assert keyword == list(SIMULATE_OPTIONS) and set(ACCEPTED) == set(SIMULATE_OPTIONS)
    assert all(params[name].default is None for name in keyword)
    with pytest.raises(TypeError):
        sb.simulate(SCENE, "proposed", (2, 3, 2, 3))  # modes positionally: no longer


@pytest.mark.parametrize("formulation", EVERY)
def test_an_option_a_formulation_does_not_take_is_refused_by_name(formulation):
    """Refused before anything runs, with the formulations the option applies to."""
    for name in SIMULATE_OPTIONS:
        if formulation in applies_of(name):
            continue
        with warnings.catch_warnings(), pytest.raises(ValueError) as err:
            warnings.simplefilter("ignore", FutureWarning)  # output_every's deprecation
            sb.simulate(SCENE, formulation, **{name: ACCEPTED[name]})
        message = str(err.value)
        assert message.startswith(name) and formulation in message
        assert all(f"'{f}'" in message for f in applies_of(name) if f in EVERY), message


@pytest.mark.parametrize("options", [dict(integrator="etdrk4"), dict(axial="condensed"),
                                     dict(integrator="no-such-scheme"), dict(modes=(4, 4, 4, 4)),
                                     dict(constant_strain=False), dict(specialize=True)])
def test_the_exact_beam_refuses_the_modal_options(options):
    # issue 25: these ran generalized-alpha silently
    name = next(iter(options))
    with pytest.raises(ValueError, match=rf"^{name} applies to formulations 'linear', 'hdv', "
                                         rf"'naive',? (and )?'proposed'.*only.*formulation "
                                         rf"'exact'"):
        sb.simulate(SCENE, "exact", **options)


@pytest.mark.parametrize("options", [
    dict(dt="0.01"), dict(integrator=3), dict(elements=8.0), dict(modes="2323"),
    dict(specialize="yes"), dict(constant_strain=1), dict(output_interval=True),
    dict(max_steps="many"), dict(tolerance="1%")])
def test_a_wrong_type_is_a_type_error_naming_the_option(options):
    name = next(iter(options))
    formulation = next(f for f in ("proposed", "exact", "auto") if f in applies_of(name))
    with pytest.raises(TypeError, match=rf"^{name} must be") as err:
        sb.simulate(SCENE, formulation, **options)
    assert isinstance(err.value, ValueError)  # as before the two were told apart


@pytest.mark.parametrize("options", [dict(dt=-0.01), dict(integrator="rk5"), dict(elements=1),
                                     dict(output_interval=0.0), dict(tolerance=0.9)])
def test_a_wrong_value_is_a_value_error_only(options):
    name = next(iter(options))
    formulation = next(f for f in ("proposed", "exact", "auto") if f in applies_of(name))
    with pytest.raises(ValueError, match=name) as err:
        sb.simulate(SCENE, formulation, **options)
    assert not isinstance(err.value, TypeError)


def test_parameter_type_error_is_both_and_says_why():
    assert issubclass(ParameterTypeError, TypeError) and issubclass(ParameterTypeError, ValueError)
    assert "AxisError" in ParameterTypeError.__doc__


def test_the_default_interval_given_is_the_default():
    """output_interval = 10 ms is the interval steps were fitted to before it was an option:
    the same step, stride and bits (the modal and the exact step rules)."""
    for formulation in ("linear", "exact"):
        default = sb.simulate(SCENE, formulation)
        given = sb.simulate(SCENE, formulation, output_interval=0.01)
        np.testing.assert_array_equal(given.u2_probe.values, default.u2_probe.values)
        assert (given.attrs["dt"], given.attrs["output_every"]) == (default.attrs["dt"],
                                                                  default.attrs["output_every"])
        assert default.attrs["output_interval"] == pytest.approx(0.01, rel=1e-12)


def test_an_output_interval_sets_the_samples_and_the_fitted_step():
    ds = sb.simulate(SCENE, "linear", output_interval=0.05)
    np.testing.assert_allclose(np.diff(ds.time.values), 0.05, rtol=1e-12)
    # the default step, shortened to divide 50 ms instead of 10 ms
    dt_max = default_step("rk4", ds.attrs["omega_axial_max"], ds.attrs["omega_bending_max"])
    assert (ds.attrs["dt"], ds.attrs["output_every"]) == dividing_step(dt_max, 0.05)
    fixed = sb.simulate(SCENE, "linear", dt=0.001, output_interval=0.02)
    assert fixed.attrs["output_every"] == 20 and fixed.sizes["time"] == 11


@pytest.mark.parametrize("formulation, dt", [("linear", 0.003), ("exact", 0.003)])
def test_an_interval_that_is_not_whole_steps_of_a_given_dt_is_refused(formulation, dt):
    with pytest.raises(ValueError, match=r"^output_interval = 0.05 s is not a whole number of "
                                         r"steps of dt = 0.003 s.*use output_interval = 0.048 "
                                         r"or 0.051 s"):
        sb.simulate(SCENE, formulation, dt=dt, output_interval=0.05)


def test_output_every_still_works_and_says_what_replaces_it():
    with pytest.warns(FutureWarning, match=r"output_every .*use output_interval \(s\)"):
        old = sb.simulate(SCENE, "linear", dt=0.001, output_every=20)
    new = sb.simulate(SCENE, "linear", dt=0.001, output_interval=0.02)
    np.testing.assert_array_equal(old.u2_probe.values, new.u2_probe.values)
    with pytest.raises(ValueError, match="give output_interval .* or output_every"):
        sb.simulate(SCENE, "linear", output_interval=0.02, output_every=20)


def test_output_every_that_would_shrink_the_step_is_refused():
    """issue 25: output_every = 10**9 shortened the default step to 2e-9 s (hours)."""
    scene = sb.paper_example(1, t_end=2.0)
    ran = sb.simulate(scene, "proposed")
    dt_max = default_step("rk4", ran.attrs["omega_axial_max"], ran.attrs["omega_bending_max"])
    with warnings.catch_warnings(), pytest.raises(
            ValueError, match=r"^output_every = 1000000000 steps would shorten the default "
                              r"step .* to 2e-09 s.*use output_every <= (\d+)") as err:
        warnings.simplefilter("ignore", FutureWarning)
        sb.simulate(scene, "proposed", output_every=10**9)
    largest = int(str(err.value).split("<= ")[1].split(",")[0])
    # the largest stride named shortens the step by at most 2x: accepted (and one more is not)
    assert largest == int(2 * scene.t_end / dt_max)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FutureWarning)
        with pytest.raises(ValueError, match="would shorten"):
            sb.simulate(scene, "proposed", output_every=largest + 1, max_steps=1)
        with pytest.raises(ValueError, match="max_steps"):  # past the check: planned
            sb.simulate(scene, "proposed", output_every=largest, max_steps=1)


def test_auto_divides_the_interval_it_is_given_and_keeps_decisions_apart():
    sb.auto.clear_decisions()
    base = sb.simulate(SCENE, output_interval=0.01)
    other = sb.simulate(SCENE, output_interval=0.025)
    for ds, interval in ((base, 0.01), (other, 0.025)):
        dt = ds.attrs["dt"]
        # a ladder step: the interval times 1, 2 or 4, or divided by a whole number
        ratio = dt / interval if dt >= interval else interval / dt
        assert abs(ratio - round(ratio)) < 1e-9, (dt, interval)
        assert ds.attrs["output_interval"] == pytest.approx(max(dt, interval), rel=1e-12)
    assert other.attrs["decision_cached"] == 0  # its own interval's decision, not 10 ms's
    assert sb.simulate(SCENE).attrs["decision_cached"] == 1  # the default interval's decision
    with pytest.raises(ValueError, match=r"at least 2e\+06 integration steps.*max_steps"):
        sb.simulate(sb.paper_example(1, t_end=80_000.0), max_steps=10**6)  # auto honours it


# --- the sweep config -------------------------------------------------------------------------

def test_history_interval_is_output_interval_renamed():
    with pytest.warns(FutureWarning, match="history_interval is now called output_interval"):
        old = parse_config(dict(CONFIG, history_interval=0.05))
    new = parse_config(dict(CONFIG, output_interval=0.05))
    assert old == new and old.hash == new.hash and '"output_interval": 0.05' in new.to_json()
    assert parse_config(dict(CONFIG, output_interval=False)) == parse_config(CONFIG)
    with pytest.raises(ValueError, match="give output_interval or history_interval"):
        parse_config(dict(CONFIG, output_interval=0.05, history_interval=0.05))


@pytest.mark.parametrize("changes, message", [
    (dict(elements=8), r"^elements applies to formulation 'exact' only, not to the sweep's "
                       r"formulation 'proposed'"),
    (dict(tolerance=0.02), r"^tolerance applies to formulation 'auto' only"),
    (dict(formulations=["exact"], modes=[4, 4, 4, 4]), r"^modes applies to formulations"),
    (dict(formulations=["auto"], axial="condensed"), r"^axial applies to .*formulation 'auto'"),
    (dict(formulations=["auto"], specialize=True), r"^specialize applies to .*'auto'"),
    (dict(dt=0.003, output_interval=0.05), r"^output_interval = 0.05 s is not a whole number "
                                           r"of steps of dt = 0.003 s"),
    (dict(dt="fast"), r"^dt must be 'auto' or a finite number > 0 \(s\); got 'fast'"),
    (dict(constant_strain="yes"), r"^constant_strain must be true or false"),
])
def test_a_config_key_is_checked_by_its_row(changes, message):
    with pytest.raises(ValueError, match=message):
        parse_config(dict(CONFIG, **changes))


def test_a_key_at_its_default_passes_whatever_the_formulations():
    """TOML has no null and a canonical form writes every key: the defaults are "not given"."""
    exact = dict(CONFIG, formulations=["exact"])
    assert parse_config(dict(exact, integrator="rk4", dt="auto", modes=[2, 3, 2, 3],
                             constant_strain=True, axial="per_scene", specialize=False,
                             tolerance=0.01)) == parse_config(exact)
    cfg = parse_config(exact)
    assert parse_config(cfg.canonical()) == cfg


# --- sweep's own options and the CLI -------------------------------------------------------------

@pytest.fixture
def no_compute(monkeypatch):
    monkeypatch.setattr(SWEEP_MODULE, "_compute", lambda *a, **k: pytest.fail("computed"))


def test_scheduler_is_dasks_and_an_address_goes_to_address(no_compute):
    with pytest.raises(ValueError, match=r"^scheduler is how the local cluster runs .*looks like "
                                         r"the address of a dask scheduler: pass it as "
                                         r"address="):
        sb.sweep(CONFIG, scheduler="tcp://127.0.0.1:8786")
    with pytest.raises(ValueError, match=r"^scheduler must be one of 'auto', 'threads', "
                                         r"'processes'; got 'gpu'"):
        sb.sweep(CONFIG, scheduler="gpu")
    with pytest.raises(ValueError, match="client or address, not both"):
        sb.sweep(CONFIG, client=object(), address="tcp://127.0.0.1:8786")
    with pytest.warns(FutureWarning, match="executor is now called scheduler"), \
            pytest.raises(ValueError, match="give scheduler or executor"):
        sb.sweep(CONFIG, scheduler="threads", executor="threads")


class _Stop(Exception):
    pass


def test_executor_still_chooses_the_local_cluster(monkeypatch):
    seen = []

    def compute(plan, results, checkpoints, client, address, scheduler, *rest):
        seen.append(scheduler)
        raise _Stop

    monkeypatch.setattr(SWEEP_MODULE, "_compute", compute)
    with pytest.warns(FutureWarning, match="executor"), pytest.raises(_Stop):
        sb.sweep(CONFIG, executor="processes", progress=False)
    assert seen == ["processes"]


def _parse(*flags):
    return build_parser().parse_args(["simulate", "--example", "1", *flags])


def test_the_flags_are_the_tables():
    actions = {a.dest: a for a in build_parser()._subparsers._group_actions[0].choices[
        "simulate"]._actions}
    for name in SIMULATE_OPTIONS:
        row = rows(name)[0]
        if row.flags is None:
            assert name not in actions
            continue
        action = actions[name]
        assert action.option_strings == list(row.flag_names) and action.default is None
        # every row's names (the integrators of the modal models and of the elastica)
        assert action.choices is None or tuple(action.choices) == tuple(dict.fromkeys(
            c for r in rows(name) for c in (r.choices or ())))


def test_each_formulation_gets_the_flags_that_apply_to_it(monkeypatch, tmp_path):
    from sweepbeam.cli import _simulate

    calls = []

    def fake(scene, formulation, **options):
        calls.append((formulation, options))
        raise KeyboardInterrupt  # stop before writing: the calls are what is tested

    monkeypatch.setattr(_simulate, "simulate", fake)
    args = _parse("--formulation", "proposed", "--formulation", "exact", "--axial", "condensed",
                  "--elements", "8", "--max-steps", "1e9", "--out", str(tmp_path / "x.nc"))
    with pytest.raises(KeyboardInterrupt):
        _simulate.run(args)
    assert calls == [("proposed", dict(axial="condensed", max_steps=10**9))]
    options = _options.options_for_each(_options.given_flags(args, SIMULATE_OPTIONS),
                                        ["proposed", "exact"])
    assert options == {"proposed": dict(axial="condensed", max_steps=10**9),
                       "exact": dict(elements=8, max_steps=10**9)}


@pytest.mark.parametrize("flags, message", [
    (["--formulation", "proposed", "--formulation", "exact", "--tolerance", "0.02"],
     "--tolerance applies to --formulation auto only"),
    (["--elements", "8"], "--elements fix a model: they do not apply to --formulation auto"),
    (["--formulation", "exact", "--elements", "1"],
     "--elements: elements must be an integer in [2, 512]; got 1"),
    (["--formulation", "proposed", "--dt", "-1"], "--dt: dt must be a finite number > 0"),
])
def test_a_bad_flag_exits_2_naming_it(flags, message, tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["simulate", "--example", "1", *flags, "--out", str(tmp_path / "x.nc")])
    assert exit_.value.code == 2 and message in capsys.readouterr().err


def test_a_type_error_exits_2_too(monkeypatch, tmp_path, capsys):
    from sweepbeam.cli import _simulate

    def wrong_type(*args, **kwargs):
        raise TypeError("x must be a number; got 'y'")

    monkeypatch.setattr(_simulate, "simulate", wrong_type)
    with pytest.raises(SystemExit) as exit_:
        main(["simulate", "--example", "1", "--formulation", "proposed", "--out",
              str(tmp_path / "x.nc")])
    assert exit_.value.code == 2 and "x must be a number" in capsys.readouterr().err


def test_sweep_command_takes_scheduler_and_address(tmp_path, capsys, no_compute):
    config = tmp_path / "c.toml"
    config.write_text('support = "cantilever"\nformulations = ["proposed"]\nt_end = 1.0\n')
    for flags, message in ((["--scheduler", "tcp://h:8786"], "pass it as address= (--address"),
                           (["--address", "not an address"], "address must be the address")):
        with pytest.raises(SystemExit) as exit_:
            main(["sweep", str(config), "--out", str(tmp_path / "c.nc"), *flags])
        assert exit_.value.code == 2 and message in capsys.readouterr().err


def test_a_formulation_may_read_an_option_its_own_way(monkeypatch):
    """Rows of one name for disjoint formulations (as a coming model's single mode count):
    each formulation resolves and checks by its own row."""
    one_count = _options.Option("modes", ("proposed",), "one count",
                                check=lambda name, value: sb._validation.integer_in_range(
                                    name, value, 1, 9))
    by_name = {**_options._BY_NAME, "modes": [rows("modes")[0].__class__(
        **{**rows("modes")[0].__dict__, "applies": ("linear", "hdv", "naive")}), one_count]}
    monkeypatch.setattr(_options, "_BY_NAME", by_name)
    assert _options.resolve("proposed", dict(modes=3))["modes"] == 3
    assert _options.resolve("linear", dict(modes=(2, 3, 2, 3)))["modes"] == (2, 3, 2, 3)
    with pytest.raises(TypeError, match=r"^modes must be an integer in \[1, 9\]"):
        _options.resolve("proposed", dict(modes=(2, 3, 2, 3)))
    assert applies_of("modes") == ("linear", "hdv", "naive", "proposed")
    assert AUTO not in applies_of("modes")
    # on the command line: one flag, each formulation's row reads its values
    args = _parse("--modes", "3")
    given = _options.given_flags(args, SIMULATE_OPTIONS)
    assert _options.options_for_each(given, ["proposed"]) == {"proposed": dict(modes=3)}
    args = _parse("--modes", "2", "3", "2", "3")
    given = _options.given_flags(args, SIMULATE_OPTIONS)
    assert _options.options_for_each(given, ["linear"]) == {"linear": dict(modes=[2, 3, 2, 3])}
    with pytest.raises(ValueError, match="--modes takes one value for --formulation proposed"):
        _options.options_for_each(given, ["linear", "proposed"])
