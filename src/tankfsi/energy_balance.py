"""The energy balance over a run (docs/validation.md, "Energy balance"): a model's coupled run
with `tankfsi.energy.EnergyBalance` updated after every step (and once at the start), its
terms as histories. A module of its own: `energy` is imported by the remeshing the time loop
uses, so it cannot import the time loop."""

from __future__ import annotations

import numpy as np

from .energy import EnergyBalance
from .model import Model
from .timeloop import run_steps


def energy_history(model: Model) -> dict[str, np.ndarray]:
    """Every term of `EnergyBalance` (t, work, kinetic_fuel, ..., stored) after every step of
    the model's run to its case's `numerics.end_time`, J."""
    balance = EnergyBalance()

    def update(_info=None):
        balance.update(model, model.body_force(model.fuel.state.t))

    update()
    run_steps(model, model.case.numerics.end_time, [], update)
    return {k: np.array([row[k] for row in balance.history]) for k in balance.history[0]}


def balance_error(history: dict[str, np.ndarray]) -> tuple[float, float]:
    """The peak work (J) and the largest |stored - work| relative to it."""
    peak = float(history["work"].max())
    return peak, float(np.abs(history["stored"] - history["work"]).max() / peak)
