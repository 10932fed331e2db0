"""The numeric model: parameters bound to generated code, with the state conventions of
docs/conventions.md (the coordinates, then their rates; series-springs: the coordinates, then the
reduced rates)."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from ..mechanics import Compiled, CoordinateInfo, ExcitationInfo, ModelDefinition, PaperOrdering, ParameterInfo
from ._binding import RebindingMixin, checked_values, derived_values
from ._junction import JunctionMixin


def _generalized_eigh(K: np.ndarray, M: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """K v = λ M v for symmetric K and positive definite M, by numpy (what scipy.linalg.eigh does,
    Cholesky then a symmetric eigenproblem, without importing scipy.linalg: 0.2 s at start-up):
    λ ascending, v mass-normalized (vᵀ M v = 1)."""
    L_inv = np.linalg.inv(np.linalg.cholesky(M))
    A = L_inv @ K @ L_inv.T
    w, u = np.linalg.eigh((A + A.T) / 2)
    return w, L_inv.T @ u


@dataclass(frozen=True)
class Linearization:
    """The linearized undamped, unforced system about the equilibrium ``q0``:
    M0 (q − q0)'' + K0 (q − q0) = 0, in the (possibly reduced) coordinates ``basis`` maps from.

    Attributes
    ----------
    q0 : (n,) ndarray
        The equilibrium coordinates.
    mass, stiffness : (m, m) ndarray
        M0 and K0 in the reduced coordinates (m = n unless there is a massless junction).
    basis : (n, m) ndarray
    frequencies : (m,) ndarray
        Natural angular frequencies, ascending, rad per model time unit.
    modes : (n, m) ndarray
        Mass-normalized mode shapes in q, one column per frequency.
    """

    q0: np.ndarray
    mass: np.ndarray
    stiffness: np.ndarray
    basis: np.ndarray
    """Columns: how each reduced coordinate moves q (identity unless there is a massless junction)."""
    frequencies: np.ndarray
    """Natural angular frequencies, ascending (rad per unit time)."""
    modes: np.ndarray
    """Mode shapes in q, one column per frequency, mass-normalized."""


class Model(RebindingMixin, JunctionMixin):
    """A system with numeric parameter values. Build with :func:`pendviz.load_model`, or from
    any definition with :meth:`Model.bind`.

    Parameters
    ----------
    definition : ModelDefinition
    compiled : Compiled
        The derived equations and their generated code (:func:`pendviz.mechanics.build`).
    values : mapping of str to float
        Every parameter's value, unchecked (:meth:`bind` checks user input).

    Attributes
    ----------
    id, title, description, reference : str
    errata : tuple of str
        Known errors of the paper's printed equations.
    time_unit, length_unit : str
        ``"s"`` or ``"dimensionless"``; the unit of lengths (``"m"``).
    energy_kind : str
    parameter_info : dict of str to ParameterInfo
    coordinate_info : tuple of CoordinateInfo
    excitations : tuple of ExcitationInfo
    parameters : dict of str to float
        The bound values, each in its parameter's unit.
    derived : dict of str to float
        Values of the derived symbols.
    n : int
        The number of coordinates (the state holds 2n numbers without a massless junction).
    coordinates : tuple of str
    """

    @classmethod
    def bind(cls, definition: ModelDefinition, compiled: Compiled, values: Mapping[str, Any]) -> Model:
        """The model with ``values`` checked against each parameter's range (aliases resolved);
        raises :class:`InputError` naming the first bad name or value."""
        return cls(definition, compiled, checked_values(definition, compiled, values))

    def __init__(self, definition: ModelDefinition, compiled: Compiled, values: Mapping[str, float]):
        """Bind ``values`` (every parameter, unchecked: use :meth:`bind` for user input)."""
        self._definition = definition
        self._compiled = compiled
        meta = compiled.meta
        self.id: str = meta["id"]
        self.title: str = meta["title"]
        self.description: str = meta["description"]
        self.reference: str = meta["reference"]
        self.errata: tuple[str, ...] = tuple(meta["errata"])
        self.time_unit: str = meta["time_unit"]
        self.length_unit: str = meta["length_unit"]
        self.energy_kind: str = meta["energy_kind"]
        self.parameter_info: dict[str, ParameterInfo] = {p.name: p for p in compiled.parameters}
        self.coordinate_info: tuple[CoordinateInfo, ...] = tuple(compiled.coordinates)
        self.excitations: tuple[ExcitationInfo, ...] = tuple(compiled.excitations)
        self.parameters: dict[str, float] = {k: float(values[k]) for k in self.parameter_info}
        self.derived, self._p = derived_values(definition, compiled, self.parameters)
        f = compiled.functions
        self._mass, self._forcing, self._accel = f["mass"], f["forcing"], f["accel"]
        self._energy, self._jac_q, self._jac_qd = f["energy"], f["jac_q"], f["jac_qd"]
        self._points, self._angles, self._excitations = f["points"], f["angles"], f["excitations"]
        self._load_directions = f["load_directions"]
        self.n = len(self.coordinate_info)
        self.coordinates: tuple[str, ...] = tuple(c.name for c in self.coordinate_info)
        self._setup_junction(meta)

    # --- construction ---------------------------------------------------------------------
    def _setup_junction(self, meta: dict[str, Any]) -> None:
        junction = meta.get("junction")
        mass_name = meta.get("junction_mass")
        self.massless_junction = bool(junction) and (mass_name is None or self.parameters[mass_name] == 0.0)
        if not self.massless_junction:
            self.state_names: tuple[str, ...] = self.coordinates + tuple(c + "_dot" for c in self.coordinates)
            self.algebraic_junction = False
            return
        index = {c: i for i, c in enumerate(self.coordinates)}
        assert junction is not None
        self._n_vec = np.zeros(self.n)
        for c, v in junction["direction"].items():
            self._n_vec[index[c]] = v
        rates = junction["rates"]
        self._G = np.zeros((self.n, len(rates)))
        for k, combo in enumerate(rates.values()):
            for c, v in combo.items():
                self._G[index[c], k] = v
        self.state_names = self.coordinates + tuple(rates)
        self._n_items = [(i, float(c)) for i, c in enumerate(self._n_vec) if c]
        self._G_items = [[(i, float(c)) for i, c in enumerate(self._G[:, k]) if c] for k in range(self._G.shape[1])]
        q0 = self.equilibrium()
        u0 = np.zeros(len(rates))
        g0 = self._junction_residual(0.0, q0, u0, 0.0)
        g1 = self._junction_residual(0.0, q0, u0, 1.0)
        self.algebraic_junction = bool(abs(g1 - g0) <= 1e-12 * max(1.0, abs(g0)))

    def with_parameters(self, **overrides: Any) -> Model:
        """A copy with some parameters changed (validated like :func:`load_model`)."""
        return Model.bind(self._definition, self._compiled, {**self.parameters, **overrides})

    def _zeroed(self, roles: tuple[str, ...], extra: tuple[str, ...] = ()) -> Model:
        zero = {n: 0.0 for n, p in self.parameter_info.items() if p.role in roles or n in extra}
        return Model(self._definition, self._compiled, {**self.parameters, **zero})

    def check_sweep(self, name: str, values: Sequence[float] | np.ndarray) -> np.ndarray:
        """``values`` of parameter ``name`` for a sweep or a curve, checked like a single value:
        a parameter of the model, at least two different finite values, every one in the
        parameter's allowed range; :class:`InputError` naming the first that is not."""
        if name not in self.parameter_info:
            raise InputError(
                f"vary={name!r} is not a parameter of {self.id}; allowed: {', '.join(self.parameter_info)}"
            )
        try:
            vals = np.asarray(values, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            raise InputError(f"values of {name} are not numbers") from None
        if vals.size < 2 or not np.all(np.isfinite(vals)) or vals.min() == vals.max():
            raise InputError(f"range of {name}: needs at least two different finite values; allowed: N >= 2")
        info = self.parameter_info[name]
        for v in (vals.min(), vals.max()):  # the allowed ranges are intervals
            info.check(float(v))
        return vals

    def unforced(self) -> Model:
        """The same system with every excitation amplitude and the pivot motion set to zero."""
        return self._zeroed(("forcing",), tuple(self._compiled.meta["pivot"]["parameters"]))

    def undamped(self) -> Model:
        """The same system with every damping coefficient set to zero."""
        return self._zeroed(("damping",))

    # --- equations ------------------------------------------------------------------------
    @property
    def state_size(self) -> int:
        """Length of the state vector (see :attr:`state_names`)."""
        return len(self.state_names)

    @property
    def parameter_values(self) -> tuple[float, ...]:
        """The generated code's parameter tuple: every parameter (order of
        :attr:`parameter_info`), then the derived values (order of ``metadata["derived"]``)."""
        return self._p

    @property
    def kernel_path(self) -> Path:
        """The generated kernel source (``rhs_into``, ``jac_into``, ``parameter_terms``) in the
        derivation cache, from which ``pendviz.solve`` assembles the compiled integrators."""
        path = self._compiled.kernel_path
        if path is None:
            raise RuntimeError(f"model {self.id}: no kernel source was generated")
        return path

    @property
    def junction_direction(self) -> np.ndarray:
        """Massless junction: the unit direction n in q along which the junction moves (its
        equation is n·f = 0)."""
        self._require_junction()
        return self._n_vec.copy()

    @property
    def junction_rate_basis(self) -> np.ndarray:
        """Massless junction: G (n × k), q' = G u + λ n for the reduced rates u of the state."""
        self._require_junction()
        return self._G.copy()

    @property
    def paper_ordering(self) -> PaperOrdering | None:
        """The seed paper's multiple-scales ordering, where the model definition carries one."""
        return self._definition.paper_ordering

    @property
    def no_paper_ordering(self) -> str:
        """Why the definition carries no paper ordering ("" when unknown or when it has one)."""
        return self._definition.no_paper_ordering

    def _require_junction(self) -> None:
        if not self.massless_junction:
            raise TypeError(f"model {self.id!r} has no massless junction")

    def mass_matrix(self, t: float, q: Sequence[float] | np.ndarray) -> np.ndarray:
        """M(q, t) of Lagrange's equations M q'' = f."""
        return np.array(self._mass(t, tuple(q), self._p), dtype=float).reshape(self.n, self.n)

    def forcing(self, t: float, q: Sequence[float] | np.ndarray, qd: Sequence[float] | np.ndarray) -> np.ndarray:
        """f(q, q', t) of Lagrange's equations M q'' = f."""
        return np.array(self._forcing(t, tuple(q), tuple(qd), self._p), dtype=float)

    def stiffness_jacobian(
        self, t: float, q: Sequence[float] | np.ndarray, qd: Sequence[float] | np.ndarray
    ) -> np.ndarray:
        """∂f/∂q."""
        return np.array(self._jac_q(t, tuple(q), tuple(qd), self._p), dtype=float).reshape(self.n, self.n)

    def damping_jacobian(
        self, t: float, q: Sequence[float] | np.ndarray, qd: Sequence[float] | np.ndarray
    ) -> np.ndarray:
        """∂f/∂q'."""
        return np.array(self._jac_qd(t, tuple(q), tuple(qd), self._p), dtype=float).reshape(self.n, self.n)

    def acceleration(self, t: float, q: Sequence[float] | np.ndarray, qd: Sequence[float] | np.ndarray) -> np.ndarray:
        """q'' = M⁻¹ f at (t, q, q')."""
        if self.massless_junction:
            raise TypeError(
                f"model {self.id!r} has a massless junction: its state is {', '.join(self.state_names)}, "
                "not (q, q'); use Model.rhs(t, y)"
            )
        return np.array(self._accel(t, tuple(q), tuple(qd), self._p), dtype=float)

    def rhs(self, t: float, y: Sequence[float] | np.ndarray) -> np.ndarray:
        """dy/dt for the state y (see :attr:`state_names`)."""
        n = self.n
        if not self.massless_junction:
            yl = y.tolist() if isinstance(y, np.ndarray) else list(y)
            qd = tuple(yl[n:])
            return np.array(qd + self._accel(float(t), tuple(yl[:n]), qd, self._p), dtype=float)
        return self._junction_rhs(float(t), y)

    def jacobian(self, t: float, y: Sequence[float] | np.ndarray) -> np.ndarray:
        """∂(dy/dt)/∂y at state y: the generated analytic Jacobian evaluated in Python, else
        central differences of :meth:`rhs` (massless junction). ``pendviz.solve.jacobian`` is
        the compiled evaluation of the same kernel."""
        if not self.massless_junction:
            namespace = self.python_kernels()
            J = np.empty((self.state_size, self.state_size))
            p = np.array(self._p + namespace["parameter_terms"](self._p))
            namespace["jac_into"](float(t), np.asarray(y, dtype=float), p, J)
            return J
        y = np.asarray(y, dtype=float)
        J = np.empty((self.state_size, self.state_size))
        for j in range(self.state_size):
            h = 1e-7 * max(1.0, abs(y[j]))
            e = np.zeros_like(y)
            e[j] = h
            J[:, j] = (self.rhs(t, y + e) - self.rhs(t, y - e)) / (2 * h)
        return J

    def python_kernels(self) -> dict[str, Any]:
        """The generated kernels (``rhs_into``, ``jac_into``, ``parameter_terms``; see
        :attr:`kernel_path`) as plain Python functions, shared by every binding of the model."""
        return self._compiled.python_kernels

    def velocities(self, t: float, y: Sequence[float] | np.ndarray) -> np.ndarray:
        """The coordinates' rates q' at state y."""
        y = np.asarray(y, dtype=float)
        if not self.massless_junction:
            return y[self.n :].copy()
        return np.array(self._junction_velocities(t, y)[1], dtype=float)

    def energy(self, t: float, y: Sequence[float] | np.ndarray) -> float:
        """Total mechanical energy T + V (the Jacobi integral in a rotating plane), in the
        model's energy unit (dimensionless models: the scaled Lagrangian's unit)."""
        y = np.asarray(y, dtype=float)
        q = self.project_state(t, y)[: self.n]
        qd = self.velocities(t, y)
        return float(self._energy(t, tuple(q), tuple(qd), self._p)[0])

    def project_state(self, t: float, y: Sequence[float] | np.ndarray) -> np.ndarray:
        """The state with an algebraic junction solved exactly (Newton); other states unchanged."""
        y = np.array(y, dtype=float)
        if self.massless_junction and self.algebraic_junction:
            y[: self.n] = self._project_junction(t, y[: self.n], y[self.n :].tolist())
        return y

    # --- states and linearization ----------------------------------------------------------
    def equilibrium(self) -> np.ndarray:
        """The equilibrium coordinates with excitations and pivot motion off (a relative
        equilibrium in a rotating plane), refined by Newton's method on f(q, 0) = 0."""
        hook = self._definition.equilibrium
        q = np.asarray(hook(self.parameters, self.derived), dtype=float) if hook else np.zeros(self.n)
        base = self.unforced() if any(self.parameters[n] for n in self._forcing_names()) else self
        zero = np.zeros(self.n)
        for _ in range(50):
            f = base.forcing(0.0, q, zero)
            if not np.all(np.isfinite(f)):
                break
            J = base.stiffness_jacobian(0.0, q, zero)
            try:
                step = np.linalg.lstsq(J, -f, rcond=None)[0]
            except np.linalg.LinAlgError:
                break
            q = q + step
            if np.abs(step).max() <= 1e-14 * (1.0 + np.abs(q).max()):
                break
        return q

    def _forcing_names(self) -> list[str]:
        names = [n for n, p in self.parameter_info.items() if p.role == "forcing"]
        return names + list(self._compiled.meta["pivot"]["parameters"])

    def default_initial_state(self) -> np.ndarray:
        """The initial state of MODELS.md (the paper's, where it prints one)."""
        hook = self._definition.initial_state
        y = np.asarray(hook(self), dtype=float) if hook else np.zeros(self.state_size)
        return self.project_state(0.0, y)

    def linearization(self) -> Linearization:
        """Linearize the undamped, unforced equations about :meth:`equilibrium`:
        M0 = M(q0), K0 = −∂f/∂q(q0, 0); natural frequencies from the generalized eigenproblem
        K0 v = ω² M0 v (reduced by the junction constraint where the junction is massless)."""
        base = self.undamped().unforced()
        q0 = self.equilibrium()
        zero = np.zeros(self.n)
        M = base.mass_matrix(0.0, q0)
        K = -base.stiffness_jacobian(0.0, q0, zero)
        if self.massless_junction:
            n, G = self._n_vec, self._G
            P = G - np.outer(n, (n @ K @ G) / (n @ K @ n))
        else:
            P = np.eye(self.n)
        Mr, Kr = P.T @ M @ P, P.T @ K @ P
        Ms, Ks = (Mr + Mr.T) / 2, (Kr + Kr.T) / 2
        w2, vecs = _generalized_eigh(Ks, Ms)
        freqs = np.sqrt(np.clip(w2, 0.0, None)) * np.sign(w2)
        return Linearization(q0, Mr, Kr, P, freqs, P @ vecs)

    def natural_frequencies(self) -> np.ndarray:
        """Linear natural angular frequencies about the equilibrium, ascending."""
        return self.linearization().frequencies

    # --- geometry for display ---------------------------------------------------------------
    def point_positions(self, t: float, q: Sequence[float] | np.ndarray) -> dict[str, tuple[float, float]]:
        """Plane coordinates (x right, y down) of every named point."""
        flat = self._points(t, tuple(q), self._p)
        names = self._compiled.meta["points"]
        return {name: (flat[2 * i], flat[2 * i + 1]) for i, name in enumerate(names)}

    def point_positions_many(self, t: np.ndarray, q: np.ndarray) -> np.ndarray:
        """(P, N, 2) plane coordinates of every named point at N samples (q: (N, n))."""
        t = np.asarray(t, dtype=float)
        flat = self._compiled.vectorized["points"](t, tuple(np.asarray(q, dtype=float).T), self._p)
        out = np.array([np.broadcast_to(np.asarray(v, dtype=float), t.shape) for v in flat])
        return out.reshape(-1, 2, t.size).transpose(0, 2, 1)

    def body_angles_many(self, t: np.ndarray, q: np.ndarray) -> np.ndarray:
        """(B, N) angles of the rigid bodies (order of ``metadata["angles"]``) at N samples."""
        t = np.asarray(t, dtype=float)
        flat = self._compiled.vectorized["angles"](t, tuple(np.asarray(q, dtype=float).T), self._p)
        return np.array([np.broadcast_to(np.asarray(v, dtype=float), t.shape) for v in flat]).reshape(-1, t.size)

    def load_directions_many(self, t: np.ndarray, q: np.ndarray) -> np.ndarray:
        """(E, N, 2) in-plane unit directions of the force excitations at N samples."""
        t = np.asarray(t, dtype=float)
        flat = self._compiled.vectorized["load_directions"](t, tuple(np.asarray(q, dtype=float).T), self._p)
        out = np.array([np.broadcast_to(np.asarray(v, dtype=float), t.shape) for v in flat])
        return out.reshape(-1, 2, t.size).transpose(0, 2, 1)

    def energy_many(self, t: np.ndarray, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """Energy at N samples of coordinates q (N, n) and rates qd (N, n)."""
        t = np.asarray(t, dtype=float)
        out = self._compiled.vectorized["energy"](
            t, tuple(np.asarray(q, dtype=float).T), tuple(np.asarray(qd, dtype=float).T), self._p
        )[0]
        return np.broadcast_to(np.asarray(out, dtype=float), t.shape).copy()

    def excitation_values_many(self, t: np.ndarray) -> np.ndarray:
        """(N, E) values of the excitations at N times."""
        t = np.asarray(t, dtype=float)
        flat = self._compiled.vectorized["excitations"](t, self._p)
        return np.array([np.broadcast_to(np.asarray(v, dtype=float), t.shape) for v in flat]).reshape(-1, t.size).T

    def body_angles(self, t: float, q: Sequence[float] | np.ndarray) -> dict[str, float]:
        """Angles of the rigid bodies (from the downward vertical)."""
        return dict(zip(self._compiled.meta["angles"], self._angles(t, tuple(q), self._p)))

    def excitation_values(self, t: float) -> dict[str, float]:
        """Current value of every harmonic excitation."""
        return dict(zip((e.name for e in self.excitations), self._excitations(t, self._p)))

    def load_directions(self, t: float, q: Sequence[float] | np.ndarray) -> list[tuple[float, float]]:
        """Per excitation, the in-plane unit direction of a force (0, 0 for a moment)."""
        flat = self._load_directions(t, tuple(q), self._p)
        return [(flat[2 * i], flat[2 * i + 1]) for i in range(len(flat) // 2)]

    def frame_angle(self, t: float) -> float:
        """Angle of the rotating plane about the vertical at time t (0 for a fixed plane)."""
        return float(self.frame_angles(t))

    def frame_angles(self, t: Any) -> np.ndarray:
        """:meth:`frame_angle` at every time of an array."""
        rate = self._compiled.meta["frame_rate"]
        t = np.asarray(t, dtype=float)
        return np.zeros_like(t) if rate is None else float(self.parameters[rate]) * t

    @property
    def equations_text(self) -> dict[str, Any]:
        """M and f as text (sympy's ``sstr``), as derived."""
        return self._compiled.meta["equations"]

    @property
    def metadata(self) -> dict[str, Any]:
        """Plain-data description (bodies, springs, pivot, frame) for scene geometry."""
        return self._compiled.meta

    def notes(self) -> list[str]:
        """Remarks on this parameter set (e.g. what the paper's values imply)."""
        hook = self._definition.notes
        return list(hook(self.parameters, self.derived)) if hook else []

    def __repr__(self) -> str:
        return f"<Model {self.id} ({', '.join(self.coordinates)})>"

    def _repr_latex_(self) -> str:
        """In a notebook: the derived equations of motion."""
        from ._display import model_latex

        return model_latex(self)


def check_finite_state(model: Model, y: Sequence[float] | np.ndarray, what: str = "initial state") -> np.ndarray:
    """``y`` as a float array of the model's state size, or :class:`InputError`.

    Parameters
    ----------
    model : Model
        The model.
    y : sequence of float
        A state.
    what : str
        What the state is, for the message.

    Returns
    -------
    (state_size,) ndarray
        The state.
    """
    try:
        arr = np.asarray(y, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise InputError(f"{what} {y!r} is not a list of numbers") from None
    if arr.size != model.state_size:
        raise InputError(
            f"{what} has {arr.size} values; {model.id} needs {model.state_size}: {', '.join(model.state_names)}"
        )
    bad = [model.state_names[i] for i in range(arr.size) if not math.isfinite(arr[i])]
    if bad:
        raise InputError(f"{what}: {bad[0]} is not finite; allowed: any finite number")
    return arr


__all__ = ["Model", "Linearization", "check_finite_state"]
