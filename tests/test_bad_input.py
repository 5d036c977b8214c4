"""Bad input, case by case: each is refused at the edge with a message that names the parameter
(or handled sensibly), never a traceback from inside, never a hang.

Every case is a line of code run against a small namespace (SETUP).  The cases that would run
for hours if their bound were lost run together in one subprocess with a timeout, which reports
each case as a JSON line (one Python start-up for all of them); the others run in this process.
None of them reaches a compiled kernel: they are refused before any integration starts (the
analysis cases read a small sweep that their fixture runs once; the cases that warn before a
long run replace the kernel by a raise).
"""
import json
import os
import re
import subprocess
import sys
import warnings

import numpy as np
import pytest
import xarray as xr

import sweepbeam as sb

SETUP = '''
import os
import sweepbeam as sb
from sweepbeam.cli import main

MATERIAL = dict(rho=1.2, E=7.0e10, A=4.0e-4, I=2.0e-7)


def beam(**kw):
    return sb.Beam(**{**MATERIAL, "L": 10.0, **kw})


def scene(t_end=20.0, omega_s=6.0, **kw):
    return sb.Scene(beam(**kw), "cantilever", sb.SpinUp(omega_s, 15.0), t_end)


def grid(**kw):
    return {"support": "cantilever", "formulations": ["proposed"], "t_end": 1.0, **kw}


def path(name):
    return os.path.join(TMP, name)


def make(name, content=None, folder=False):
    """A file (or folder) under the case's temporary folder; returns its path."""
    where = path(name)
    os.makedirs(os.path.dirname(where), exist_ok=True)
    if folder:
        os.makedirs(where, exist_ok=True)
    else:
        with open(where, "wb") as f:
            f.write(content or b"")
    return where
'''

RUNNER = '''
import contextlib, io, warnings


def outcome(code, namespace):
    """(kind, message): kind is 'TypeError' (a wrong type: sweepbeam's ParameterTypeError is
    also a ValueError, and is reported as the TypeError it is), 'ValueError', 'exit N' (the
    CLI's SystemExit), 'accepted', or the name of any other exception (which the user would
    see as a traceback)."""
    err = io.StringIO()
    try:
        with contextlib.redirect_stderr(err), warnings.catch_warnings():
            warnings.simplefilter("ignore")
            exec(code, namespace)
    except TypeError as e:
        return "TypeError", str(e)
    except ValueError as e:
        return "ValueError", str(e)
    except SystemExit as e:
        return f"exit {e.code}", err.getvalue()
    except Exception as e:  # noqa: BLE001 (what a user would meet as a traceback)
        return type(e).__name__, str(e)
    return "accepted", err.getvalue()
'''

# (id, code, pattern the message must match: it names the parameter)
# Unbounded work if a bound were lost: run in one subprocess with a timeout.
HANG_CASES = [
    ("simulate t_end 1e9", "sb.simulate(scene(t_end=1e9), 'proposed')", r"t_end = 1e\+09 s.*max_steps"),
    ("simulate dt 1e-12", "sb.simulate(scene(), 'proposed', dt=1e-12)", r"dt = 1e-12 s.*max_steps"),
    ("simulate dt 1e-300", "sb.simulate(scene(), 'proposed', dt=1e-300)", r"dt = 1e-300 s.*max_steps"),
    ("simulate L 1e-6", "sb.simulate(scene(L=1e-6), 'proposed')", r"dt = 2.09e-16 s, the default step.*L"),
    ("simulate Omega_s 1e12", "sb.simulate(scene(omega_s=1e12), 'proposed')",
     r"the default step.*omega_s.*max_steps"),
    ("simulate t_end 1e7 (memory)", "sb.simulate(scene(t_end=1e7), 'proposed')",
     r"history of t_end = 1e\+07 s.*GiB"),
    ("sweep range num 1e9", "sb.sweep(grid(grid={'omega_s': {'start': 1, 'stop': 12, "
     "'num': 10**9}}))", r"grid\.omega_s range has 1e\+09 values"),
    ("sweep range step 1e-12", "sb.sweep(grid(grid={'L': {'start': 1, 'stop': 12, "
     "'step': 1e-12}}))", r"grid\.L range has 1.1e\+13 values"),
    ("sweep 1e9-scene grid", "sb.sweep(grid(grid={'omega_s': list(range(1, 1001)), "
     "'T_s': list(range(1, 1001)), 'L': list(range(1, 1001))}))",
     r"grid has 1e\+09 scenes .*grid\.omega_s x grid\.T_s x grid\.L"),
    ("sweep t_end 1e9", "sb.sweep(grid(t_end=1e9))", r"t_end = 1e\+09 s.*max_steps"),
    ("sweep dt 1e-12", "sb.sweep(grid(dt=1e-12))", r"dt = 1e-12 s.*max_steps"),
    ("sweep L 1e-6", "sb.sweep(grid(grid={'L': 1e-6}))", r"L = 1e-06 m.*grid\.L.*max_steps"),
    ("sweep Omega_s 1e12", "sb.sweep(grid(grid={'omega_s': 1e12}))",
     r"omega_s = 1e\+12 rad/s.*max_steps"),
    ("sweep histories 1e9 samples", "sb.sweep(grid(t_end=1e7, history_interval=0.01), "
     "max_steps=10**15)", r"history_interval = 0.01 s.*GiB"),
    ("cli simulate t_end 1e9", "main(['simulate', '--example', '1', '--t-end', '1e9', "
     "'--formulation', 'proposed', "
     "'--out', path('x.nc')])", r"sweepbeam simulate: error: .*t_end = 1e\+09 s.*--max-steps"),
    # issue 25, item 5: a spin to 1e9 rad/s and a stride of 1e9 steps are refused before work
    ("simulate spin-up to 1e9 rad/s", "sb.simulate(scene(omega_s=1e9), 'proposed')",
     r"would take 6.08e\+10 integration steps .*omega_s.*max_steps"),
    ("simulate spin-up to 1e9 rad/s, auto", "sb.simulate(scene(omega_s=1e9))",
     r"would take [\d.]+e\+1\d integration steps .*max_steps"),
    ("simulate spin-up to 1e9 rad/s, exact", "sb.simulate(scene(omega_s=1e9), 'exact')",
     r"would take 8e\+11 integration steps .*max_steps"),
    ("simulate spin-up to 1e9 rad/s, newmark", "sb.simulate(scene(omega_s=1e9), 'proposed', "
     "integrator='newmark')", r"would take 8.46e\+11 integration steps"),
    ("simulate output_every 1e9", "sb.simulate(scene(), 'proposed', output_every=10**9)",
     r"^output_every = 1000000000 steps would shorten the default step .*use output_every <= "
     r"\d+, or output_interval"),
    ("simulate output_interval 1e-9", "sb.simulate(scene(), 'proposed', output_interval=1e-9)",
     r"history of t_end = 20 s every 1e-09 s .*GiB"),
    ("cli sweep dt 1e-12", "main(['sweep', make('dt.toml', b'support = \"cantilever\"\\n"
     "formulations = [\"proposed\"]\\ndt = 1e-12\\n'), '--out', path('dt.nc')])",
     r"sweepbeam sweep: error: .*dt = 1e-12 s"),
]

# Refused before any work: run here.
FAST_CASES = [
    ("Beam L 1e200", "beam(L=1e200)", r"EA / \(rho L\^2\) is out of the float range .*L = 1e\+200 m"),
    ("Beam rho 1e-320", "beam(rho=1e-320)", r"^rho must be a finite number > 0 \(kg/m\) in the normal"),
    ("Beam E 1e300 A 1e10", "beam(E=1e300, A=1e10)", r"EA is inf .*E = 1e\+300 Pa, A = 10000000000.0 m\^2"),
    ("Beam I 1e-300 E 1e-10", "beam(I=1e-300, E=1e-10)", r"EI is .* I = 1e-300"),
    ("ConstantSpin(False)", "sb.ConstantSpin(False)", r"^omega must be a finite number >= 0"),
    ("ConstantSpin(True)", "sb.ConstantSpin(True)", r"^omega must be a finite number >= 0"),
    ("SpinUp(True, 15)", "sb.SpinUp(True, 15.0)", r"^omega_s must be a finite number > 0"),
    ("simulate dt 5e-324", "sb.simulate(scene(), 'proposed', dt=5e-324)", r"^dt must be .* normal float"),
    ("simulate constant_strain 0", "sb.simulate(scene(), 'proposed', constant_strain=0)",
     r"^constant_strain must be True or False; got 0"),
    ("simulate constant_strain 'no'", "sb.simulate(scene(), 'proposed', constant_strain='no')",
     r"^constant_strain must be True or False; got 'no'"),
    ("simulate initial_state 'abc'", "sb.simulate(scene(), 'proposed', initial_state='abc')",
     r"^initial_state must be 10 finite numbers .*'abc'"),
    ("simulate initial_state [[1], 'x']", "sb.simulate(scene(), 'proposed', initial_state=[[1], 'x'])",
     r"^initial_state must be 10 finite numbers"),
    ("simulate dt 15 t_end 20", "sb.simulate(scene(), 'proposed', dt=15.0)",
     r"^t_end = 20.0 s is not a whole number of output intervals .*15.0 s.*t_end = 15 or 30 s"),
    ("simulate t_end 0.006", "sb.simulate(scene(t_end=0.006), 'proposed')",
     r"^t_end = 0.006 s is not a whole number .*use t_end = 0.01 s"),
    ("simulate t_end 0.004", "sb.simulate(scene(t_end=0.004), 'proposed')",
     r"^t_end = 0.004 s is shorter than one output interval"),
    ("simulate dt 100 t_end 20", "sb.simulate(scene(), 'proposed', dt=100.0)",
     r"^t_end = 20.0 s is shorter than one output interval"),
    ("simulate max_steps 'many'", "sb.simulate(scene(), 'proposed', max_steps='many')",
     r"^max_steps must be an integer"),
    ("sweep out 123", "sb.sweep(grid(), out=123)", r"^out must be a file path .*got 123"),
    ("sweep out ''", "sb.sweep(grid(), out='')", r"^out must be a file path; got an empty string"),
    ("sweep out a folder", "sb.sweep(grid(), out=make('d', folder=True))", r"^out = .*d' is a folder"),
    ("sweep out a folder, restart", "sb.sweep(grid(), out=make('d', folder=True), restart=True)",
     r"^out = .*d' is a folder"),
    ("sweep out under a file", "sb.sweep(grid(), out=os.path.join(make('f'), 'x.nc'))",
     r"^out = .*cannot be written: .*f' is a file, not a folder"),
    ("sweep out.partial a file", "make('p.nc.partial'); sb.sweep(grid(), out=path('p.nc'))",
     r"p\.nc\.partial exists and is not a folder"),
    ("sweep address 'not a url'", "sb.sweep(grid(), address='not a url')",
     r"^address must be the address of a dask scheduler.*'not a url'"),
    ("sweep address 'foo://h:1'", "sb.sweep(grid(), address='foo://h:1')",
     r"^address must be the address .*unknown address scheme"),
    ("sweep address 123", "sb.sweep(grid(), address=123)", r"^address must be the address"),
    ("sweep config a folder", "sb.sweep(make('cfg', folder=True))",
     r"^config file .*cfg' is a folder"),
    ("sweep binary TOML", "sb.sweep(make('bin.toml', bytes(range(256))))",
     r"^config file .*bin\.toml' is not valid TOML"),
    ("sweep corrupt manifest", "make('m.nc.partial/manifest.json', b'{not json');"
     "sb.sweep(grid(), out=path('m.nc'))",
     r"^checkpoint manifest .*m\.nc\.partial/manifest\.json cannot be read.*restart"),
    ("sweep locked output", "import socket; make('l.nc.lock', f'{os.getppid()} "
     "{socket.gethostname()}'.encode()); sb.sweep(grid(), out=path('l.nc'))",
     r"^out = .*l\.nc' is being written by another sweep \(pid \d+"),
    ("sweep max_steps 0", "sb.sweep(grid(), max_steps=0)", r"^max_steps must be an integer in \[1"),
    ("sweep progress 'yes'", "sb.sweep(grid(), progress='yes')", r"^progress must be True"),
    ("sweep dt 15 t_end 20", "sb.sweep(grid(dt=15.0, t_end=20.0))",
     r"^t_end = 20.0 s is not a whole number of output intervals"),
    ("sweep t_end 0.006", "sb.sweep(grid(t_end=0.006))", r"^t_end = 0.006 s is not a whole number"),
    ("sweep constant_strain 'no'", "sb.sweep(grid(constant_strain='no'))",
     r"^constant_strain must be true or false"),
    ("sweep L 1e200", "sb.sweep(grid(grid={'L': 1e200}))", r"out of the float range .*L = 1e\+200"),
    # issue 15: every scalar of a scene as a grid axis or a fixed [scene] value, and the flags
    ("sweep grid.tip_mass -1", "sb.sweep(grid(grid={'tip_mass': [0.0, -1.0]}))",
     r"^grid\.tip_mass = -1\.0: tip_mass must be a finite number >= 0 \(kg\)"),
    ("sweep grid.damping_ratio 1", "sb.sweep(grid(grid={'damping_ratio': [0.0, 1.0]}))",
     r"^grid\.damping_ratio = 1\.0: damping_ratio must be a finite number in \[0, 1\)"),
    ("sweep grid.hub_radius 'far'", "sb.sweep(grid(grid={'hub_radius': ['far']}))",
     r"^grid\.hub_radius\[0\] must be a number"),
    ("sweep scene.spin 'wobble'", "sb.sweep(grid(scene={'spin': 'wobble'}))",
     r"^scene\.spin must be one of 'spin_up', 'constant', 'slew', 'ripple', 'tabulated'"),
    ("sweep scene.bending 'edgewise'", "sb.sweep(grid(scene={'bending': 'edgewise'}))",
     r"^scene\.bending must be one of 'chordwise', 'flapwise'"),
    ("sweep unknown [scene] key", "sb.sweep(grid(scene={'tip': 1.0}))",
     r"^unknown key 'tip' in \[scene\]"),
    ("sweep grid.T_coast without a slew", "sb.sweep(grid(grid={'T_coast': [1.0]}))",
     r"^grid\.T_coast does not apply to spin = 'spin_up'"),
    ("sweep slew grid.T_s 0", "sb.sweep(grid(scene={'spin': 'slew'}, grid={'T_s': [0.0, 1.0]}))",
     r"^grid\.T_s = 0\.0: T_s must be a finite number > 0 \(s\)"),
    ("sweep scene.T_s -1", "sb.sweep(grid(scene={'T_s': -1.0}))",
     r"^scene\.T_s values must be >= 0 \(s\)"),
    ("sweep ripple amplitude 1.5", "sb.sweep(grid(scene={'spin': 'ripple'}, "
     "grid={'ripple_amplitude': [0.1, 1.5]}))",
     r"^grid\.ripple_amplitude = 1\.5: amplitude must be a finite number in \[0, 1\)"),
    ("sweep tabulated without a table", "sb.sweep(grid(scene={'spin': 'tabulated'}))",
     r"^scene\.spin_table is required with spin = 'tabulated'"),
    ("sweep spin_table missing", "sb.sweep(grid(scene={'spin': 'tabulated', "
     "'spin_table': path('none.csv')}))", r"^scene\.spin_table: spin table .*none\.csv"),
    ("sweep spin_table not increasing", "sb.sweep(grid(scene={'spin': 'tabulated', "
     "'spin_table': make('s.csv', b'0,0\\n1,1\\n1,2\\n2,2\\n')}))",
     r"^scene\.spin_table: times must be strictly increasing"),
    ("sweep spin_table without tabulated", "sb.sweep(grid(scene={'spin_table': 'x.csv'}))",
     r"^scene\.spin_table applies to spin = 'tabulated' only"),
    ("sweep tip_mass on a pinned beam", "sb.sweep({'support': 'pinned', 't_end': 1.0, "
     "'scene': {'tip_mass': 1.0}})", r"^scene\.tip_mass = 1\.0: tip_mass and tip_inertia need"),
    ("sweep base_az chordwise", "sb.sweep(grid(scene={'base_az': -9.81}))",
     r"^scene\.base_az = -9\.81: base\.az = -9\.81 m/s\^2 loads the beam along the spin axis"),
    ("sweep rho on the grid and fixed", "sb.sweep(grid(grid={'rho': [1.0]}, material={'rho': 1.2}))",
     r"^grid\.rho is also fixed"),
    ("sweep rho in material and scene", "sb.sweep(grid(scene={'rho': 1.0}, material={'rho': 1.2}))",
     r"^rho is given twice, as material\.rho and scene\.rho"),
    ("sweep dims not formulation first", "sb.sweep(grid(grid={'tip_mass': [0.0]}, "
     "dims=['tip_mass', 'formulation', 'omega_s', 'T_s', 'L']))", r"^dims must list formulation first"),
    ("sweep beam corner", "sb.sweep(grid(grid={'rho': [1.2, 1e-300], 'L': [10.0, 0.01]}))",
     r"^grid\.L x grid\.rho \(the beam's extremes\): the beam's EA / \(rho L\^2\)"),
    ("cli simulate --tip-mass -1", "main(['simulate', '--example', '1', '--tip-mass', '-1', "
     "'--out', path('t.nc')])",
     r"sweepbeam simulate: error: --tip-mass = -1\.0: tip_mass must be a finite number >= 0"),
    ("cli simulate --damping-ratio 2", "main(['simulate', '--example', '1', '--damping-ratio', "
     "'2', '--out', path('t.nc')])", r"error: --damping-ratio = 2\.0: damping_ratio must be"),
    ("cli simulate --t-coast without slew", "main(['simulate', '--example', '1', '--t-coast', "
     "'1', '--out', path('t.nc')])", r"error: --t-coast does not apply to --spin spin_up"),
    ("cli simulate --t-s with constant", "main(['simulate', '--example', '1', '--spin', "
     "'constant', '--t-s', '3', '--out', path('t.nc')])",
     r"error: --t-s does not apply to --spin constant"),
    ("cli simulate --spin tabulated alone", "main(['simulate', '--example', '1', '--spin', "
     "'tabulated', '--out', path('t.nc')])", r"error: --spin-table is required with --spin "
     r"tabulated"),
    ("cli simulate --spin-table missing", "main(['simulate', '--example', '1', '--spin', "
     "'tabulated', '--spin-table', path('none.csv'), '--out', path('t.nc')])",
     r"error: --spin-table: spin table .*none\.csv"),
    ("cli simulate --omega-s with a table", "main(['simulate', '--example', '1', '--spin', "
     "'tabulated', '--spin-table', 'x.csv', '--omega-s', '3', '--out', path('t.nc')])",
     r"error: --omega-s does not apply to --spin tabulated"),
    ("cli simulate --ripple-amplitude 2", "main(['simulate', '--example', '1', '--spin', "
     "'ripple', '--ripple-amplitude', '2', '--out', path('t.nc')])",
     r"error: --ripple-amplitude = 2\.0: amplitude must be a finite number in \[0, 1\)"),
    ("cli simulate --base-az chordwise", "main(['simulate', '--example', '1', '--base-az', "
     "'-9.81', '--out', path('t.nc')])", r"error: --base-az = -9\.81: base\.az = -9\.81"),
    ("cli simulate --tip-mass pinned", "main(['simulate', '--example', '2', '--tip-mass', "
     "'1', '--out', path('t.nc')])", r"error: --tip-mass = 1\.0: tip_mass and tip_inertia need"),
    ("cli simulate --t-s -1", "main(['simulate', '--example', '1', '--t-s', '-1', "
     "'--out', path('t.nc')])", r"error: --t-s must be a finite number >= 0 \(s\)"),
    ("cli sweep bad [scene]", "main(['sweep', make('sc.toml', b'support = \"cantilever\"\\n"
     "[scene]\\nspin = \"wobble\"\\n'), '--out', path('sc.nc')])",
     r"sweepbeam sweep: error: scene\.spin must be one of"),
    ("cli simulate --out a folder", "main(['simulate', '--example', '1', '--out', "
     "make('od', folder=True)])", r"sweepbeam simulate: error: --out = .*od' is a folder"),
    ("cli simulate --plot under a file", "main(['simulate', '--example', '1', '--out', "
     "path('ok.nc'), '--plot', os.path.join(make('pf'), 'p.png')])",
     r"sweepbeam simulate: error: --plot = .*is a file, not a folder"),
    ("cli simulate --out ''", "main(['simulate', '--example', '1', '--out', ''])",
     r"--out must be a file path; got an empty string"),
    ("cli sweep --max-steps abc", "main(['sweep', 'x.toml', '--max-steps', 'abc'])",
     r"argument --max-steps: must be a whole number"),
    ("cli sweep config folder", "main(['sweep', make('cd', folder=True)])",
     r"sweepbeam sweep: error: config file .*cd' is a folder"),
    ("cli plot not netCDF", "main(['plot', make('r.nc', b'x')])",
     r"sweepbeam plot: error: .*r\.nc cannot be read as netCDF"),
    # issue 25, item 3: a tip body the modal masses cannot carry, refused at Scene
    ("Scene tip_mass 1e300", "sb.Scene(beam(), 'cantilever', sb.SpinUp(6.0, 15.0), 1.0, tip_mass=1e300)",
     r"^tip_mass must be in \[0, 1.2e\+07\] kg for this beam, 1e\+06 times the beam's mass "
     r"rho L = 12 kg; got 1e\+300 kg"),
    ("Scene tip_inertia 1e300", "sb.Scene(beam(), 'cantilever', sb.SpinUp(6.0, 15.0), 1.0, "
     "tip_inertia=1e300)", r"^tip_inertia must be in \[0, 1.2e\+06\] kg m\^2 for this beam"),
    ("sweep grid.tip_mass 1e300", "sb.sweep(grid(grid={'tip_mass': [0.0, 1e300]}))",
     r"^grid\.tip_mass = 1e\+300: tip_mass must be in \[0, 1.2e\+07\] kg"),
    ("cli simulate --tip-mass 1e300", "main(['simulate', '--example', '1', '--tip-mass', "
     "'1e300', '--out', path('t.nc')])", r"error: --tip-mass = 1e\+300: tip_mass must be in"),
    # issue 25, item 1: every option honoured or refused by name
    ("exact integrator etdrk4", "sb.simulate(scene(t_end=0.1), 'exact', integrator='etdrk4')",
     r"^integrator applies to formulations 'linear', 'hdv', 'naive', 'proposed' and 'elastica' "
     r"only; got "
     r"integrator = 'etdrk4' with formulation 'exact'"),
    ("exact axial condensed", "sb.simulate(scene(t_end=0.1), 'exact', axial='condensed')",
     r"^axial applies to formulations .* only; got axial = 'condensed' with formulation 'exact'"),
    ("exact integrator typo", "sb.simulate(scene(t_end=0.1), 'exact', integrator='rk5')",
     r"^integrator applies to formulations .* only"),
    ("proposed integrator typo", "sb.simulate(scene(t_end=0.1), 'proposed', integrator='rk5')",
     r"^integrator must be one of 'rk4', 'newmark', 'etdrk4'; got 'rk5'"),
    ("auto integrator", "sb.simulate(scene(t_end=0.1), 'auto', integrator='rk4')",
     r"^integrator cannot be set with formulation='auto'"),
    ("sweep exact integrator etdrk4", "sb.sweep(grid(formulations=['exact'], integrator='etdrk4'))",
     r"^integrator applies to formulations .* only, not to the sweep's formulation 'exact'"),
    ("sweep exact axial condensed", "sb.sweep(grid(formulations=['exact'], axial='condensed'))",
     r"^axial applies to formulations .* only, not to the sweep's formulation 'exact'"),
    ("sweep integrator typo", "sb.sweep(grid(integrator='RK4'))",
     r"^integrator must be one of 'rk4', 'newmark', 'etdrk4'; got 'RK4'"),
    ("cli simulate exact --integrator", "main(['simulate', '--example', '1', '--formulation', "
     "'exact', '--integrator', 'etdrk4', '--out', path('e.nc')])",
     r"error: --integrator applies to --formulation linear, hdv, naive, proposed, elastica "
     r"only"),
]

# issue 25, item 8: an adversarial list of a new user's mistakes, surface by surface.  A wrong
# type is a TypeError (sweepbeam's ParameterTypeError, also a ValueError for old callers).
TYPE_CASES = [
    ("Scene beam a str", "sb.Scene('beam', 'cantilever', sb.SpinUp(6.0, 15.0), 20.0)",
     r"^beam must be a sweepbeam\.Beam; got 'beam'"),
    ("Scene spin a str", "sb.Scene(beam(), 'cantilever', 'spin', 20.0)",
     r"^spin must be SpinUp\(omega_s, T_s\), ConstantSpin\(omega\)"),
    ("Scene base a str", "sb.Scene(beam(), 'cantilever', sb.SpinUp(6.0, 15.0), 20.0, base='x')",
     r"^base must be a sweepbeam\.BaseAcceleration or None"),
    ("Scene tip_mass a str", "sb.Scene(beam(), 'cantilever', sb.SpinUp(6.0, 15.0), 20.0, tip_mass='1')",
     r"^tip_mass must be a finite number >= 0 \(kg\); got '1'"),
    ("TabulatedSpin a str in omega", "sb.TabulatedSpin([0, 1, 2, 3], [0, 1, 'x', 3])",
     r"^omega must be a sequence of finite numbers"),
    ("Beam L a str", "beam(L='10')", r"^L must be a finite number > 0 \(m\); got '10'"),
    ("simulate scene a str", "sb.simulate('scene', 'proposed')", r"^scene must be a sweepbeam\.Scene"),
    ("simulate formulation 3", "sb.simulate(scene(), 3)", r"^formulation must be one of 'linear'"),
    ("simulate modes a str", "sb.simulate(scene(), 'proposed', modes='abcd')",
     r"^modes must be \(mu1, mu2, nu1, nu2\)"),
    ("simulate exact elements '8'", "sb.simulate(scene(), 'exact', elements='8')",
     r"^elements must be an integer in \[2, 512\]; got '8'"),
    ("simulate auto tolerance 'x'", "sb.simulate(scene(), 'auto', tolerance='x')",
     r"^tolerance must be a finite number > 0; got 'x'"),
    ("sweep workers 2.5", "sb.sweep(grid(), workers=2.5)", r"^workers must be an integer in \[1, 4096\]"),
    ("sweep grid.omega_s a str", "sb.sweep(grid(grid={'omega_s': 'abc'}))",
     r"^grid\.omega_s must be a number; got 'abc'"),
    ("campbell beam 5", "sb.campbell(beam=5)", r"^beam must be a sweepbeam\.Beam or None"),
    ("campbell omega a str", "sb.campbell(omega='abc')",
     r"^omega must be a sequence of numbers \(rad/s\); got 'abc'"),
    ("critical_speeds lengths a str", "sb.critical_speeds(lengths='abc')",
     r"^lengths must be a sequence of numbers \(m\)"),
    ("critical_speeds material a str", "sb.critical_speeds(lengths=[10.0], material='x')",
     r"^material must be a mapping of rho, E, A, I"),
    ("trace_boundaries perturbation a str", "sb.trace_boundaries(grid(grid={'omega_s': [1.0, "
     "2.0]}), perturbation='a')", r"^perturbation must be a finite number >= 0 \(m\); got 'a'"),
    ("trace_boundaries config 123", "sb.trace_boundaries(123)",
     r"^config must be a TOML file path or a mapping; got 123"),
    ("classify a number", "sb.classify(123)",
     r"^result must be an xarray\.Dataset made by sweepbeam\.sweep or the path"),
    ("linearized_dynamics a number", "from sweepbeam.classify import linearized_dynamics; "
     "linearized_dynamics(123)", r"^result must be an xarray\.Dataset"),
]

FAST_CASES += [
    ("campbell support 'free'", "sb.campbell(support='free')",
     r"^support must be one of 'cantilever', 'pinned'; got 'free'"),
    ("critical_speeds search_up_to -1", "sb.critical_speeds(search_up_to=-1)",
     r"^search_up_to must be a finite number > 0"),
    ("trace_boundaries along 'x'", "sb.trace_boundaries(grid(), along='x')",
     r"^along must be one of 'omega_s', 'T_s', 'L'"),
    ("trace_boundaries status 'foo'", "sb.trace_boundaries(grid(), status='foo')",
     r"^status must be one of 'diverged', 'buckled', 'unstable'"),
    ("trace_boundaries resolution -1", "sb.trace_boundaries(grid(grid={'omega_s': [1.0, 2.0]}), "
     "resolution=-1)", r"^resolution must be a finite number > 0 \(rad/s\)"),
    ("trace_boundaries perturbation nan", "sb.trace_boundaries(grid(grid={'omega_s': [1.0, "
     "2.0]}), perturbation=float('nan'))", r"^perturbation must be a finite number >= 0"),
    ("trace_boundaries workers 0", "sb.trace_boundaries(grid(grid={'omega_s': [1.0, 2.0]}), "
     "workers=0)", r"^workers must be an integer in \[1, 4096\]"),
    ("trace_boundaries deflection -1", "sb.trace_boundaries(grid(grid={'omega_s': [1.0, 2.0]}), "
     "deflection=-1, status='buckled')", r"^deflection must be a finite number > 0 \(m\)"),
    ("simulate formulation 'Proposed'", "sb.simulate(scene(), 'Proposed')",
     r"^formulation must be one of .*got 'Proposed'"),
    ("simulate modes of two", "sb.simulate(scene(), 'proposed', modes=(2, 3))",
     r"^modes must be four integers"),
    ("simulate mu1 17", "sb.simulate(scene(), 'proposed', modes=(17, 3, 17, 3))",
     r"^mu1 must be an integer in \[1, 16\]; got 17"),
    ("simulate auto tolerance 0.9", "sb.simulate(scene(), 'auto', tolerance=0.9)",
     r"^tolerance must be a relative error in \[1e-06, 0\.5\]; got 0\.9"),
    ("simulate exact elements 1", "sb.simulate(scene(), 'exact', elements=1)",
     r"^elements must be an integer in \[2, 512\]; got 1"),
    ("simulate exact dt 1 s", "sb.simulate(scene(), 'exact', dt=1.0)",
     r"^dt must be in \(0, 0\.1408\] s for the exact beam of this scene"),
    ("simulate exact specialize", "sb.simulate(scene(), 'exact', specialize=True)",
     r"^specialize applies to formulations .* only; got specialize = True with formulation "
     r"'exact'"),
    ("simulate exact constant_strain", "sb.simulate(scene(), 'exact', constant_strain=False)",
     r"^constant_strain applies to formulations .* only"),
    ("simulate ripple at 1e12 rad/s", "sb.simulate(sb.Scene(beam(), 'cantilever', "
     "sb.Ripple(6.0, 0.1, 1e12), 1.0), 'proposed')",
     r"would take 2e\+13 integration steps .*the default step for the drive's frequency 2e\+12 "
     r"rad/s .*max_steps"),
    ("sweep formulations []", "sb.sweep(grid(formulations=[]))",
     r"^formulations must be a non-empty list"),
    ("sweep grid.omega_s repeated", "sb.sweep(grid(grid={'omega_s': [1.0, 1.0]}))",
     r"^grid\.omega_s has repeated values"),
    ("sweep grid.L nan", "sb.sweep(grid(grid={'L': [10.0, float('nan')]}))",
     r"^grid\.L\[1\] must be finite; got nan"),
    ("sweep elements with proposed", "sb.sweep(grid(elements=8))",
     r"^elements applies to formulation 'exact' only, not to the sweep's formulation 'proposed'"),
    ("sweep auto with a dt", "sb.sweep(grid(formulations=['auto'], dt=0.01))",
     r"^dt must be 'auto' when formulations include 'auto'"),
    ("cli boundary --out a folder", "main(['boundary', make('b.toml', b'support = "
     "\"cantilever\"\\nformulations = [\"proposed\"]\\nt_end = 0.5\\n[grid]\\nomega_s = [1.0, "
     "2.0]\\n'), '--out', make('bd', folder=True)])",
     r"sweepbeam boundary: error: --out = .*bd' is a folder"),
    ("cli boundary --out under a file", "main(['boundary', make('b.toml', b'support = "
     "\"cantilever\"\\nformulations = [\"proposed\"]\\nt_end = 0.5\\n[grid]\\nomega_s = [1.0, "
     "2.0]\\n'), '--out', os.path.join(make('bf'), 'x.nc')])",
     r"sweepbeam boundary: error: --out = .* is a file, not a folder"),
    ("cli boundary --resolution -1", "main(['boundary', make('b.toml', b'support = "
     "\"cantilever\"\\nformulations = [\"proposed\"]\\nt_end = 0.5\\n[grid]\\nomega_s = [1.0, "
     "2.0]\\n'), '--resolution', '-1', '--out', path('b.nc')])",
     r"sweepbeam boundary: error: resolution must be a finite number > 0"),
    ("cli plot a missing file", "main(['plot', path('nothere.nc')])",
     r"sweepbeam plot: error: RESULT .*nothere\.nc does not exist"),
    ("cli plot a folder", "main(['plot', make('d2', folder=True)])",
     r"sweepbeam plot: error: RESULT .*d2 is a folder"),
    ("classify a missing file", "sb.classify(path('none.nc'))",
     r"^result .*none\.nc does not exist"),
    ("classify a folder", "sb.classify(make('cd', folder=True))", r"^result .*cd is a folder"),
]

namespace_code = SETUP + RUNNER


def _namespace(tmp):
    ns = {"TMP": str(tmp)}
    exec(namespace_code, ns)
    return ns


@pytest.fixture(scope="module")
def hang_outcomes(tmp_path_factory):
    """All HANG_CASES in one subprocess; a case missing from its report hung or crashed it."""
    tmp = tmp_path_factory.mktemp("hang")
    script = namespace_code + '''
import json, sys
for name, code in json.loads(sys.argv[1]):
    kind, message = outcome(code, dict(globals()))
    print(json.dumps([name, kind, message]), flush=True)
'''
    cases = [(name, code) for name, code, _ in HANG_CASES]
    env = dict(os.environ, PYTHONWARNINGS="ignore")
    try:
        # Each case is refused in well under a second (the first imports dask: ~2 s); a
        # hang is hours, so a minute separates the two on a busy machine.
        proc = subprocess.run([sys.executable, "-c", f"TMP = {str(tmp)!r}\n" + script,
                               json.dumps(cases)], capture_output=True, text=True, timeout=120,
                              env=env)
        stdout, stderr = proc.stdout, proc.stderr
    except subprocess.TimeoutExpired as err:
        stdout = err.stdout.decode() if isinstance(err.stdout, bytes) else (err.stdout or "")
        stderr = "timed out"
    report = {}
    for line in stdout.splitlines():
        name, kind, message = json.loads(line)
        report[name] = (kind, message)
    return report, stderr


def _check(kind, message, pattern):
    assert kind in ("ValueError", "TypeError", "exit 2"), f"{kind}: {message}"
    assert "Traceback" not in message
    assert re.search(pattern, message, re.S), message


@pytest.mark.parametrize("name,code,pattern", HANG_CASES, ids=[c[0] for c in HANG_CASES])
def test_unbounded_work_is_refused(hang_outcomes, name, code, pattern):
    report, stderr = hang_outcomes
    assert name in report, f"the case hung or crashed the subprocess: {stderr[-2000:]}"
    _check(*report[name], pattern)


@pytest.mark.parametrize("name,code,pattern", FAST_CASES, ids=[c[0] for c in FAST_CASES])
def test_bad_input_is_refused_by_name(tmp_path, name, code, pattern):
    ns = _namespace(tmp_path)
    _check(*ns["outcome"](code, ns), pattern)


@pytest.mark.parametrize("name,code,pattern", TYPE_CASES, ids=[c[0] for c in TYPE_CASES])
def test_a_wrong_type_is_a_type_error_by_name(tmp_path, name, code, pattern):
    ns = _namespace(tmp_path)
    kind, message = ns["outcome"](code, ns)
    assert kind == "TypeError", f"{kind}: {message}"
    assert re.search(pattern, message, re.S), message


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """A small sweep's file and a simulate Dataset's file, for the analysis cases."""
    tmp = tmp_path_factory.mktemp("files")
    sweep, single = tmp / "sweep.nc", tmp / "simulate.nc"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sb.sweep({"support": "cantilever", "formulations": ["proposed"], "t_end": 0.1,
                  "grid": {"omega_s": [2.0, 3.0], "T_s": [0.0], "L": [10.0]}}, out=sweep,
                 progress=False)
    sb.simulate(sb.paper_example(1, t_end=0.1), "proposed").to_netcdf(single)
    return str(sweep), str(single)


# The analysis surface given the wrong things: (id, code, kind, pattern); SWEEP and SIM are a
# sweep's file and a simulate Dataset's.
ANALYSIS_CASES = [
    ("classify a simulate file", "sb.classify(SIM)", "ValueError",
     r"^result \(.*simulate\.nc\) is a simulate Dataset .*not a sweep"),
    ("classify peak_tolerance a str", "sb.classify(SWEEP, reference='proposed', "
     "peak_tolerance='0.1')", "TypeError", r"^peak_tolerance must be a number"),
    ("classify peak_tolerance -1", "sb.classify(SWEEP, reference='proposed', "
     "peak_tolerance=-1)", "ValueError", r"^peak_tolerance must be a finite number > 0"),
    ("classify rk4_limit a str", "sb.classify(SWEEP, reference='proposed', rk4_limit='3')",
     "TypeError", r"^rk4_limit must be a number"),
    ("classify reference 123", "sb.classify(SWEEP, reference=123)", "TypeError",
     r"^reference must be"),
    ("classify reference not in the sweep", "sb.classify(SWEEP, reference='linear')",
     "ValueError", r"linear"),
    ("classify reference a simulate file", "sb.classify(SWEEP, reference=SIM)", "ValueError",
     r"^reference \(.*simulate\.nc\) is a simulate Dataset"),
    ("classify dynamics 5", "sb.classify(SWEEP, reference='proposed', dynamics=5)",
     "TypeError", r"^dynamics must be None or the Dataset of linearized_dynamics"),
    ("cli plot --reference a simulate file", "main(['plot', SWEEP, '--reference', SIM, "
     "'--out', path('p')])", "exit 2",
     r"sweepbeam plot: error: --reference \(.*simulate\.nc\) is a simulate Dataset"),
    ("cli plot --peak-tolerance -1", "main(['plot', SWEEP, '--reference', 'proposed', "
     "'--peak-tolerance', '-1', '--out', path('p')])", "exit 2",
     r"error: --peak-tolerance must be a finite number > 0"),
    ("cli plot --out a folder", "main(['plot', SWEEP, '--reference', 'proposed', '--out', "
     "make('pd', folder=True)])", "exit 2", r"error: --out = .*pd' is a folder"),
    ("cli plot --select bad", "main(['plot', SWEEP, '--select', 'tip_mass', '--out', "
     "path('p')])", "exit 2", r"error: --select must be DIM=VALUE"),
]


@pytest.mark.parametrize("name,code,kind,pattern", ANALYSIS_CASES,
                         ids=[c[0] for c in ANALYSIS_CASES])
def test_the_analysis_surface_refuses_by_name(tmp_path, files, name, code, kind, pattern):
    ns = _namespace(tmp_path)
    ns["SWEEP"], ns["SIM"] = files
    got, message = ns["outcome"](code, ns)
    assert got == kind, f"{got}: {message}"
    assert "Traceback" not in message
    assert re.search(pattern, message, re.S), message


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_read_only_output_folder_is_refused_before_computing(tmp_path):
    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(0o555)
    try:
        with pytest.raises(ValueError, match=r"out = .* cannot be written: folder .* is not writable"):
            sb.sweep({"support": "cantilever", "formulations": ["proposed"], "t_end": 1.0},
                     out=folder / "x.nc")
    finally:
        folder.chmod(0o755)


def test_max_steps_override_lets_a_long_run_through():
    """The limit is a guard, not a cap: max_steps above the count lets the run be planned (it
    is then refused by the next bound, memory, which no override lifts)."""
    scene = sb.paper_example(1, t_end=1e8)  # 1.7e11 steps of 0.59 ms
    with pytest.raises(ValueError, match="GiB"):
        sb.simulate(scene, "proposed", axial="dynamic", output_every=1, max_steps=10**12)
    with pytest.raises(ValueError, match="max_steps"):
        sb.simulate(scene, "proposed", axial="dynamic", output_every=1)


def test_stale_temporaries_of_the_same_output_are_removed(tmp_path):
    """A kill -9 during the final write leaves .NAME.tmp-PID-*.nc: the next write of NAME
    removes it once PID is gone, and leaves a live writer's and other outputs' alone."""
    from sweepbeam.netcdf import write_netcdf

    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    stale = tmp_path / f".x.nc.tmp-{dead.pid}-abc.nc"
    live = tmp_path / f".x.nc.tmp-{os.getppid()}-def.nc"
    other = tmp_path / f".y.nc.tmp-{dead.pid}-ghi.nc"
    for path in (stale, live, other):
        path.write_bytes(b"half a file")
    write_netcdf(xr.Dataset({"a": ("t", np.arange(3.0))}), tmp_path / "x.nc")
    assert not stale.exists() and live.exists() and other.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        [live.name, other.name, "x.nc"])


def test_output_lock_names_the_pid_and_takes_over_a_dead_one(tmp_path):
    import socket
    from sweepbeam.engine import output_lock

    out = str(tmp_path / "s.nc")
    lock = tmp_path / "s.nc.lock"
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    lock.write_text(f"{dead.pid} {socket.gethostname()}\n")
    with output_lock(out):
        assert lock.read_text().split() == [str(os.getpid()), socket.gethostname()]
        with pytest.raises(ValueError, match=rf"being written by another sweep \(pid "
                                             rf"{os.getpid()}"):
            with output_lock(out):
                pass
    assert not lock.exists()
    with output_lock(str(tmp_path / "new" / "s.nc")):  # the output's folder is made for it
        assert (tmp_path / "new" / "s.nc.lock").exists()


def test_plan_warns_of_late_spin_up_and_of_rk4_steps_past_the_limit():
    from sweepbeam.engine import resolve_config
    from sweepbeam.engine._plan import ScenePlan

    plan = ScenePlan(resolve_config({"support": "cantilever", "formulations": ["proposed"],
                                     "t_end": 4.0, "dt": 0.01, "axial": "dynamic",
                                     "grid": {"T_s": [2.0, 5.0, 8.0], "L": [10.0]}}))
    late, step = plan.warnings()
    assert late.startswith("T_s = 5, 8 s > t_end = 4 s") and "steady_mean" in late
    # dt * omega_max = 0.01 s * 2280 rad/s, the upper estimate of the second axial frequency
    # of the 10 m cantilever (2277 rad/s, docs/model.md).
    assert "past RK4's stability limit" in step and "up to 22.8" in step
    assert "3 of 3 scenes" in step
    assert ScenePlan(resolve_config({"support": "cantilever", "formulations": ["proposed"],
                                     "t_end": 20.0})).warnings() == []


def test_rk4_past_its_step_limit_warns_and_marks_unstable_step():
    """The issue's case (example 2, dt = 10 ms): dt * omega_max = 15, far past 2.785."""
    with pytest.warns(RuntimeWarning, match=r"dt \* omega_max = 15.2 > 2.785"):
        ds = sb.simulate(sb.paper_example(2, t_end=2.0), "proposed", axial="dynamic", dt=0.01)
    assert ds.attrs["status"] == "unstable_step"
    # Newmark is not step-limited: the same step runs without a warning.
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert sb.simulate(sb.paper_example(2, t_end=2.0), "proposed", integrator="newmark",
                           dt=0.01).attrs["status"] == "ok"


def test_a_whole_number_of_intervals_is_accepted_to_round_off():
    """t_end = 0.3 s at 10 ms is 29.999999999999996 intervals in floats: it is whole."""
    ds = sb.simulate(sb.paper_example(1, t_end=0.3), "proposed", axial="condensed")
    assert ds.sizes["time"] == 31 and ds.attrs["t_end"] == pytest.approx(0.3, rel=1e-12)


def test_the_runner_sees_a_traceback_for_what_it_is(tmp_path):
    """The suite's own check: an exception other than ValueError would not pass as refused."""
    ns = _namespace(tmp_path)
    assert ns["outcome"]("1 / 0", ns)[0] == "ZeroDivisionError"
    assert ns["outcome"]("sb.ConstantSpin(0.0)", ns)[0] == "accepted"
    with pytest.raises(AssertionError):
        _check(*ns["outcome"]("1 / 0", ns), ".*")


def test_an_unwritable_folder_is_refused_even_for_root(tmp_path, monkeypatch):
    """Root writes into a chmod 555 folder, so the check makes a trial file; a folder where that
    fails (a read-only mount) is refused by name before any work."""
    import tempfile
    from sweepbeam import _validation

    def read_only(*args, **kwargs):
        raise PermissionError(13, "Read-only file system")

    monkeypatch.setattr(tempfile, "TemporaryFile", read_only)
    with pytest.raises(ValueError, match=r"^out = .*x\.nc' cannot be written: folder .* is not "
                                         r"writable \(Read-only file system\)"):
        _validation.output_path("out", tmp_path / "x.nc")
    with pytest.raises(ValueError, match=r"^out = .*not writable"):  # missing folders: the first
        _validation.output_path("out", tmp_path / "new" / "x.nc")     # existing one is tried


# --- issue 25: options honoured or refused, attrs of what ran -------------------------------

@pytest.mark.parametrize("formulations,integrator,modes,run_settings", [
    (["auto"], None, None, "auto ran each scene's choice"),
    (["exact"], "generalized_alpha", None, "exact ran the exact beam"),
    (["auto", "proposed"], "rk4", [2, 3, 2, 3], "those of proposed; auto ran"),
    (["proposed"], "rk4", [2, 3, 2, 3], None),
])
def test_a_sweeps_attrs_record_what_ran(formulations, integrator, modes, run_settings):
    """An auto or exact row did not run the config's modal integrator and modes: the attrs say
    so rather than record them (issue 25: an auto sweep recorded integrator 'rk4')."""
    ds = sb.sweep({"support": "cantilever", "formulations": formulations, "t_end": 0.1,
                   "grid": {"omega_s": [2.0], "T_s": [0.0], "L": [10.0]}}, progress=False)
    assert ds.attrs.get("integrator") == integrator
    assert (None if "modes" not in ds.attrs else list(ds.attrs["modes"])) == modes
    if run_settings is None:
        assert "run_settings" not in ds.attrs
    else:
        assert run_settings in ds.attrs["run_settings"]
    if "exact" in formulations:
        assert ds.attrs["elements"] == 16


def test_auto_honours_max_steps_in_every_run_of_its_decision():
    """The ladder's top takes 50 steps here (t_end / 0.04 s), within max_steps = 100, but the
    decision runs this 3 m beam at 10 ms (200 steps): max_steps bounds each of its runs, as it
    bounds a fixed formulation's (issue 25: it was checked against the ladder and then ignored)."""
    scene = sb.Scene(sb.Beam(1.2, 7e10, 4e-4, 2e-7, 3.0), "cantilever", sb.SpinUp(6.0, 1.0), 2.0)
    sb.auto.clear_decisions()
    with pytest.raises(ValueError, match=r"would take \d+ integration steps .* more than "
                                         r"max_steps = 100"):
        sb.simulate(scene, "auto", max_steps=100)


@pytest.mark.parametrize("body", ["tip_mass", "tip_inertia"])
def test_the_tip_body_bound_keeps_the_modal_masses_well_conditioned(body):
    """At the bound, with the most modes a run may have, the modal masses' condition numbers
    are within MAX_MASS_CONDITION (the bound's derivation, sweepbeam/scenes.py), and a step
    past it would leave that; the bound is where the comment says, not an arbitrary cut."""
    from sweepbeam.body import Body, inertia_and_loads
    from sweepbeam.integrals import modal_integrals
    from sweepbeam.scenes import (MAX_MASS_CONDITION, MAX_MODES, MAX_TIP_INERTIA_RATIO,
                                  MAX_TIP_MASS_RATIO)

    ints = modal_integrals("cantilever", MAX_MODES, MAX_MODES, MAX_MODES, MAX_MODES, True, 0.0)

    def condition(ratio):
        mu, j = (ratio, 0.0) if body == "tip_mass" else (0.0, ratio)
        m11, m22, *_ = inertia_and_loads(ints, Body(0.0, mu, j, 0.0, "chordwise"))
        return max(np.linalg.cond(m11), np.linalg.cond(m22))

    bound = MAX_TIP_MASS_RATIO if body == "tip_mass" else MAX_TIP_INERTIA_RATIO
    assert condition(bound) <= MAX_MASS_CONDITION
    # within a factor 100 of the limit: the bound is not far more cautious than it says
    assert condition(100 * bound) > MAX_MASS_CONDITION


class _Ran(Exception):
    """Raised in place of the integration: what was said before it is what is tested."""


@pytest.mark.parametrize("formulation,kernel", [("proposed", "sweepbeam.modal.integrate_batch"),
                                                ("exact", "sweepbeam.exact.integrate_exact")])
def test_a_long_run_says_its_steps_and_time_before_it_starts(monkeypatch, formulation, kernel):
    """A spin-up to 3e8 rad/s is within the step budget (1.8e10 of 2e10 steps) and would run for
    an hour: the warning comes before the integration (replaced here by a raise), at the
    caller's line, with the steps and the predicted time."""
    def ran(*args, **kwargs):
        raise _Ran

    monkeypatch.setattr(kernel, ran)
    omega_s, t_end = (3e8, 20.0) if formulation == "proposed" else (1e7, 20.0)
    scene = sb.Scene(sb.Beam(1.2, 7e10, 4e-4, 2e-7, 10.0), "cantilever",
                     sb.SpinUp(omega_s, 15.0), t_end)
    with pytest.warns(RuntimeWarning, match=r"this simulation will take [\d.e+]+ integration "
                                            r"steps .*about [\d.]+ (min|h|days) on one core") as w:
        with pytest.raises(_Ran):
            sb.simulate(scene, formulation)
    assert any(r.filename == __file__ for r in w)
    # the paper's example, a second's run, says nothing
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        with pytest.raises(_Ran):
            sb.simulate(sb.paper_example(1), formulation)


@pytest.mark.parametrize("formulation", ["proposed", "exact"])
def test_an_output_interval_that_shrinks_the_step_warns_with_the_intervals_that_do_not(
        formulation):
    with pytest.warns(RuntimeWarning, match=r"output_interval = 1e-05 s shortens the default "
                                            r"step dt = [\d.e-]+ s [\d.e+]+x, to 1e-05 s.*"
                                            r"output_interval >= [\d.e-]+ s shortens it 2x at "
                                            r"most, a multiple of [\d.e-]+ s not at all"):
        ds = sb.simulate(sb.paper_example(1, t_end=0.01), formulation, output_interval=1e-5)
    assert ds.attrs["dt"] == pytest.approx(1e-5)
    with warnings.catch_warnings():  # an interval above half the step: shortened 2x at most
        warnings.simplefilter("error", RuntimeWarning)
        sb.simulate(sb.paper_example(1, t_end=0.01), formulation, output_interval=0.01)


def test_plot_and_classify_read_a_sweep_that_fixes_L_in_its_scene_table(tmp_path):
    """Issue 25, item 7, as a new user tries it: L fixed in [scene] (no L dim), an auto row
    beside a fixed one; classify judges it and plot draws it, without a hint about tip_mass."""
    from sweepbeam.cli import main

    out = tmp_path / "fixed.nc"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sb.sweep({"support": "cantilever", "formulations": ["auto", "proposed"], "t_end": 0.2,
                  "scene": {"L": 10.0}, "grid": {"omega_s": [2.0, 3.0], "T_s": [0.0]}},
                 out=out, progress=False)
        classified = sb.classify(out, reference="proposed")
        assert "L" not in classified.status.dims
        assert set(np.unique(classified.status.values)) <= {sb.Status.OK, sb.Status.INACCURATE}
        assert main(["plot", str(out), "--reference", "proposed", "--out",
                     str(tmp_path / "map")]) in (0, None)
    assert list(tmp_path.glob("map*.png"))


def test_a_long_sweep_says_its_steps_and_time_before_it_starts():
    """4e10 steps fit max_steps if raised, and would take hours: the plan says so (the sweep
    warns before any work; its progress shows the rest); the paper's sweep says nothing."""
    from sweepbeam.engine import resolve_config
    from sweepbeam.engine._plan import ScenePlan

    long = ScenePlan(resolve_config({"support": "cantilever", "formulations": ["proposed"],
                                     "t_end": 20000.0,
                                     "grid": {"omega_s": [float(w) for w in range(1, 21)],
                                              "T_s": [1.0], "L": [5.0, 10.0]}}),
                     max_steps=10**12, threads=2)
    said = [m for m in long.warnings() if m.startswith("this sweep will take")]
    assert len(said) == 1 and re.search(r"take [\d.]+e\+09 integration steps .*about [\d.]+ min on "
                                        r"2 core", said[0]), said
    short = ScenePlan(resolve_config({"support": "cantilever", "formulations": ["proposed"],
                                      "t_end": 20.0}), threads=2)
    assert not [m for m in short.warnings() if m.startswith("this sweep will take")]
