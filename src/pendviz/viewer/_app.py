"""The viser app: the shared scene animated in the browser, with playback, parameters, plots and
recording. Geometry comes from :mod:`pendviz.scene`; the simulation from :mod:`pendviz.solve`."""

from __future__ import annotations

import contextlib
import errno
import html
import io
import math
import socket
import sys
import threading
import time
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from ..models import Model
from ..record import default_t_end, record
from ..scene import Extent, build_scene, damper_segments, framing, helix
from ..solve import OverlaySource
from ._compute import CurvePanel
from ._gate import Gate, gated, new_token
from ._nodes import Nodes, build_nodes, pose_bodies, pose_ghosts
from ._orbits import OrbitPicker
from ._panel import PanelMixin
from ._timeline import Timeline, fill, from_arrays

FPS = 30.0
LOCAL_HOSTS = ("127.0.0.1", "localhost", "::1")
MAX_RUN_SAMPLES = 100_000
"""Budget of one viewer run: samples at :data:`FPS` per model time unit (t_end ≤ 3333 at 30 per
second, about 60 MB of poses for three bodies). A longer ``t_end`` is refused; a re-run whose
default length (three times :func:`pendviz.record.default_t_end`) is longer is shortened to the
budget, and the page says so. ``pendviz record`` has no such limit below ``--max-samples``."""


def check_port(host: str, port: int) -> None:
    """Raise :class:`InputError` if ``port`` is not a port number, ``host`` does not resolve, or
    ``port`` on ``host`` cannot be bound (probed with SO_REUSEADDR, as the server binds: a port
    in TIME-WAIT after a server stopped is free).

    Parameters
    ----------
    host : str
        The address the viewer binds.
    port : int
        Its port.

    Returns
    -------
    None
    """
    if isinstance(port, bool) or not isinstance(port, int) or not 0 <= port <= 65535:
        raise InputError(f"port={port!r} is out of range; allowed: an integer in [0, 65535] (0 picks a free one)")
    try:
        family, _, _, _, address = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)[0]
    except (socket.gaierror, UnicodeError):
        raise InputError(f"host {host!r} does not resolve; allowed: an address or name of this machine") from None
    if port == 0:
        return
    with socket.socket(family, socket.SOCK_STREAM) as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            s.bind(address)
        except OSError as e:
            if e.errno == errno.EADDRNOTAVAIL:
                raise InputError(f"host {host!r} is not an address of this machine") from None
            raise InputError(
                f"port {port} on {host} is in use; choose another with --port (0 picks a free one)"
            ) from None


class Viewer(PanelMixin):
    """A running viewer. ``model`` is animated from its default (or ``y0``) state over
    [0, ``t_end``]; with ``replay`` (a Trajectory) the recorded samples are played instead. With
    ``asymptotic``, the multiple-scales approximation is shown as a translucent ghost, with
    ``orbit`` (an overlay source such as :class:`pendviz.periodic.OrbitOverlay`) that orbit (a replay
    shows the overlay it recorded).

    Only whoever holds ``token`` (random unless given; part of :attr:`url`) can load the page or
    connect, and only from a page this server served (:mod:`pendviz.viewer._gate`). One run and one
    recording at a time: a Record press while one is written is refused, and each goes to its own
    file ``recordings/<model>-viewer-<time>``.

    Parameters
    ----------
    model : Model
        The model animated (its parameter values; the page can change them and re-run).
    host, port : str, int
        Where the page is served (default loopback only; port 0: a free one, see :attr:`port`).
    t_end : float, optional
        The run's length, model time units (default three times ten periods of the slowest mode;
        at most the viewer's sample budget).
    y0 : array (state_size,), optional
        The initial state (default the model's).
    replay : Trajectory, optional
        A recording to play instead of a simulation.
    log : callable, optional
        ``log(text)`` for what the viewer says (default: print).
    asymptotic : bool
        Show the multiple-scales approximation as a ghost.
    orbit : overlay source, optional
        An exact periodic orbit (:class:`pendviz.periodic.OrbitOverlay`) as the ghost.
    periodic : dict, optional
        A ``pendviz periodic --json`` document for the orbit picker.
    token : str, optional
        The page's access token (random unless given).
    """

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
        orbit: OverlaySource | None = None,
        periodic: dict[str, Any] | None = None,
        token: str | None = None,
    ) -> None:
        import viser

        check_port(host, port)
        if t_end is not None and not (isinstance(t_end, (int, float)) and math.isfinite(t_end) and t_end > 0):
            raise InputError(f"t_end={t_end!r} is out of range; allowed: finite and > 0")
        if t_end is not None and t_end * FPS > MAX_RUN_SAMPLES:
            raise InputError(
                f"t_end={t_end:g} is {t_end * FPS:.3g} samples at {FPS:g} per time unit, over the viewer's budget of "
                f"{MAX_RUN_SAMPLES:,}; allowed: t_end <= {MAX_RUN_SAMPLES / FPS:g} (record longer runs with "
                "`pendviz record` and view a part)"
            )
        self.log = log or (lambda text: print(text, flush=True))
        self.token = token or new_token()
        self.gate = Gate(self.token, log=self.log)
        with gated(self.gate), contextlib.redirect_stdout(io.StringIO()):  # viser's banner names no token
            self.server = viser.ViserServer(host=host, port=port, verbose=False)
        if not self.gate.installed:
            self.server.stop()
            raise RuntimeError("viser started its server without pendviz's token and Origin checks; not serving")
        self.server.scene.set_up_direction("+z")
        # shadows off until asked for (the Shadows box): in software WebGL (no GPU, a headless or
        # remote browser) they take a frame from ~0.2 s to ~4 s (trbp, 1200 x 900, Chromium)
        self.server.scene.configure_default_lights(enabled=True, cast_shadow=False)
        self.host = host
        self.model = model
        self.t_end_option = t_end
        self.y0 = y0
        self.replay = replay
        self.asymptotic = asymptotic or orbit is not None
        self.orbit = orbit
        """An exact periodic orbit shown as the ghost while the parameters are the orbit's."""
        self._orbit_parameters = dict(model.parameters)
        self.playing = True
        self.speed = 1.0
        self.loop = True
        self.time = 0.0
        self.generation = 0
        self.runs = 0
        self.timeline: Timeline | None = None
        self._nodes: Nodes | None = None
        self._stop = threading.Event()
        self._follow: set[int] = set()
        self._framed: dict[int, tuple[str, tuple[float, float, float], Timeline | None, bool]] = {}
        """Client id → the view, camera position and timeline of its last framing, and whether that
        timeline was complete then."""
        self._last_plot = 0.0
        self._render_lock = threading.RLock()  # re-entered: building the nodes while paused renders them
        self._run_lock = threading.Lock()
        self._record_lock = threading.Lock()
        self._worker: threading.Thread | None = None
        self._build_gui()
        self.picker = OrbitPicker(self, periodic) if periodic is not None else None
        self.curve_panel = CurvePanel(self)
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
        """The page's address with its token (anyone with it can control the viewer)."""
        return f"http://{self.host}:{self.port}/?token={self.token}"

    def _repr_html_(self) -> str:
        """In a notebook cell: the viewer's page itself (an iframe of :attr:`url`, token included)."""
        return f'<iframe src="{html.escape(self.url)}" width="100%" height="640" style="border:0"></iframe>'

    # --- runs -----------------------------------------------------------------------------
    def _start(self, model: Model, y0: Any) -> None:
        with self._run_lock:  # one run at a time: the previous one stops before this one starts
            self.generation += 1
            if self._worker is not None:
                self._worker.join(timeout=10.0)  # it stops at its next chunk of 32 samples
            self._start_locked(model, y0)

    def _start_locked(self, model: Model, y0: Any) -> None:
        generation = self.generation
        self.model = model
        worker, shortened = None, ""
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
            if t_end * FPS > MAX_RUN_SAMPLES:
                shortened = (
                    f"run shortened from t_end = {t_end:.4g} to {MAX_RUN_SAMPLES / FPS:g}, the viewer's budget of "
                    f"{MAX_RUN_SAMPLES:,} samples; record the whole run with `pendviz record`"
                )
                t_end = MAX_RUN_SAMPLES / FPS
            spec = build_scene(model, t_end=t_end)
            timeline = Timeline(model, spec, t_end, generation)
            y_start = model.default_initial_state() if y0 is None else y0
            timeline.y0 = np.asarray(y_start, dtype=float)
            worker = threading.Thread(
                target=fill,
                args=(timeline, lambda: self.generation),
                kwargs={"dt": 1.0 / FPS, "y0": y_start, "ghost": self.asymptotic, "overlay": self._orbit_for(model)},
                name="pendviz-sim",
                daemon=True,
            )
        self.time = 0.0
        self._build_nodes(timeline)
        self._worker = worker
        if worker is not None:
            worker.start()
        self.runs += 1
        self._refresh_gui()
        self.curve_panel.refresh(model)
        values = ", ".join(f"{k}={v:g}" for k, v in model.parameters.items())
        self.log(f"run {self.runs}: {model.id} ({'replay' if self.replay is not None else 'simulate'}) {values}")
        if shortened:
            self._notify(None, "Run shortened", shortened, refused=False)

    def _orbit_for(self, model: Model) -> OverlaySource | None:
        """The orbit's ghost, while the run has the orbit's parameters (a re-run with others drops it)."""
        return self.orbit if self.orbit is not None and model.parameters == self._orbit_parameters else None

    def animate_orbit(self, doc: dict[str, Any], branch: int, index: int) -> None:
        """Run the model at orbit ``index`` of ``branch`` of a ``pendviz periodic --json`` document
        from the orbit's state, the exact orbit as the ghost."""
        from ..periodic import OrbitOverlay, orbit_from_json

        parameters, state, period, label = orbit_from_json(doc, branch, index)
        model = self.model.with_parameters(**parameters)
        self.orbit = OrbitOverlay(model, state, period, label)
        self._orbit_parameters = dict(model.parameters)
        self.asymptotic = True
        self.show_ghost.value = True
        self.replay = None
        self._start(model, state)
        self.log(f"animating {label}")

    def show_curve(self, doc: dict[str, Any]) -> None:
        """Put a ``pendviz periodic --json`` document of the current model in the orbit picker (in
        place of the one shown)."""
        picker = OrbitPicker(self, doc)
        if self.picker is not None:
            self.picker.remove()
        self.picker = picker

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
        with self._render_lock:
            self.timeline = timeline
            if self._nodes is not None:
                self._nodes.plane.remove()  # removes the whole subtree
                self.server.flush()  # the removal must reach clients before nodes of the same names return
            self._nodes = build_nodes(self.server.scene, timeline.spec)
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
            pose_bodies(nodes, frames, k)
            nodes.clock.text = f"t = {t_sample:.2f} {_unit(self.model.time_unit)}"
            for s, h in zip(spec.springs, nodes.springs):
                h.points = helix(frames.points[s.start][k], frames.points[s.end][k], turns=s.turns, radius=s.radius)
            if spec.dampers:
                for h, seg in zip(nodes.dampers, damper_segments(spec, frames, np.array([k]))):
                    h.points = seg[0].reshape(-1, 2, 3)
            if self.show_trails.value and spec.bodies:
                names = [b.name for b in spec.bodies]
                j = names.index(spec.trail_body) if spec.trail_body in names else 0
                _, pos = tl.recent(t_sample, 3.0, body=j)
                if len(pos) > 1:
                    nodes.trail.points = np.stack([pos[:-1], pos[1:]], axis=1)
            pose_ghosts(nodes, tl.ghost_at(time_) if self.show_ghost.value else None)
            if spec.loads and self.show_loads.value:
                segs = np.stack([frames.load_origin[:, k], frames.load_origin[:, k] + frames.load_vector[:, k]], axis=1)
                nodes.loads.points = segs
            for client_id in list(self._follow):
                client = self.server.get_clients().get(client_id)
                if client is not None and spec.bodies:
                    target = frames.body_pos[-1, k]
                    client.camera.look_at = tuple(target)
        return t_sample

    def _camera(self, client: Any, view: str) -> None:
        """Point ``client``'s camera at the whole machine (its extent over the run so far) from the
        ``view`` side, or follow the last body."""
        if client is None:
            return
        self._follow.discard(client.client_id)
        if view == "follow":
            self._follow.add(client.client_id)
            self._framed.pop(client.client_id, None)
            return
        tl = self.timeline
        fov, aspect, shift = _lens(client)
        extent = tl.extent if tl is not None else Extent(-np.ones(3), np.ones(3))
        camera = framing(extent, view, fov=fov, aspect=aspect, shift=shift)
        with client.atomic():
            client.camera.position = camera.position
            client.camera.look_at = camera.look_at
            client.camera.up_direction = camera.up
        self._framed[client.client_id] = (view, camera.position, tl, tl is not None and tl.done)

    def _reframe(self) -> None:
        """Once the run is complete, frame its whole extent for every client whose camera is still
        where :meth:`_camera` put it on a partial extent or an earlier run (a moved camera stays)."""
        tl = self.timeline
        if tl is None or not tl.done:
            return
        clients = self.server.get_clients()
        for client_id, (view, position, framed_on, complete) in list(self._framed.items()):
            if framed_on is tl and complete:
                continue
            client = clients.get(client_id)
            if client is None:
                del self._framed[client_id]
            elif np.linalg.norm(np.subtract(client.camera.position, position)) > 1e-3 * (1 + np.linalg.norm(position)):
                self._framed[client_id] = (view, position, tl, True)  # the user moved it: it stays
            else:
                self._camera(client, view)

    def _record(self, client: Any) -> None:
        """Record the current run to its own files in ``recordings/`` (created if missing); refused
        while another recording of this server is being written."""
        if self.timeline is None:
            return
        if not self._record_lock.acquire(blocking=False):
            self._notify(client, "Not recorded", "a recording is being written; press Record again when it is done")
            return
        try:
            Path("recordings").mkdir(exist_ok=True)
            result = record(self.model, t_end=self.timeline.t_end, y0=self.timeline.y0, out=self._record_stem())
            text = ", ".join(str(p.resolve()) for p in (*result.paths, *([result.layout] if result.layout else [])))
            self.log(f"recorded {text}")
            if client is not None:
                client.add_notification("Recorded", text, auto_close_seconds=10.0)
        except Exception as e:  # a failure to record must not stop the animation
            self._notify(client, "Recording failed", str(e))
        finally:
            self._record_lock.release()

    def _record_stem(self) -> Path:
        """``recordings/<model>-viewer-<local time>``, with a counter if that name is taken."""
        base = f"{self.model.id}-viewer-{time.strftime('%Y%m%d-%H%M%S')}"
        stem, k = Path("recordings") / base, 1
        while stem.with_suffix(".rrd").exists() or stem.with_suffix(".mcap").exists():
            k += 1
            stem = Path("recordings") / f"{base}-{k}"
        return stem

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
            if tl is not None and tl.done and self._framed:
                self._reframe()
            if tl is not None and tl.done and not tl.done_reported:
                tl.done_reported = True
                self.log(f"run {self.runs} complete: {tl.message or f'at t = {tl.t_last:g} s'}")
            self._stop.wait(max(0.0, 1.0 / FPS - (time.perf_counter() - now)))

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2)
        self.generation += 1
        self.server.stop()


def warn_public(host: str) -> None:
    """Say on stderr that a viewer bound beyond this machine is reachable by whoever holds its URL.

    Parameters
    ----------
    host : str
        The address the viewer binds.

    Returns
    -------
    None
    """
    if host not in LOCAL_HOSTS:
        print(f"pendviz: warning: serving on {host}: the page is reachable from the network", file=sys.stderr)


PANEL_PX = 320 + 2 * 12
"""The width viser's control panel covers at the canvas's right (20 em of 16 px, "medium", and its
margins)."""


def _lens(client: Any) -> tuple[float | None, float, float]:
    """The client's own vertical field of view (degrees), the aspect of the canvas left of the
    control panel and the shift that centres the machine there (see :func:`pendviz.scene.framing`),
    as its browser reports them (None, 1 and 0 before it has; the whole canvas where it is too
    narrow for the panel to leave half of it)."""
    try:
        fov, width, height = (
            float(client.camera.fov),
            float(client.camera.image_width),
            float(client.camera.image_height),
        )
    except (AttributeError, TypeError, ValueError):
        return None, 1.0, 0.0
    if not (np.isfinite(fov) and 0.05 < fov < 3.0 and width > 0 and height > 0):
        return None, 1.0, 0.0
    panel = PANEL_PX if width > 2 * PANEL_PX else 0.0
    return float(np.degrees(fov)), (width - panel) / height, panel / (2 * height)


def _unit(time_unit: str) -> str:
    """The time readout's unit: the model's, or τ for a dimensionless time."""
    return "τ" if time_unit in ("", "dimensionless") else time_unit
