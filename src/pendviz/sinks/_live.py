"""Where live streams go: a running Rerun viewer (or proxy) over gRPC, and a Foxglove WebSocket
server (foxglove-sdk's) whose channels are those of the MCAP sink. Both are checked before any
work: an unreachable viewer or a port in use is one :class:`~pendviz.errors.InputError`."""

from __future__ import annotations

import socket
import threading
import time
from typing import Any, Protocol
from urllib.parse import urlsplit

from ..errors import InputError

TYPE_CHECKING = False
if TYPE_CHECKING:
    from foxglove.websocket import ServerListener
else:
    ServerListener = object  # the protocol's methods all have defaults: foxglove loads when a server starts

RERUN_SCHEMES = ("rerun", "rerun+http", "rerun+https")
PROBE_TIMEOUT = 2.0
"""Seconds a Rerun viewer has to accept a connection when it is looked for."""
PROBE_EVERY = 1.0
"""While streaming, the Rerun viewer is looked for at most this often (wall seconds)."""


class ViewerGone(Exception):
    """The live viewer a stream was sending to went away (the stream stops; files stay valid).

    Parameters
    ----------
    message : str
        Which viewer, and the model time at which it was found gone.
    """


def rerun_address(url: str) -> tuple[str, int]:
    """(host, port) of a Rerun gRPC URL such as ``rerun+http://127.0.0.1:9876/proxy``."""
    parts = urlsplit(url)
    if parts.scheme not in RERUN_SCHEMES or parts.path != "/proxy" or not parts.hostname:
        raise InputError(
            f"--rerun {url!r} is not a Rerun gRPC URL; allowed: rerun+http://HOST:PORT/proxy "
            "(e.g. rerun+http://127.0.0.1:9876/proxy)"
        )
    try:
        port = parts.port or 9876
    except ValueError:
        raise InputError(f"--rerun {url!r} has a bad port; allowed: 1-65535") from None
    return parts.hostname, port


def reachable(host: str, port: int, timeout: float = PROBE_TIMEOUT) -> bool:
    """Whether something accepts TCP connections at (host, port)."""
    try:
        with socket.create_connection((host, port), timeout=timeout):
            return True
    except OSError:
        return False


def check_rerun(url: str) -> str:
    """``url`` if a Rerun viewer or proxy listens there, else :class:`InputError`.

    Parameters
    ----------
    url : str
        ``rerun+http://HOST:PORT/proxy``.

    Returns
    -------
    str
        ``url``.
    """
    host, port = rerun_address(url)
    if not reachable(host, port):
        raise InputError(
            f"no Rerun viewer at {url} (nothing accepts connections on {host}:{port}); start one with "
            f"`rerun --port {port}` or `rerun --serve-grpc --port {port}`, or use --spawn"
        )
    return url


class RerunWatch:
    """Looks for the Rerun viewer at most every :data:`PROBE_EVERY` seconds; :meth:`check`
    raises :class:`ViewerGone` once it no longer accepts connections.

    Parameters
    ----------
    url : str
        The viewer's gRPC address, ``rerun+http://HOST:PORT/proxy``.
    """

    def __init__(self, url: str) -> None:
        self.url = url
        self._host, self._port = rerun_address(url)
        self._last = time.monotonic()

    def check(self, t: float) -> None:
        now = time.monotonic()
        if now - self._last < PROBE_EVERY:
            return
        self._last = now
        if not reachable(self._host, self._port, timeout=0.5):
            raise ViewerGone(f"the Rerun viewer at {self.url} went away at t = {t:.9g}")


class Tunable(Protocol):
    """Parameters a live server offers its clients: their current values, and a change asked for
    (:class:`InputError` refuses it, naming the bad value; the values stay)."""

    def values(self) -> dict[str, float]: ...
    def set(self, asked: dict[str, Any]) -> None: ...


class _Subscriptions(ServerListener):
    """The server's listener: notes that a client subscribed to the static scene, so that the
    sink sends it again (a late client would otherwise never see the bodies); with ``tunable``,
    answers Foxglove's parameter requests (the Parameters panel) and forwards its changes."""

    def __init__(self, tunable: Tunable | None = None) -> None:
        self.scene_wanted = threading.Event()
        self.tunable = tunable
        self.server: Any = None

    def on_get_parameters(self, client: Any, param_names: list[str], request_id: str | None = None) -> list[Any]:
        from foxglove import Parameter, ParameterType

        values = self.tunable.values() if self.tunable is not None else {}
        return [Parameter(k, value=float(v), type=ParameterType.Float64)
                for k, v in values.items() if not param_names or k in param_names]  # fmt: skip

    def on_set_parameters(self, client: Any, parameters: list[Any], request_id: str | None = None) -> list[Any]:
        from foxglove import StatusLevel

        if self.tunable is not None:
            try:
                self.tunable.set({p.name: p.get_value() for p in parameters})
            except InputError as e:
                if self.server is not None:
                    self.server.publish_status(f"refused: {e}", StatusLevel.Error)
        answer = self.on_get_parameters(client, [p.name for p in parameters])
        if self.server is not None:
            self.server.publish_parameter_values(answer)
        return answer

    def on_subscribe(self, client: Any, channel: Any) -> None:
        if channel.topic == "/scene":
            self.scene_wanted.set()

    def on_unsubscribe(self, client: Any, channel: Any) -> None:
        pass


class FoxgloveServer:
    """Foxglove's WebSocket protocol on ``host:port`` (``port`` 0: a free one, see :attr:`port`)
    for one stream: the MCAP sink given this server logs on its context, so the live topics and
    schemas are the file's. Clients connect with ``ws://host:port`` (subprotocol
    ``foxglove.sdk.v1``). With ``parameters``, the server has Foxglove's Parameters capability:
    the panel lists them, and a value set there is forwarded (refused ones are a status message).

    Parameters
    ----------
    port : int
        0-65535; 0 takes a free one. A port in use is an :class:`~pendviz.errors.InputError`.
    host : str
        The address to listen on (the loopback by default: nothing is exposed to the network).
    parameters : Tunable, optional
        The parameters offered to the clients, and where a change they ask for goes.
    """

    def __init__(self, port: int, host: str = "127.0.0.1", parameters: Tunable | None = None) -> None:
        import foxglove
        from foxglove.websocket import Capability

        if not (isinstance(port, int) and 0 <= port <= 65535):
            raise InputError(f"--foxglove {port!r} is out of range; allowed: a port 0-65535 (0: a free one)")
        if port and not _port_free(host, port):
            raise InputError(f"--foxglove {port}: the port is in use on {host}; allowed: a free port, or 0")
        self.context = foxglove.Context()
        self.listener = _Subscriptions(parameters)
        capabilities = [Capability.Parameters] if parameters is not None else None
        try:
            self._server = foxglove.start_server(name="pendviz", host=host, port=port, context=self.context,
                                                 server_listener=self.listener, capabilities=capabilities)  # fmt: skip
        except Exception as e:  # the SDK's bind error
            raise InputError(f"--foxglove {port}: cannot serve on {host} ({str(e).splitlines()[0]})") from None
        self.listener.server = self._server
        self.host = host
        self.port = int(self._server.port)

    @property
    def url(self) -> str:
        return f"ws://{self.host}:{self.port}"

    def stop(self) -> None:
        self._server.stop()


def _port_free(host: str, port: int) -> bool:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        try:
            s.bind((host, port))
        except OSError:
            return False
    return True
