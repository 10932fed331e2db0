"""The viser app: the shared scene animated in the browser, with playback, parameters, plots and
recording. Geometry comes from :mod:`pendviz.scene`; the simulation from :mod:`pendviz.solve`."""

from __future__ import annotations

import math
import socket
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from ..models import Model, load_model, models
from ..scene import GHOST_ALPHA, build_scene, damper_segments, ghost_color, ghost_path, helix, plane_rectangle
from ._timeline import Timeline, fill, from_arrays

FPS = 30.0
LOCAL_HOSTS = ("127.0.0.1", "localhost", "::1")


def wxyz(xyzw: np.ndarray) -> tuple[float, float, float, float]:
    """Rerun/scene quaternion (x, y, z, w) → viser's (w, x, y, z)."""
    x, y, z, w = (float(v) for v in xyzw)
    return (w, x, y, z)


def check_port(host: str, port: int) -> None:
    """Raise :class:`InputError` if ``port`` on ``host`` cannot be bound."""
    if port == 0:
        return
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    with socket.socket(family, socket.SOCK_STREAM) as s:
        try:
            s.bind((host, port))
        except OSError:
            raise InputError(
                f"port {port} on {host} is in use; choose another with --port (0 picks a free one)"
            ) from None


@dataclass
class _Nodes:
    plane: Any
    pivot: Any
    bodies: list[Any]
    springs: list[Any]
    trail: Any
    loads: Any
    path: Any
    dampers: list[Any]
    ghosts: list[Any]


class Viewer:
    """A running viewer. ``model`` is animated from its default (or ``y0``) state over
    [0, ``t_end``]; with ``replay`` (a Trajectory) the recorded samples are played instead. With
    ``asymptotic``, the multiple-scales approximation is shown as a translucent ghost (a replay
    shows the overlay it recorded)."""

    def __init__(
        self,
        model: Model,
        *,
        host: str = "127.0.0.1",
        port: int = 8080,
        t_end: float | None = None,
        y0: Any = None,
        replay: Any = None,
        log: Any = None,
        asymptotic: bool = False,
    ) -> None:
        import viser

        check_port(host, port)
        self.log = log or (lambda text: print(text, flush=True))
        self.server = viser.ViserServer(host=host, port=port, verbose=False)
        self.server.scene.set_up_direction("+z")
        self.host = host
        self.model = model
        self.t_end_option = t_end
        self.y0 = y0
        self.replay = replay
        self.asymptotic = asymptotic
        self.playing = True
        self.speed = 1.0
        self.loop = True
        self.time = 0.0
        self.generation = 0
        self.runs = 0
        self.timeline: Timeline | None = None
        self._nodes: _Nodes | None = None
        self._stop = threading.Event()
        self._follow: set[int] = set()
        self._last_plot = 0.0
        self._render_lock = threading.Lock()
        self._build_gui()
        self._start(model, y0)
        self.server.on_client_connect(lambda client: self._camera(client, "front"))
        self._thread = threading.Thread(target=self._play_loop, name="pendviz-playback", daemon=True)
        self._thread.start()

    # --- properties ---------------------------------------------------------------------
    @property
    def port(self) -> int:
        return int(self.server.get_port())

    @property
    def url(self) -> str:
        return f"http://{self.host}:{self.port}"

    # --- runs -----------------------------------------------------------------------------
    def _start(self, model: Model, y0: Any) -> None:
        from ..record import default_t_end

        self.generation += 1
        generation = self.generation
        self.model = model
        worker = None
        if self.replay is not None:
            run = self.replay
            spec = build_scene(model, t_end=float(run.t[-1]) if len(run) else 1.0)
            overlay = run.extra.get("overlay")
            timeline = from_arrays(
                model,
                spec,
                run.t,
                run.y,
                generation,
                overlay["q"] if overlay is not None and len(overlay["q"]) == len(run) else None,
            )
        else:
            t_end = self.t_end_option or 3 * default_t_end(model)
            spec = build_scene(model, t_end=t_end)
            timeline = Timeline(model, spec, t_end, generation)
            y_start = model.default_initial_state() if y0 is None else y0
            worker = threading.Thread(
                target=fill,
                args=(timeline, lambda: self.generation),
                kwargs={"dt": 1.0 / FPS, "y0": y_start, "ghost": self.asymptotic},
                name="pendviz-sim",
                daemon=True,
            )
        self.time = 0.0
        self._build_nodes(timeline)
        if worker is not None:
            worker.start()
        self.runs += 1
        self._refresh_gui()
        values = ", ".join(f"{k}={v:g}" for k, v in model.parameters.items())
        self.log(f"run {self.runs}: {model.id} ({'replay' if self.replay is not None else 'simulate'}) {values}")

    def rerun(self, values: dict[str, Any], state: dict[str, Any] | None = None) -> None:
        """Re-run with parameter values (validated; :class:`InputError` leaves the run as it is)."""
        model = self.model.with_parameters(**values)  # any model, built-in or declared by the user
        y0 = model.default_initial_state()
        for name, v in (state or {}).items():
            x = float(v)
            if not math.isfinite(x):
                raise InputError(f"initial state {name}={v!r} is not finite")
            y0[model.state_names.index(name)] = x
        self.replay = None
        self._start(model, y0)

    # --- scene ------------------------------------------------------------------------------
    def _build_nodes(self, timeline: Timeline) -> None:
        scene = self.server.scene
        spec = timeline.spec
        with self._render_lock:
            self.timeline = timeline
            if self._nodes is not None:
                self._nodes.plane.remove()  # removes the whole subtree
                self.server.flush()  # the removal must reach clients before nodes of the same names return
            plane = scene.add_frame("/world/plane", show_axes=False)
            if spec.rotating:
                rect = plane_rectangle(spec)
                c = rect[:4].mean(axis=0)
                scene.add_box(
                    "/world/plane/surface",
                    color=(120, 160, 255),
                    opacity=0.25,
                    position=tuple(c),
                    dimensions=(2 * spec.plane_half_size[0], 0.004 * spec.length, float(rect[0, 2] - rect[2, 2])),
                )
            path = scene.add_spline_catmull_rom(
                "/world/plane/paths/pivot",
                points=spec.pivot_path if len(spec.pivot_path) > 1 else np.repeat(spec.pivot_path, 2, axis=0),
                thickness=0.004 * spec.length,
                color=(200, 200, 80),
            )
            pivot = scene.add_frame("/world/plane/pivot", show_axes=False)
            scene.add_icosphere("/world/plane/pivot/marker", radius=0.03 * spec.length, color=(60, 60, 60))
            bodies = []
            for body in spec.bodies:
                frame = scene.add_frame(body.path, show_axes=False)
                for i, s in enumerate(body.shapes):
                    color = tuple(s.color[:3])
                    if s.kind == "box":
                        scene.add_box(
                            f"{body.path}/shape{i}",
                            color=color,
                            position=s.center,
                            dimensions=tuple(2 * h for h in s.half_sizes),
                        )
                    else:
                        scene.add_icosphere(f"{body.path}/shape{i}", radius=s.radius, color=color, position=s.center)
                bodies.append(frame)
            springs = [
                scene.add_spline_catmull_rom(
                    s.path,
                    points=np.zeros((2, 3)) + [[0, 0, 0], [0, 0, -1e-3]],
                    thickness=0.006 * spec.length,
                    color=(200, 200, 200),
                )
                for s in spec.springs
            ]
            trail = scene.add_line_segments(
                f"/world/plane/trails/{spec.trail_body}",
                points=np.zeros((1, 2, 3)),
                colors=(255, 120, 80),
                thickness=0.004 * spec.length,
            )
            loads = scene.add_line_segments(
                "/world/plane/loads",
                points=np.zeros((max(1, len(spec.loads)), 2, 3)),
                colors=(80, 200, 120),
                thickness=0.01 * spec.length,
            )
            dampers = [
                scene.add_line_segments(
                    d.path, points=np.zeros((2, 2, 3)), colors=(120, 120, 140), thickness=0.012 * spec.length
                )
                for d in spec.dampers
            ]
            ghosts = []
            for body in spec.bodies:
                gpath = ghost_path(body.path)
                frame = scene.add_frame(gpath, show_axes=False, visible=False)
                for i, s in enumerate(body.shapes):
                    color = tuple(ghost_color(s.color)[:3])
                    opacity = GHOST_ALPHA / 255
                    if s.kind == "box":
                        scene.add_box(
                            f"{gpath}/shape{i}",
                            color=color,
                            position=s.center,
                            opacity=opacity,
                            dimensions=tuple(2 * h for h in s.half_sizes),
                        )
                    else:
                        scene.add_icosphere(
                            f"{gpath}/shape{i}", radius=s.radius, color=color, position=s.center, opacity=opacity
                        )
                ghosts.append(frame)
            self._nodes = _Nodes(plane, pivot, bodies, springs, trail, loads, path, dampers, ghosts)
            self._apply_toggles()

    def render(self, time_: float) -> float | None:
        """Show the sample at or before ``time_``; returns its time (None before the first)."""
        with self._render_lock:  # a re-run replaces the timeline and the nodes under this lock
            return self._render_locked(time_)

    def _render_locked(self, time_: float) -> float | None:
        tl, nodes = self.timeline, self._nodes
        if tl is None or nodes is None:
            return None
        found = tl.locate(time_)
        if found is None:
            return None
        frames, k, t_sample, _ = found
        spec = tl.spec
        with self.server.atomic():
            nodes.plane.wxyz = wxyz(frames.plane_quat[k])
            pivot = frames.points["pivot"] if "pivot" in frames.points else frames.points["origin"]
            nodes.pivot.position = tuple(pivot[k])
            for j, h in enumerate(nodes.bodies):
                h.position = tuple(frames.body_pos[j, k])
                h.wxyz = wxyz(frames.body_quat[j, k])
            for s, h in zip(spec.springs, nodes.springs):
                h.points = helix(frames.points[s.start][k], frames.points[s.end][k], turns=s.turns, radius=s.radius)
            if spec.dampers:
                for h, seg in zip(nodes.dampers, damper_segments(spec, frames, np.array([k]))):
                    h.points = seg[0].reshape(2, 2, 3)
            if self.show_trails.value and spec.bodies:
                names = [b.name for b in spec.bodies]
                j = names.index(spec.trail_body) if spec.trail_body in names else 0
                _, pos = tl.recent(t_sample, 3.0, body=j)
                if len(pos) > 1:
                    nodes.trail.points = np.stack([pos[:-1], pos[1:]], axis=1)
            ghost = tl.ghost_at(time_) if self.show_ghost.value else None
            for j, h in enumerate(nodes.ghosts):
                h.visible = ghost is not None
                if ghost is not None:
                    h.position = tuple(ghost[0][j])
                    h.wxyz = wxyz(ghost[1][j])
            if spec.loads and self.show_loads.value:
                segs = np.stack([frames.load_origin[:, k], frames.load_origin[:, k] + frames.load_vector[:, k]], axis=1)
                nodes.loads.points = segs
            for client_id in list(self._follow):
                client = self.server.get_clients().get(client_id)
                if client is not None and spec.bodies:
                    target = frames.body_pos[-1, k]
                    client.camera.look_at = tuple(target)
        return t_sample

    # --- GUI --------------------------------------------------------------------------------
    def _build_gui(self) -> None:
        gui = self.server.gui
        with gui.add_folder("Playback"):
            self.play_button = gui.add_button("Pause")
            self.speed_slider = gui.add_slider("Speed", min=0.1, max=10.0, step=0.1, initial_value=1.0)
            self.time_slider = gui.add_slider("Time", min=0.0, max=1.0, step=0.01, initial_value=0.0)
            self.loop_box = gui.add_checkbox("Loop", initial_value=True)
        with gui.add_folder("Model"):
            options = tuple(models()) + (() if self.model.id in models() else (self.model.id,))
            self.model_dropdown = gui.add_dropdown("Model", options=options, initial_value=self.model.id)
            self.about = gui.add_markdown("")
        self.params_folder = gui.add_folder("Parameters", expand_by_default=False)
        self.param_inputs: dict[str, Any] = {}
        self.state_inputs: dict[str, Any] = {}
        self.rerun_button = None
        with gui.add_folder("Show"):
            self.show_trails = gui.add_checkbox("Trails", initial_value=True)
            self.show_path = gui.add_checkbox("Pivot path", initial_value=True)
            self.show_loads = gui.add_checkbox("Excitation arrows", initial_value=True)
            self.show_ghost = gui.add_checkbox(
                "Asymptotic ghost",
                initial_value=self.asymptotic,
                hint="the multiple-scales approximation from the same initial state, as translucent bodies",
            )
        with gui.add_folder("Camera"):
            self.camera_buttons = gui.add_button_group("View", options=("front", "side", "top", "follow"))
        self.record_button = gui.add_button("Record to recordings/")
        self.plot = None
        self._plot_overlay = False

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
            if self.model_dropdown.value != self.model.id and self.model_dropdown.value in models():
                self.replay = None
                self._start(load_model(self.model_dropdown.value), None)

        for box in (self.show_trails, self.show_path, self.show_loads):
            box.on_update(lambda _: self._apply_toggles())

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
            y0[self.model.state_names.index(name)] = float(h.value)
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

    def _refresh_gui(self) -> None:
        m = self.model
        gui = self.server.gui
        self.about.content = f"**{m.title}**  \n{m.description}  \n*{m.reference}*"
        self.model_dropdown.value = m.id
        self.time_slider.max = max(float(self.timeline.t_end), 1e-3)
        self.time_slider.step = max(self.time_slider.max / 1000, 1e-4)
        for handle in list(self.param_inputs.values()) + list(self.state_inputs.values()):
            handle.remove()
        if self.rerun_button is not None:
            self.rerun_button.remove()
        self.param_inputs, self.state_inputs = {}, {}
        with self.params_folder:
            for name, info in m.parameter_info.items():
                h = gui.add_number(
                    name,
                    initial_value=m.parameters[name],
                    step=1e-9,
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
                self.state_inputs[name] = gui.add_number(f"initial {name}", initial_value=float(value), step=1e-9)
            self.rerun_button = gui.add_button("Re-run")
        self.rerun_button.on_click(self._on_rerun)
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
                info.check(self.param_inputs[name].value)
            except InputError as e:
                self._notify(event.client, "Invalid value", str(e))

        return check

    def _notify(self, client: Any, title: str, body: str) -> None:
        targets = [client] if client is not None else list(self.server.get_clients().values())
        for c in targets:
            c.add_notification(title, body, auto_close_seconds=8.0, color="red")
        self.log(f"refused: {body}")

    def _on_rerun(self, event: Any) -> None:
        values = {k: h.value for k, h in self.param_inputs.items()}
        state = {k: h.value for k, h in self.state_inputs.items()}
        try:
            self.rerun(values, state)
        except (InputError, ValueError) as e:
            self._notify(event.client, "Not re-run", str(e))

    def _camera(self, client: Any, view: str) -> None:
        if client is None:
            return
        L = self.timeline.spec.length if self.timeline else 1.0
        self._follow.discard(client.client_id)
        if view == "follow":
            self._follow.add(client.client_id)
            return
        position = {"front": (0.0, -2.5 * L, -0.5 * L), "side": (2.5 * L, 0.0, -0.5 * L), "top": (0.0, 0.0, 2.5 * L)}[
            view
        ]
        with client.atomic():
            client.camera.position = position
            client.camera.look_at = (0.0, 0.0, -0.5 * L)

    def _record(self, client: Any) -> None:
        from ..record import record

        try:
            result = record(self.model, t_end=self.timeline.t_end, out=Path("recordings") / f"{self.model.id}-viewer")
            text = ", ".join(str(p.resolve()) for p in result.paths)
            self.log(f"recorded {text}")
            if client is not None:
                client.add_notification("Recorded", text, auto_close_seconds=10.0)
        except Exception as e:  # a failure to record must not stop the animation
            self._notify(client, "Recording failed", str(e))

    # --- playback ----------------------------------------------------------------------------
    def _play_loop(self) -> None:
        last = time.perf_counter()
        while not self._stop.is_set():
            now = time.perf_counter()
            wall_dt, last = now - last, now
            tl = self.timeline
            if tl is not None and tl.ghost_message and not tl.ghost_reported:
                tl.ghost_reported = True
                self._notify(None, "No asymptotic ghost", tl.ghost_message)
            if tl is not None and self.playing:
                self.time += self.speed * wall_dt
                if self.time > tl.t_end:
                    if self.loop:
                        self.time = 0.0
                    else:
                        self.time = tl.t_end
                        self.playing = False
                        self.play_button.label = "Play"
                self.time = min(self.time, tl.t_last) if not tl.done else self.time
                try:
                    shown = self.render(self.time)
                except Exception as e:  # never let one bad frame end the playback thread
                    self.log(f"render error: {e}")
                    shown = None
                if shown is not None and now - self._last_plot > 0.2:
                    self._last_plot = now
                    self.time_slider.value = round(shown, 6)
                    self._update_plot(shown)
            self._stop.wait(max(0.0, 1.0 / FPS - (time.perf_counter() - now)))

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

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2)
        self.generation += 1
        self.server.stop()


def warn_public(host: str) -> None:
    if host not in LOCAL_HOSTS:
        print(f"pendviz: warning: serving on {host}: the page is reachable from the network", file=sys.stderr)
