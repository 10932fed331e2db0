"""The result of a multiple-scales analysis: modes, ordering, slow flow in every form, the
reconstructed approximate solution, and its text, LaTeX and JSON."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any

import numpy as np

from ..errors import InputError
from ..files import json_text
from ..models import Model
from ..solve import Trajectory
from ._approximate import Reconstruction
from ._labels import ModeLabel, mode_labels
from ._msm import Scales
from ._resonance import Resonance


@dataclass
class Asymptotic:
    """The multiple-scales analysis of one model with its parameter values.

    Attributes
    ----------
    model
        the analysed model.
    order
        the expansion order (η to ε^order, time scales T0..T_{order−1}).
    ordering
        ordering weight of each small parameter (damping, excitation amplitudes,
        pivot motion): it enters at ε^weight.
    modes
        mode shapes (n × r), each scaled so that its dominant coordinate has coefficient 1:
        q − q0 ≈ Σ_j modes[:, j] η_j.
    mode_names
        each mode's dominant coordinate.
    frequencies
        linear natural frequencies ω_j.
    q0
        the expansion point (equilibrium, or relative equilibrium in a rotating plane).
    table
        every near-resonance found (see :func:`resonances`), closest first.
    used
        the declared resonances (secular terms), in the order of their γ and σ.
    scales
        the raw solution (series).
    warnings
        undeclared small denominators met.
    ordering_label
        ``"modal"`` or ``"paper: …"`` (where the ordering comes from).
    reasons
        why ``resonances="auto"`` declared each relation it declared (relation → reason).
    cache_key
        the on-disk cache's key of this analysis (None: not cached); its slow-flow forms are
        cached beside it.
    """

    model: Model
    order: int
    ordering: dict[str, int]
    modes: np.ndarray
    mode_names: list[str]
    frequencies: np.ndarray
    q0: np.ndarray
    table: list[Resonance]
    used: list[Resonance]
    scales: Scales
    warnings: list[str] = field(default_factory=list)
    ordering_label: str = "modal"
    reasons: dict[str, str] = field(default_factory=dict)
    _recon: Reconstruction | None = None
    _forms: dict[str, Any] = field(default_factory=dict)
    cache_key: str | None = None

    # --- the modulation equations -------------------------------------------------------------
    @property
    def small_values(self) -> dict[str, float]:
        values = {**self.model.parameters, **self.model.derived}
        return {n: float(values[n]) for n in self.scales.small}

    def polar(self) -> Any:
        """The polar slow flow (a_j, γ_r) as a :class:`SlowFlow` of sympy expressions."""
        if "polar" not in self._forms:
            from ._slowflow import polar

            self._forms["polar"] = self._cached_form("polar", lambda: polar(self.scales, self.small_values))
        return self._forms["polar"]

    def cartesian(self) -> Any:
        """The Cartesian slow flow (p_j, q_j), or None when no autonomous one exists."""
        if "cartesian" not in self._forms:
            from ._slowflow import cartesian

            self._forms["cartesian"] = self._cached_form("cartesian", lambda: cartesian(self.scales, self.small_values))
        return self._forms["cartesian"]

    def _cached_form(self, name: str, derive: Callable[[], Any]) -> Any:
        """A slow-flow form from the on-disk cache beside the analysis (a pure function of what
        its key holds), else derived and stored there: the sympy work takes 0.1–0.3 s in a
        fresh process (Duffing's Cartesian form: 0.33 s), loading it under 1 ms."""
        from ._cache import load_form, store_form

        if self.cache_key is None:
            return derive()
        found, form = load_form(self.cache_key, name)
        if not found:
            form = derive()
            store_form(self.cache_key, name, form)
        return form

    def phase_eliminated(self) -> Any | None:
        """The steady-state (frequency-response) equation G = 0 with the phase eliminated, where
        the slow flow has one amplitude and one phase (see :func:`._slowflow.phase_eliminated`)."""
        from ._slowflow import phase_eliminated

        return phase_eliminated(self.polar())

    def solvability(self) -> list[tuple[int, int, Any]]:
        """(order m, mode j, 2iω_j D_m A_j as sympy) — the solvability conditions."""
        from ._slowflow import solvability

        return solvability(self.scales, self.small_values)

    # --- approximate solution -------------------------------------------------------------------
    @property
    def reconstruction(self) -> Reconstruction:
        if self._recon is None:
            self._recon = Reconstruction(self.scales, list(self.small_values.values()))
        return self._recon

    def mode_labels(self) -> list[ModeLabel]:
        """How figures name each mode's amplitude: the papers' a₃ for ψ₃'s mode, its unit and the
        dominant coordinate's share of the mode's kinetic energy (amplitudes a1, a2, … in order)."""
        return mode_labels(self.model, self.modes, self.mode_names, self.q0)

    def validity(self, A: np.ndarray) -> np.ndarray:
        """The validity figure ρ (see :mod:`._validity`) at complex amplitudes ``A`` (N, r) or
        (r,): believable where ρ < :data:`VALIDITY_LIMIT`."""
        if "validity" not in self._forms:
            from ._validity import Validity

            self._forms["validity"] = Validity(self.scales, list(self.small_values.values()))
        return self._forms["validity"](A)

    def modal_state(self, y: Sequence[float] | np.ndarray, t: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """Modal coordinates η and rates η' of a model state (mass-weighted projection, which
        ignores a massless junction's displacement along its null direction)."""
        y_arr = np.asarray(y, dtype=float)
        n = self.model.n
        M0 = self.model.mass_matrix(0.0, self.q0)
        T = self.modes
        G = T.T @ M0 @ T
        qd = self.model.velocities(t, y_arr) if self.model.massless_junction else y_arr[n : 2 * n]
        eta = np.linalg.solve(G, T.T @ M0 @ (y_arr[:n] - self.q0))
        rate = np.linalg.solve(G, T.T @ M0 @ qd)
        return eta, rate

    def response_ratios(self, excitation: str) -> dict[int, Fraction]:
        """Each mode in a declared relation whose steady motion oscillates at a rational multiple
        k of the excitation frequency named ``excitation``: mode index → k (1 at a primary
        resonance, 1/3 for a 1/3 subharmonic, 1/2 for the swing of a 2:1 pendulum forced at its
        spring). The motion's frequency is ω_j + λ_j (λ = Λσ, the Cartesian frame rates) written
        over the basis frequencies; a mode whose frequency keeps other terms is left out."""
        from ._expand import frequency_basis
        from ._slowflow import phase_rates

        sc = self.scales
        L = phase_rates(sc)
        basis = list(frequency_basis(self.model))
        if L is None or excitation not in basis or not sc.relations:
            return {}
        R = np.array(sc.relations, dtype=float).reshape(len(sc.relations), -1)
        column = sc.r + basis.index(excitation)
        out: dict[int, Fraction] = {}
        for j in range(sc.r):
            if not np.any(R[:, j]):
                continue
            c = np.eye(R.shape[1])[j] + L[j] @ R
            if np.all(np.abs(np.delete(c, column)) < 1e-9) and c[column] > 0:
                out[j] = Fraction(float(c[column])).limit_denominator(12)
        return out

    def steady_coordinates(self, t: np.ndarray, modes: Sequence[int], x: np.ndarray) -> np.ndarray:
        """q(t) (N, len(t), coordinates) of the reconstructed motion at each fixed point x (N, 2k)
        = (p, q) of the Cartesian slow flow in the k ``modes`` (the p's first; the others at rest):
        A_j(t) = ½ (p_j − i q_j) e^{iλ_j t}, λ = Λσ the frame rates at the analysed parameters, so
        the motion holds the forced, non-resonant response too (a subharmonic's Λ cos Ωt)."""
        from ._slowflow import phase_rates

        sc = self.scales
        L = phase_rates(sc)
        if L is None:
            raise InputError("the declared resonances have dependent mode parts: no Cartesian steady state")
        sigma = np.array([float(np.dot(rel, sc.frequencies)) for rel in sc.relations])
        X = np.atleast_2d(np.asarray(x, dtype=float))
        k = len(modes)
        c = np.zeros((len(X), sc.r), dtype=complex)
        c[:, list(modes)] = 0.5 * (X[:, :k] - 1j * X[:, k : 2 * k])
        eta, z = self.reconstruction.steady(c, L @ sigma if len(sigma) else np.zeros(sc.r), t)
        q = self.q0 + eta @ self.modes.T
        if self.model.massless_junction:
            q = q + z[..., None] * self.model.junction_direction
        return q

    def states(
        self, t: np.ndarray, A: np.ndarray, modal: tuple[np.ndarray, np.ndarray] | None = None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(y in the model's state layout, q, q') of the reconstruction at ``t`` for amplitudes ``A``
        (``modal``: its η and η' at ``t`` where already evaluated)."""
        rec = self.reconstruction
        eta, rate = rec.modal(t, A) if modal is None else modal
        q = self.q0 + eta @ self.modes.T
        qd = rate @ self.modes.T
        model = self.model
        if model.massless_junction:
            nvec, G = model.junction_direction, model.junction_rate_basis
            z, zd = rec.junction(t, A)
            q = q + np.outer(z, nvec)
            qd = qd + np.outer(zd, nvec)
            basis = np.column_stack([G, nvec])
            u = np.linalg.solve(basis, qd.T).T[:, : G.shape[1]]
            return np.hstack([q, u]), q, qd
        return np.hstack([q, qd]), q, qd

    def modulation(self, t: Sequence[float] | np.ndarray, y0: Sequence[float] | np.ndarray | None = None) -> np.ndarray:
        """The slow flow alone: complex amplitudes A_j(t) (len(t), r) matched to the state ``y0``
        at ``t[0]`` (default: the model's default initial state); a_j = 2|A_j| in the unit of mode
        j's dominant coordinate, β_j = arg A_j. Much cheaper than :meth:`approximate`, which also
        evaluates the series of the motion."""
        t = np.asarray(t, dtype=float)
        if t.ndim != 1 or len(t) < 1 or not np.all(np.isfinite(t)):
            raise InputError("t must be a finite 1-D grid of times")
        start = self.model.default_initial_state() if y0 is None else np.asarray(y0, dtype=float)
        eta0, rate0 = self.modal_state(start, float(t[0]))
        rec = self.reconstruction
        return rec.integrate(t, rec.match(float(t[0]), eta0, rate0))

    def approximate(
        self, t: Sequence[float] | np.ndarray, y0: Sequence[float] | np.ndarray | None = None
    ) -> Trajectory:
        """The approximate motion on the grid ``t``, its slow flow started from amplitudes matched
        to the state ``y0`` at ``t[0]`` (default: the model's default initial state).

        ``extra`` holds ``amplitudes`` a_j(t), ``phases`` β_j(t) (rad), ``A`` (complex) and
        ``modal`` η_j(t).
        """
        t = np.asarray(t, dtype=float)
        A = self.modulation(t, y0)
        modal = self.reconstruction.modal(t, A)
        eta = modal[0]
        y, q, qd = self.states(t, A, modal)
        ok = np.all(np.isfinite(y), axis=1)
        status, message = 0, f"multiple scales, order {self.order}"
        if not ok.all():
            last = int(np.argmin(ok))
            t, y, q, qd, A, eta = t[:last], y[:last], q[:last], qd[:last], A[:last], eta[:last]
            status, message = -1, f"the slow flow diverged at t = {t[-1] if len(t) else 0:g}"
        names = self.model.state_names
        return Trajectory(
            t=t,
            y=y,
            q=q,
            qd=qd,
            names=names,
            coordinates=self.model.coordinates,
            model_id=self.model.id,
            parameters=dict(self.model.parameters),
            status=status,
            message=message,
            method=f"multiple scales (order {self.order})",
            settings={"order": self.order},
            time_unit=self.model.time_unit,
            units=tuple(c.unit for c in self.model.coordinate_info),
            extra={
                "amplitudes": 2 * np.abs(A),
                "phases": np.angle(A),
                "A": A,
                "modal": eta,
                "mode_names": list(self.mode_names),
                "mode_labels": self.mode_labels(),
                "validity": self.validity(A) if len(A) else np.zeros(0),
            },
        )

    # --- output -------------------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        """The JSON document of ``pendviz asymptotic --json``."""
        import sympy as sp

        polar = self.polar()
        cart = self.cartesian()
        used_rel = {r.relation for r in self.used}
        out: dict[str, Any] = {
            "model": self.model.id,
            "order": self.order,
            "ordering": {
                "name": self.ordering_label,
                "modes": (
                    "exact linear modes (generalized eigenproblem of M0, K0)"
                    if self.ordering_label == "modal"
                    else "modes of the linear system without the structural small parameters"
                )
                + ", each scaled to a unit dominant coordinate",
                "weights": dict(self.ordering),
                "meaning": "a small parameter of weight w enters at ε^w; coordinates at ε",
            },
            "frequencies": [float(w) for w in self.frequencies],
            "modes": {n: [float(x) for x in self.modes[:, j]] for j, n in enumerate(self.mode_names)},
            "coordinates": list(self.model.coordinates),
            "equilibrium": [float(x) for x in self.q0],
            "resonances": [
                {
                    "kind": r.kind,
                    "relation": r.relation,
                    "detuning": r.detuning,
                    "used": r.relation in used_rel,
                    **({"why": self.reasons[r.relation]} if r.relation in self.reasons else {}),
                }
                for r in self.table
            ]
            + [
                {
                    "kind": r.kind,
                    "relation": r.relation,
                    "detuning": r.detuning,
                    "used": True,
                    **({"why": self.reasons[r.relation]} if r.relation in self.reasons else {}),
                }
                for r in self.used
                if r.relation not in {x.relation for x in self.table}
            ],
            "slow_flow": {
                "form": "polar: A_j = a_j/2 exp(i beta_j), gamma_k = sigma_k t + sum_l r_kl beta_l",
                "variables": polar.variables,
                "parameters": polar.parameters,
                "equations": {v: sp.sstr(e, full_prec=True) for v, e in polar.equations.items()},
                "relations": [r.relation for r in self.used],
            },
            "warnings": list(self.warnings),
        }
        from ._slowflow import phase_eliminated

        G = phase_eliminated(polar)
        if G is not None:
            out["slow_flow"]["phase_eliminated"] = sp.sstr(G, full_prec=True) + " = 0"
        if cart is not None:
            out["cartesian"] = {
                "form": "A_j = (p_j - i q_j)/2 exp(i lambda_j t)",
                "variables": cart.variables,
                "parameters": cart.parameters,
                "equations": {v: sp.sstr(e, full_prec=True) for v, e in cart.equations.items()},
            }
        return out

    def to_json(self) -> str:
        return json_text(self.to_dict(), ensure_ascii=False)

    def _repr_latex_(self) -> str:
        """In a notebook: the modulation equations (polar, and Cartesian where it exists)."""
        body = "\n".join(line for line in self.latex().splitlines() if not line.startswith("%"))
        return body.replace(r"\begin{align}", r"$$\begin{aligned}").replace(r"\end{align}", r"\end{aligned}$$")

    def latex(self) -> str:
        """The modulation equations (polar, and Cartesian where it exists) as a LaTeX document body."""
        import sympy as sp

        lines = [f"% pendviz asymptotic {self.model.id}, order {self.order}"]
        for form in (self.polar(), self.cartesian()):
            if form is None:
                continue
            lines.append(r"\begin{align}")
            rows = []
            for v in form.variables:
                lhs = sp.latex(sp.Symbol(v))
                rhs = sp.latex(sp.N(form.equations[v], 6))
                rows.append(rf"\dot{{{lhs}}} &= {rhs}")
            lines.append(" \\\\\n".join(rows))
            lines.append(r"\end{align}")
        return "\n".join(lines) + "\n"

    def text(self) -> str:
        """A readable report: modes, resonances, ordering, modulation equations, warnings."""
        import sympy as sp

        out = [f"{self.model.id}: multiple scales to order {self.order}", "", "linear modes (q − q0 ≈ Σ mode·η):"]
        for j, n in enumerate(self.mode_names):
            shape = ", ".join(f"{c}:{x:+.4g}" for c, x in zip(self.model.coordinates, self.modes[:, j]))
            out.append(f"  {j + 1}. ω = {self.frequencies[j]:.6g}  ({n})  [{shape}]")
        out.append("")
        out.append(
            "ordering: "
            + (", ".join(f"{k}: ε^{v}" for k, v in self.ordering.items()) or "no small parameters")
            + ("" if self.ordering_label == "modal" else f"  ({self.ordering_label})")
        )
        out.append(
            "resonances used: "
            + ("; ".join(f"{r.relation} (σ = {r.detuning:+.4g}, {r.kind})" for r in self.used) or "none (non-resonant)")
        )
        for rel, why in self.reasons.items():
            out.append(f"  declared {rel}: {why}")
        out.append("")
        polar = self.polar()
        out.append(
            "slow flow (polar; A_j = a_j/2·exp(iβ_j)" + (", γ_k = σ_k t + Σ r_kl β_l" if self.used else "") + "):"
        )
        for v in polar.variables:
            out.append(f"  d{v}/dt = {sp.sstr(sp.N(polar.equations[v], 6))}")
        if polar.parameters:
            out.append("  with " + ", ".join(f"{k} = {v:.6g}" for k, v in polar.parameters.items()))
        for w in self.warnings:
            out.append(f"warning: {w}")
        return "\n".join(out)


# --- building ------------------------------------------------------------------------------------
