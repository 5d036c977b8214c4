"""The decisions auto has made, by decision key (sweepbeam/auto/_numbers.decision_key).

A :class:`DecisionCache` is an explicit object: a sweep makes its own (so that its results
depend on its config only, not on what the process decided before) and passes it down;
``simulate`` uses the process's, :data:`PROCESS_DECISIONS`.  Entries are written whole, one key
at a time, so threads that decide different keys may share one."""


class DecisionCache:
    def __init__(self):
        self._decisions = {}

    def get(self, key):
        """The decision stored under ``key``, or None."""
        return self._decisions.get(key)

    def __setitem__(self, key, decision):
        self._decisions[key] = decision

    def __getitem__(self, key):
        return self._decisions[key]

    def __len__(self):
        return len(self._decisions)

    def items(self):
        return self._decisions.items()

    def clear(self):
        self._decisions.clear()


PROCESS_DECISIONS = DecisionCache()
