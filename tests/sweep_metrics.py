"""A ``[sweep].metrics`` function for the sweep tests: it raises for some samples, as a task that
fails on its worker would (a misoperation that rises in under 0.15 s is refused)."""

from __future__ import annotations

__all__ = ["refuses_fast_rise"]


def refuses_fast_rise(result, scenario) -> dict:
    from reproduction.run_metrics import case2_landing

    rise = scenario.parameters["dist.misRise"]
    if rise < 0.15:
        raise ValueError(f"misRise = {rise!r}: this test's metrics refuse it")
    return case2_landing(result, scenario)
