"""Test-suite configuration: hypothesis runs without per-example deadlines.

The machine running the suite may be busy (two cores, planners in subprocesses), so wall-clock
deadlines per example would make property tests flaky without testing anything about multihier.
"""

from hypothesis import settings

settings.register_profile("multihier", deadline=None)
settings.load_profile("multihier")
