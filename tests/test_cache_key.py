"""The Numba disk cache of a kernel goes stale when any kernel source changes, not only its own.

Numba stamps a cached function with its own file's mtime and size; kernels/accelerate.py adds a
digest of every kernel source, because the compiled loops inline their neighbours.  Checked on
a copy of accelerate.py in a tiny package of its own (two small functions, compiled in well under
a second), each step in a fresh process so that only the disk cache carries over.
"""
import json
import os
import shutil
import subprocess
import sys
import textwrap

import pytest

import sweepbeam.kernels.accelerate as accelerate

HELPER = "from .accelerate import jit\n\n\n@jit(inline='always')\ndef offset():\n    return {}\n"
TINY = textwrap.dedent("""\
    from .accelerate import jit
    from .helper import offset


    @jit
    def shifted(x):
        return x + offset()
    """)
CHILD = textwrap.dedent("""\
    import json, sys
    sys.path.insert(0, sys.argv[1])
    from tinykernels.tiny import shifted
    value = shifted(1.0)
    stats = shifted.stats
    print(json.dumps(dict(value=value, hits=sum(stats.cache_hits.values()),
                          misses=sum(stats.cache_misses.values()))))
    """)


def _run(root, cache):
    env = {key: value for key, value in os.environ.items() if key != "NUMBA_CACHE_DIR"}
    if cache is not None:
        env["NUMBA_CACHE_DIR"] = str(cache)
    proc = subprocess.run([sys.executable, "-c", CHILD, str(root)], capture_output=True,
                          text=True, env=env, timeout=300)
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout.splitlines()[-1])


# Both places Numba keeps a cache: a folder of the user's choice, __pycache__ beside the sources.
@pytest.mark.parametrize("where", ["NUMBA_CACHE_DIR", "in-tree"])
def test_editing_a_neighbouring_kernel_recompiles(tmp_path, where):
    package = tmp_path / "tinykernels"
    package.mkdir()
    (package / "__init__.py").write_text("")
    shutil.copy(accelerate.__file__, package / "accelerate.py")
    (package / "helper.py").write_text(HELPER.format("1.0"))
    (package / "tiny.py").write_text(TINY)
    cache = tmp_path / "cache" if where == "NUMBA_CACHE_DIR" else None

    assert _run(tmp_path, cache) == dict(value=2.0, hits=0, misses=1)  # compiled, stored
    assert _run(tmp_path, cache) == dict(value=2.0, hits=1, misses=0)  # loaded: the cache works
    # tiny.py itself is untouched (Numba's own stamp still matches); its inlined helper changes.
    (package / "helper.py").write_text(HELPER.format("5.0"))
    assert _run(tmp_path, cache) == dict(value=6.0, hits=0, misses=1)
    assert _run(tmp_path, cache) == dict(value=6.0, hits=1, misses=0)
    if cache is None:
        assert list((package / "__pycache__").glob("tiny.shifted-*.nbi"))  # it was in-tree
