"""Limits that keep every integration finite in time and memory."""

MAX_STEPS = 50_000_000
"""Budget of steps of one adaptive run (DOP853, RK45, sections): a run that would take more (steps
collapsing towards the floor of 10 ulp of t, or a stiff model at a tight tolerance) ends as failed
at the step where it ran out, with what it computed. About a minute of compiled DOP853 on the
seed models. Raise it with ``max_steps=`` (``--max-steps``)."""


def out_of_steps(max_steps: int, t: float) -> str:
    """The message of a run that used up its step budget at ``t``."""
    return f"took {max_steps:,} steps by t = {t:.9g}, the step budget; allowed: raise max_steps (--max-steps)"


STEPS_PER_CALL = 20_000
"""Steps a compiled loop takes before it returns to Python (≈ 20 ms on the seed models), so that
Ctrl-C and the step budget act within a fraction of a second however small the steps."""


BLOWUP = 1e12
"""A state component beyond this magnitude counts as divergence."""
