"""Bad sweep configs are refused before any computation, with the key and accepted range named."""
import os
import subprocess
import sys

import numpy as np
import pytest

import sweepbeam as sb
from sweepbeam.engine import parse_config, resolve_config

from sweepbeam.engine import _run as SWEEP_MODULE  # noqa: N812

GOOD = dict(support="cantilever", formulations=["proposed"], t_end=1.0,
            grid=dict(omega_s=[2.0], T_s=[1.0], L=[10.0]))


def with_(**changes):
    config = {**GOOD, "grid": dict(GOOD["grid"])}
    for key, value in changes.items():
        if key.startswith("grid_"):
            config["grid"][key[5:]] = value
        else:
            config[key] = value
    return config


BAD = [
    (with_(t_stop=3.0), "t_stop"),
    (with_(grid_omega=[1.0]), "omega"),
    (with_(grid_omega_s=[]), "grid.omega_s"),
    (with_(grid_L={"start": 20.0, "stop": 5.0, "num": 4}), "grid.L"),
    (with_(grid_L={"start": 5.0, "stop": 20.0, "num": 0}), "grid.L.num"),
    (with_(grid_L={"start": 5.0, "stop": 20.0}), "grid.L"),
    (with_(grid_L={"start": 5.0, "stop": 20.0, "num": 2, "step": 1.0}), "grid.L"),
    (with_(grid_L={"start": 5.0, "stop": 20.0, "step": -1.0}), "grid.L.step"),
    (with_(grid_L={"begin": 5.0, "stop": 20.0, "num": 2}), "begin"),
    (with_(grid_T_s=[-1.0, 5.0]), "grid.T_s"),
    (with_(grid_omega_s=[-2.0]), "grid.omega_s"),
    (with_(grid_L=[0.0, 10.0]), "grid.L"),
    (with_(grid_L=[10.0, 10.0]), "grid.L"),
    (with_(grid_omega_s=["fast"]), "grid.omega_s[0]"),
    (with_(formulations=["proposed", "abaqus"]), "formulations"),
    (with_(formulations=[]), "formulations"),
    (with_(formulations=["hdv", "hdv"]), "formulations"),
    (with_(support="clamped"), "support"),
    ({k: v for k, v in GOOD.items() if k != "support"}, "support"),
    (with_(integrator="euler"), "integrator"),
    (with_(modes=[2, 3, 1, 3]), "nu1"),
    (with_(modes=[2, 3, 2]), "modes"),
    (with_(modes=[0, 3, 2, 3]), "mu1"),
    (with_(dt="fast"), "dt"),
    (with_(dt=-1e-3), "dt"),
    (with_(t_end=0.0), "t_end"),
    (with_(history_interval=-0.1), "history_interval"),
    (with_(material={"E": -1.0}), "material.E"),
    (with_(material={"G": 2.6e10}), "G"),
    (with_(constant_strain="yes"), "constant_strain"),
    (with_(axial="static"), "axial"),
    (with_(specialize="yes"), "specialize"),
]


@pytest.mark.parametrize("config, key", BAD, ids=[key for _, key in BAD])
def test_bad_config_names_the_key_before_computing(config, key, monkeypatch):
    computed = []
    monkeypatch.setattr(SWEEP_MODULE, "_compute", lambda *a, **k: computed.append(a))
    with pytest.raises(ValueError) as err:
        sb.sweep(config)
    assert key in str(err.value)
    assert not computed


@pytest.mark.parametrize("option, value", [("executor", "gpu"), ("workers", 0),
                                           ("batch_size", 0)])
def test_bad_execution_options_are_named(option, value, monkeypatch):
    monkeypatch.setattr(SWEEP_MODULE, "_compute", lambda *a, **k: pytest.fail("computed"))
    with pytest.raises(ValueError, match=option):
        sb.sweep(GOOD, **{option: value})


def test_local_options_with_a_cluster_are_refused(monkeypatch):
    monkeypatch.setattr(SWEEP_MODULE, "_compute", lambda *a, **k: pytest.fail("computed"))
    with pytest.raises(ValueError, match="workers and scheduler"):
        sb.sweep(GOOD, address="tcp://127.0.0.1:8786", workers=2)


def test_ranges_resolve_to_their_values_and_equal_configs_hash_alike():
    cfg = parse_config(with_(grid_omega_s={"start": 1.0, "stop": 12.0, "num": 12},
                             grid_L={"start": 5.0, "stop": 20.0, "step": 5.0}, grid_T_s=0))
    assert cfg.omega_s == tuple(np.arange(1.0, 13.0)) and cfg.L == (5.0, 10.0, 15.0, 20.0)
    assert cfg.T_s == (0.0,)  # constant spin from t = 0 is a valid scene
    same = parse_config(with_(grid_omega_s=list(np.arange(1.0, 13.0)), grid_L=[5, 10, 15, 20],
                              grid_T_s=[0.0]))
    assert same.hash == cfg.hash
    assert parse_config(with_(t_end=2.0)).hash != parse_config(GOOD).hash
    # The dynamic axial model leaves the hash as it was before the key existed (it was the
    # default then); the per-scene default (sweepbeam.condensation) runs other models.
    dynamic = parse_config(with_(axial="dynamic")).hash
    assert len({dynamic, parse_config(with_(axial="condensed")).hash,
                parse_config(GOOD).hash}) == 3
    assert parse_config(with_(axial="per_scene")).hash == parse_config(GOOD).hash
    # Specialized kernels give the same bits: how a sweep runs, not what it gives.
    assert parse_config(with_(specialize=True)).hash == parse_config(GOOD).hash
    # Keyword settings and grid axes override the mapping.
    assert resolve_config(GOOD, omega_s=[3.0, 4.0], t_end=2.0).omega_s == (3.0, 4.0)


@pytest.mark.parametrize("name, support", [("cantilever", "cantilever"), ("pinned", "pinned")])
def test_the_shipped_configs_are_valid(name, support):
    path = os.path.join(os.path.dirname(__file__), "..", "sweeps", f"{name}.toml")
    cfg = resolve_config(path)
    assert cfg.support == support and set(cfg.formulations) == set(sb.FORMULATIONS)
    assert (cfg.omega_s[0], cfg.omega_s[-1], cfg.T_s[0], cfg.T_s[-1], cfg.L[0], cfg.L[-1]) == (
        1.0, 12.0, 5.0, 30.0, 5.0, 20.0)
    assert cfg.t_end > max(cfg.T_s)  # steady statistics for every scene


def test_cli_prints_the_error_without_a_traceback(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('support = "cantilever"\n[grid]\nomega_s = {start = 5, stop = 1, num = 3}\n')
    proc = subprocess.run([sys.executable, "-m", "sweepbeam.cli", "sweep", str(bad),
                           "--out", str(tmp_path / "bad.nc")], capture_output=True, text=True)
    assert proc.returncode == 2
    assert "grid.omega_s" in proc.stderr and "Traceback" not in proc.stderr
    assert not (tmp_path / "bad.nc.partial").exists()
    broken = tmp_path / "broken.toml"
    broken.write_text("support = \n")
    proc = subprocess.run([sys.executable, "-m", "sweepbeam.cli", "sweep", str(broken)],
                          capture_output=True, text=True)
    assert proc.returncode == 2 and "not valid TOML" in proc.stderr
