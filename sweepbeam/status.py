"""The outcome of a scene, one integer code everywhere: kernels, datasets, classification.

A sweep (and ``simulate``) sets ``OK`` or ``DIVERGED``; :func:`sweepbeam.classify` refines a sweep
into ``INACCURATE``, ``UNSTABLE_STEP`` and ``UNVERIFIED``.  The kernels cannot import this module
(they import nothing from sweepbeam) and keep their own ``STATUS_OK`` and ``STATUS_DIVERGED``;
tests/test_schema.py checks that the two agree.
"""
from enum import IntEnum

import numpy as np


class Status(IntEnum):
    OK = 0
    DIVERGED = 1
    INACCURATE = 2
    UNSTABLE_STEP = 3
    UNVERIFIED = 4

    @property
    def meaning(self):
        """The CF flag meaning (and simulate's ``status`` attribute): ``"unstable_step"``."""
        return self.name.lower()


# In code order, so that STATUS_NAMES[code] is the meaning of a code.
STATUS_NAMES = tuple(status.meaning for status in Status)


def flag_attrs(names, dtype=np.int8):
    """CF flag attributes of an integer variable whose code i means ``names[i]``: the values
    have the variable's own type (CF 3.5), the meanings are blank-separated words."""
    return {"flag_values": np.arange(len(names), dtype=dtype), "flag_meanings": " ".join(names)}
