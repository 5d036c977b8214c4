"""Checkpoints of a sweep in progress: a folder next to the output, one small file per batch.

``OUT.nc.partial/manifest.json`` records the canonical config, its hash and the code that computed
the batches (sweepbeam version, kernel-source digest, Numba version: a kernel edit keeps the
version, and resuming across it would mix two codes' results);
``batch-START-STOP.npz`` holds the outputs of scenes START..STOP-1.  Every file is written to a
temporary name and renamed, so a kill -9 at any moment leaves only whole files (a stray ``.tmp``
is ignored and removed).  Resume reads the batches back and computes only the scenes none of them
covers, so the batch size may even change between runs.
"""
import glob
import json
import os
import shutil
import tempfile
import warnings

import numpy as np

from ._config import diff_configs
from .._version import code_changes, provenance

MANIFEST = "manifest.json"


def checkpoint_folder(out):
    return os.fspath(out) + ".partial"


def _write_atomically(folder, name, write):
    fd, tmp = tempfile.mkstemp(prefix=".", suffix=".tmp", dir=folder)
    try:
        with os.fdopen(fd, "wb") as f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, os.path.join(folder, name))
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise


class Checkpoints:
    def __init__(self, out, config):
        self.folder = checkpoint_folder(out)
        self.config = config

    def exists(self):
        return os.path.isdir(self.folder)

    def open(self):
        """Create the folder, or check that the one there belongs to this very config."""
        manifest = dict(config=self.config.canonical(), config_hash=self.config.hash,
                        n_scenes=self.config.n_scenes, **provenance())
        path = os.path.join(self.folder, MANIFEST)
        if os.path.exists(path):
            with open(path) as f:
                old = json.load(f)
            if old.get("config_hash") != self.config.hash:
                changes = "; ".join(diff_configs(old.get("config", {}), manifest["config"]))
                raise ValueError(
                    f"{self.folder} holds checkpoints of a different config (changed: "
                    f"{changes or 'unknown'}). Resuming would mix two sweeps: rerun with "
                    f"--restart (sweep(..., restart=True)) to discard them, or choose another "
                    f"output file")
            changed = code_changes(old, manifest)
            if changed:
                raise ValueError(
                    f"{self.folder} holds checkpoints computed by other code ({changed}); "
                    f"results could differ, so they are not mixed: rerun with --restart "
                    f"(sweep(..., restart=True)) to start over")
            return
        os.makedirs(self.folder, exist_ok=True)
        _write_atomically(self.folder, MANIFEST,
                          lambda f: f.write(json.dumps(manifest, indent=1).encode()))

    def save(self, out):
        """Checkpoint one finished batch (the dict that integrate_job returned)."""
        name = f"batch-{out['start']:010d}-{out['stop']:010d}.npz"
        _write_atomically(self.folder, name, lambda f: np.savez(f, **out))

    def load(self):
        """Every checkpointed batch, as the dicts that integrate_job returned."""
        for tmp in glob.glob(os.path.join(self.folder, ".*.tmp")):
            os.remove(tmp)  # left by a process killed mid-write
        for path in sorted(glob.glob(os.path.join(self.folder, "batch-*.npz"))):
            try:
                with np.load(path) as data:
                    out = {key: data[key] for key in data.files}
                out["start"], out["stop"] = int(out["start"]), int(out["stop"])
            except Exception as err:  # unreadable: recompute those scenes rather than fail
                warnings.warn(f"ignoring unreadable checkpoint {path}: {err}")
                continue
            yield out

    def remove(self):
        shutil.rmtree(self.folder, ignore_errors=True)
