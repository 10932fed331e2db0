"""The viewer's curve panel: the exact periodic orbits of the model on screen computed from the page
over a range of one parameter (:func:`pendviz.periodic.periodic`, as ``pendviz periodic`` would),
handed to the orbit picker to walk and animate. One computation at a time; its progress, its
warnings and its refusals are said on the panel."""

from __future__ import annotations

import threading
from typing import Any

import numpy as np

from ..errors import InputError
from ..models import Model
from ._panel import _shown, number

ORBIT_BUDGET = 400
"""Most orbits a curve computed from the page asks for (its step); ``pendviz periodic`` has no such cap."""


class CurvePanel:
    """The GUI folder "Compute periodic orbits", bound to ``viewer`` (which shows the result with
    :meth:`pendviz.viewer.Viewer.show_curve`)."""

    def __init__(self, viewer: Any) -> None:
        self.viewer = viewer
        self.model_id = ""
        self._busy = threading.Lock()
        gui = viewer.server.gui
        with gui.add_folder("Compute periodic orbits", expand_by_default=False):
            self.vary = gui.add_dropdown("Vary", options=("",), initial_value="")
            self.start = gui.add_text("From", initial_value="")
            self.stop = gui.add_text("To", initial_value="")
            self.count = gui.add_slider("Orbits", min=10, max=ORBIT_BUDGET, step=10, initial_value=60,
                                        hint=f"about this many orbits across the range (its step); at most {ORBIT_BUDGET}")  # fmt: skip
            self.button = gui.add_button("Compute")
            self.status = gui.add_markdown("")
        self.vary.on_update(lambda _: self._default_range())
        self.button.on_click(lambda event: self._clicked(event.client))
        self.refresh(viewer.model)

    def refresh(self, model: Model) -> None:
        """The parameters of ``model`` to vary, the forcing frequency first, with a range about it
        (kept while the model stays the same: a re-run with other values keeps the range typed)."""
        from ..asymptotics import excitation_frequencies

        if model.id == self.model_id:
            return
        self.model_id = model.id
        names = tuple(model.parameters)
        first = next((f for f in excitation_frequencies(model) if f in model.parameters), names[0] if names else "")
        self.vary.options = (first, *(n for n in names if n != first)) if first else ("",)
        self.vary.value = first
        self._default_range()

    def _default_range(self) -> None:
        value = float(self.viewer.model.parameters.get(str(self.vary.value), 0.0))
        lo, hi = sorted((0.85 * value, 1.15 * value)) if value else (0.0, 1.0)
        self.start.value, self.stop.value = _shown(lo), _shown(hi)

    def request(self) -> tuple[Model, str, np.ndarray]:
        """The model, parameter and values asked for; :class:`InputError` naming a bad field."""
        model, vary = self.viewer.model, str(self.vary.value)
        if vary not in model.parameters:
            raise InputError(f"Vary={vary!r} is not a parameter of {model.id}; allowed: {', '.join(model.parameters)}")
        lo, hi = number("From", self.start.value), number("To", self.stop.value)
        if not lo < hi:
            raise InputError(f"From={lo:g}, To={hi:g}: allowed From < To")
        count = int(self.count.value)
        if not 2 <= count <= ORBIT_BUDGET:
            raise InputError(f"Orbits={count} is out of range; allowed: 2 to {ORBIT_BUDGET}")
        return model, vary, np.linspace(lo, hi, count)

    def _clicked(self, client: Any) -> None:
        try:
            model, vary, values = self.request()
        except InputError as e:
            self.viewer._notify(client, "Not computed", str(e))
            return
        if not self._busy.acquire(blocking=False):
            self.viewer._notify(client, "Not computed", "a curve is being computed; allowed: one at a time")
            return
        threading.Thread(target=self._compute, args=(client, model, vary, values), name="pendviz-curve",
                         daemon=True).start()  # fmt: skip

    def _compute(self, client: Any, model: Model, vary: str, values: np.ndarray) -> None:
        from ..periodic import periodic

        try:
            self.status.content = f"computing the periodic orbits for {vary} in [{values[0]:.6g}, {values[-1]:.6g}] …"
            say = lambda text: setattr(self.status, "content", f"computing: {text}")  # noqa: E731
            curve = periodic(model, vary, values, progress=say)
            if not curve.branches:
                raise InputError(f"no periodic orbit found for {vary} in [{values[0]:g}, {values[-1]:g}]")
            self.viewer.show_curve(curve.to_dict())
            orbits = sum(len(b.points) for b in curve.branches)
            said = f"{orbits} orbits on {len(curve.branches)} branch(es), {len(curve.bifurcations)} bifurcation(s)"
            self.status.content = said + "".join(f"  \n⚠ {w}" for w in curve.warnings)
            self.viewer.log(
                f"computed periodic orbits of {model.id} for {vary} in [{values[0]:g}, {values[-1]:g}]: {said}"
            )
        except InputError as e:
            self.status.content = ""
            self.viewer._notify(client, "Not computed", str(e))
        finally:
            self._busy.release()
