"""The viewer's control panel (viser GUI): playback, model, parameters and initial state with
re-run, display toggles, camera presets, the record button and the live plot."""

from __future__ import annotations

import threading
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import InputError
from ..models import Model, load_model, model_ids

if TYPE_CHECKING:
    from ._nodes import Nodes
    from ._timeline import Timeline


def number(label: str, text: Any) -> float:
    """The number typed into a field, in any float notation (``0.05``, ``1e-9``, ``-2.5E3``,
    ``0.000000001``, a Unicode minus); :class:`InputError` naming the field otherwise."""
    try:
        value = float(str(text).strip().replace("\u2212", "-"))
    except ValueError:
        value = float("nan")
    if not np.isfinite(value):
        raise InputError(f"{label}={text!r} is not a finite number; allowed: any float notation, e.g. 0.05, 1e-9")
    return value


def _shown(value: float) -> str:
    """A value as a field shows it: all its digits, no trailing noise (0.05, 1e-09)."""
    return format(float(value), ".15g")


class PanelMixin:
    """The GUI half of :class:`pendviz.viewer.Viewer`: builds the panel, keeps it in step with the
    current run and turns its events into the viewer's actions."""

    server: Any
    model: Model
    timeline: Timeline | None
    _nodes: Nodes | None
    asymptotic: bool
    replay: Any
    y0: Any
    playing: bool
    speed: float
    loop: bool
    time: float

    # the viewer's actions the panel calls
    def _start(self, model: Model, y0: Any) -> None: ...
    def rerun(self, values: dict[str, Any], state: dict[str, Any] | None = None) -> None: ...
    def render(self, time_: float) -> float | None: ...
    def _camera(self, client: Any, view: str) -> None: ...
    def _record(self, client: Any) -> None: ...
    def log(self, text: str) -> None: ...

    def _build_gui(self) -> None:
        self._add_controls(self.server.gui)
        self._bind_controls()

    def _add_controls(self, gui: Any) -> None:
        with gui.add_folder("Playback"):
            self.play_button = gui.add_button("Pause")
            self.speed_slider = gui.add_slider("Speed", min=0.1, max=10.0, step=0.1, initial_value=1.0)
            self.time_slider = gui.add_slider("Time", min=0.0, max=1.0, step=0.01, initial_value=0.0)
            self.loop_box = gui.add_checkbox("Loop", initial_value=True)
        with gui.add_folder("Model"):
            options = tuple(model_ids()) + (() if self.model.id in model_ids() else (self.model.id,))
            self.model_dropdown = gui.add_dropdown("Model", options=options, initial_value=self.model.id)
            self.about = gui.add_markdown("")
        with gui.add_folder("Show"):
            self.show_trails = gui.add_checkbox("Trails", initial_value=True)
            self.show_path = gui.add_checkbox("Pivot path", initial_value=True)
            self.show_loads = gui.add_checkbox("Excitation arrows", initial_value=True)
            self.show_ghost = gui.add_checkbox(
                "Asymptotic ghost",
                initial_value=self.asymptotic,
                hint="the multiple-scales approximation from the same initial state, as translucent bodies",
            )
            self.show_shadows = gui.add_checkbox(
                "Shadows",
                initial_value=False,
                hint="cast shadows: the depth they add costs a GPU-less browser about 20 times the frame time",
            )
        with gui.add_folder("Camera"):
            self.camera_buttons = gui.add_button_group("View", options=("front", "side", "top", "follow"))
        self.record_button = gui.add_button("Record to recordings/")
        # open, below the controls: the values a researcher changes first, never an empty-looking fold
        self.params_folder = gui.add_folder("Parameters", expand_by_default=True)
        self.param_inputs: dict[str, Any] = {}
        self.state_inputs: dict[str, Any] = {}
        self.rerun_button = None
        self.plot = None
        self._plot_overlay = False

    def _bind_controls(self) -> None:
        @self.play_button.on_click
        def _(_: Any) -> None:
            self.playing = not self.playing
            self.play_button.label = "Pause" if self.playing else "Play"

        @self.speed_slider.on_update
        def _(_: Any) -> None:
            self.speed = float(self.speed_slider.value)

        @self.loop_box.on_update
        def _(_: Any) -> None:
            self.loop = bool(self.loop_box.value)

        @self.time_slider.on_update
        def _(event: Any) -> None:
            if event.client is not None:  # a user scrubbing, not our own mirror of the time
                self.time = float(self.time_slider.value)
                self.render(self.time)

        @self.model_dropdown.on_update
        def _(event: Any) -> None:
            if self.model_dropdown.value != self.model.id and self.model_dropdown.value in model_ids():
                self.replay = None
                self._start(load_model(self.model_dropdown.value), None)

        for box in (self.show_trails, self.show_path, self.show_loads):
            box.on_update(lambda _: self._apply_toggles())

        @self.show_shadows.on_update
        def _(event: Any) -> None:
            self.server.scene.configure_default_lights(enabled=True, cast_shadow=bool(self.show_shadows.value))

        @self.show_ghost.on_update
        def _(event: Any) -> None:
            wanted = bool(self.show_ghost.value)
            if wanted and not self.asymptotic and self.replay is None:
                self.asymptotic = True
                self._start(self.model, self._current_y0())  # the ghost is computed with the run
            self._apply_toggles()

        @self.camera_buttons.on_click
        def _(event: Any) -> None:
            self._camera(event.client, self.camera_buttons.value)

        @self.record_button.on_click
        def _(event: Any) -> None:
            threading.Thread(target=self._record, args=(event.client,), daemon=True).start()

    def _current_y0(self) -> Any:
        y0 = self.model.default_initial_state()
        for name, h in self.state_inputs.items():
            y0[self.model.state_names.index(name)] = number(f"initial {name}", h.value)
        return y0

    def _apply_toggles(self) -> None:
        if self._nodes is None:
            return
        if not self.show_ghost.value:
            for g in self._nodes.ghosts:
                g.visible = False
        self._nodes.trail.visible = bool(self.show_trails.value)
        self._nodes.path.visible = bool(self.show_path.value)
        self._nodes.loads.visible = bool(self.show_loads.value) and bool(self.timeline and self.timeline.spec.loads)
        if not self.playing and self.timeline is not None:
            self.render(self.time)  # paused, nothing else redraws: a box ticked back shows at once

    def _refresh_gui(self) -> None:
        m = self.model
        gui = self.server.gui
        self.about.content = f"**{m.title}**  \n{m.description}  \n*{m.reference}*"
        self.model_dropdown.value = m.id
        self.time_slider.max = max(float(self.timeline.t_end if self.timeline else 1.0), 1e-3)
        self.time_slider.step = max(self.time_slider.max / 1000, 1e-4)
        for handle in list(self.param_inputs.values()) + list(self.state_inputs.values()):
            handle.remove()
        if self.rerun_button is not None:
            self.rerun_button.remove()
        self.param_inputs, self.state_inputs = {}, {}
        with self.params_folder:
            for name, info in m.parameter_info.items():
                h = gui.add_text(  # text, not a number field: any float notation (1e-9, 0.000000001) holds
                    name,
                    initial_value=_shown(m.parameters[name]),
                    hint=f"{info.description} [{info.unit}]; allowed {info.allowed()}; {info.provenance}",
                )
                h.on_update(self._validator(name))
                self.param_inputs[name] = h
            y0 = (
                m.default_initial_state()
                if self.replay is None and self.y0 is None
                else (self.replay.y[0] if self.replay is not None and len(self.replay) else m.default_initial_state())
            )
            for name, value in zip(m.state_names, y0):
                self.state_inputs[name] = gui.add_text(f"initial {name}", initial_value=_shown(value))
            self.rerun_button = gui.add_button("Re-run")
        self.rerun_button.on_click(self._on_rerun)
        self._rebuild_plot(m)

    def _rebuild_plot(self, m: Model) -> None:
        gui = self.server.gui
        if self.plot is not None:
            self.plot.remove()
        colors = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd")
        series = [{"label": "t"}] + [
            {"label": c, "stroke": color, "width": 1.5} for c, color in zip(m.coordinates, colors)
        ]
        self._plot_overlay = bool(self.asymptotic)
        if self._plot_overlay:
            series += [
                {"label": f"{c} (asymptotic)", "stroke": color, "width": 1.0, "dash": [6, 4]}
                for c, color in zip(m.coordinates, colors)
            ]
        width = len(series) - 1
        self.plot = gui.add_uplot(
            data=tuple(np.zeros(2) for _ in range(width + 1)),
            series=tuple(series),
            title="coordinates (last 10 time units)" + (", dashed: asymptotic" if self._plot_overlay else ""),
            aspect=1.6,
        )

    def _validator(self, name: str) -> Any:
        def check(event: Any) -> None:
            info = self.model.parameter_info[name]
            try:
                info.check(number(name, self.param_inputs[name].value))
            except InputError as e:
                self._notify(event.client, "Invalid value", str(e))

        return check

    def _notify(self, client: Any, title: str, body: str, refused: bool = True) -> None:
        """Tell ``client`` (None: every client) and the log; ``refused``: in red, as a refusal."""
        targets = [client] if client is not None else list(self.server.get_clients().values())
        for c in targets:
            c.add_notification(title, body, auto_close_seconds=8.0, color="red" if refused else "yellow")
        self.log(f"refused: {body}" if refused else body)

    def _on_rerun(self, event: Any) -> None:
        try:
            values = {k: number(k, h.value) for k, h in self.param_inputs.items()}
            state = {k: number(f"initial {k}", h.value) for k, h in self.state_inputs.items()}
            self.rerun(values, state)
        except (InputError, ValueError) as e:
            self._notify(event.client, "Not re-run", str(e))

    def _update_plot(self, t_now: float) -> None:
        if self.plot is None or self.timeline is None:
            return
        t, y = self.timeline.recent(t_now, 10.0)
        if len(t) < 2:
            return
        step = max(1, len(t) // 300)
        columns = [y[::step, i] for i in range(self.model.n)]
        if self._plot_overlay:
            g = self.timeline.recent_overlay(t_now, 10.0)
            if g is None or len(g) != len(t):
                g = np.full((len(t), self.model.n), np.nan)
            columns += [g[::step, i] for i in range(self.model.n)]
        self.plot.data = (t[::step], *columns)
