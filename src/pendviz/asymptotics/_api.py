"""``pendviz.asymptotic``: the multiple-scales analysis of a model, from its derived equations to
the modulation equations and the approximate solution."""

from __future__ import annotations

import hashlib
import json
import math
import pickle
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import InputError
from ..files import write_bytes_atomic
from ..models import Model
from ..solve import Trajectory
from ._approximate import Reconstruction
from ._expand import frequency_basis
from ._msm import Scales, multiple_scales
from ._resonance import Resonance, excitation_frequencies, mode_names, names_by_share
from ._resonance import resonances as find_resonances

AUTO_WITHIN = 0.05
"""``resonances="auto"`` declares every near-resonance whose relative detuning is below this."""

ORDERS = (2, 3, 4, 5)

PAPER_ORDERINGS: dict[str, tuple[dict[str, int], list[str], str]] = {
    "trbp": (
        {
            "B1": 1,
            "B2": 1,
            "B3": 1,
            "N1": 1,
            "M1": 1,
            "k23": 1,
            "S1": 1,
            "S2": 1,
            "C1": 1,
            "C2": 1,
            "C3": 1,
            "mu1": 1,
            "mu2": 1,
            "f1": 3,
            "f2": 3,
            "f3": 3,
        },
        ["P1 ≈ ω[psi1]", "P2 ≈ ω[psi2]", "P3 ≈ ω[psi3]"],
        "seed 000 eq (14): B, N, M, S and the damping groups of order ε, the moments of order ε³, "
        "about the uncoupled frequencies 1, ω, ϖ (k23 = N₁M₂/N₂ is the 2–3 coupling)",
    )
}
"""Orderings printed in the seed papers: weights, the resonances they treat, and where they come from."""

MISSING_ORDERINGS: dict[str, str] = {
    "triple-pendulum": "seed 001's scalings (its eqs. 15–18, 'Considering that: …') are lost in the text",
    "series-springs": "seed 002's 'Assumptions on smallness are expressed as follows:' is followed by no equation "
    "in the text",
    "spring-pendulum": "seed 003's text keeps no multiple-scales section",
    "rotating-spring-pendulum": "seed 004 solves numerically, with no ordering",
}
"""Why a seed model has no paper ordering: the smallness assumptions did not survive in the seed's text."""


@dataclass
class Asymptotic:
    """The multiple-scales analysis of one model with its parameter values.

    Attributes:
        model: the analysed model.
        order: the expansion order (η to ε^order, time scales T0..T_{order−1}).
        ordering: ordering weight of each small parameter (damping, excitation amplitudes,
            pivot motion): it enters at ε^weight.
        modes: mode shapes (n × r), each scaled so that its dominant coordinate has coefficient 1:
            q − q0 ≈ Σ_j modes[:, j] η_j.
        mode_names: each mode's dominant coordinate.
        frequencies: linear natural frequencies ω_j.
        q0: the expansion point (equilibrium, or relative equilibrium in a rotating plane).
        table: every near-resonance found (see :func:`resonances`), closest first.
        used: the declared resonances (secular terms), in the order of their γ and σ.
        scales: the raw solution (series).
        warnings: undeclared small denominators met.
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
    """``"modal"`` or ``"paper: …"`` (where the ordering comes from)."""
    _recon: Reconstruction | None = None
    _forms: dict[str, Any] = field(default_factory=dict)

    # --- the modulation equations -------------------------------------------------------------
    @property
    def small_values(self) -> dict[str, float]:
        values = {**self.model.parameters, **self.model.derived}
        return {n: float(values[n]) for n in self.scales.small}

    def polar(self) -> Any:
        """The polar slow flow (a_j, γ_r) as a :class:`SlowFlow` of sympy expressions."""
        if "polar" not in self._forms:
            from ._slowflow import polar

            self._forms["polar"] = polar(self.scales, self.small_values)
        return self._forms["polar"]

    def cartesian(self) -> Any:
        """The Cartesian slow flow (p_j, q_j), or None when no autonomous one exists."""
        if "cartesian" not in self._forms:
            from ._slowflow import cartesian

            self._forms["cartesian"] = cartesian(self.scales, self.small_values)
        return self._forms["cartesian"]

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

    def modal_state(self, y: Sequence[float], t: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """Modal coordinates η and rates η' of a model state (mass-weighted projection, which
        ignores a massless junction's displacement along its null direction)."""
        y = np.asarray(y, dtype=float)
        n = self.model.n
        M0 = self.model.mass_matrix(0.0, self.q0)
        T = self.modes
        G = T.T @ M0 @ T
        qd = self.model.velocities(t, y) if self.model.massless_junction else y[n : 2 * n]
        eta = np.linalg.solve(G, T.T @ M0 @ (y[:n] - self.q0))
        rate = np.linalg.solve(G, T.T @ M0 @ qd)
        return eta, rate

    def states(self, t: np.ndarray, A: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(y in the model's state layout, q, q') of the reconstruction at ``t`` for amplitudes ``A``."""
        rec = self.reconstruction
        eta, rate = rec.modal(t, A)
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

    def approximate(self, t: Sequence[float], y0: Sequence[float] | None = None) -> Trajectory:
        """The approximate motion on the grid ``t``, its slow flow started from amplitudes matched
        to the state ``y0`` at ``t[0]`` (default: the model's default initial state).

        ``extra`` holds ``amplitudes`` a_j(t), ``phases`` β_j(t) (rad), ``A`` (complex) and
        ``modal`` η_j(t).
        """
        t = np.asarray(t, dtype=float)
        if t.ndim != 1 or len(t) < 1 or not np.all(np.isfinite(t)):
            raise InputError("t must be a finite 1-D grid of times")
        y0 = self.model.default_initial_state() if y0 is None else np.asarray(y0, dtype=float)
        eta0, rate0 = self.modal_state(y0, float(t[0]))
        rec = self.reconstruction
        A0 = rec.match(float(t[0]), eta0, rate0)
        A = rec.integrate(t, A0)
        eta, _ = rec.modal(t, A)
        y, q, qd = self.states(t, A)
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
            extra={
                "amplitudes": 2 * np.abs(A),
                "phases": np.angle(A),
                "A": A,
                "modal": eta,
                "mode_names": list(self.mode_names),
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
                {"kind": r.kind, "relation": r.relation, "detuning": r.detuning, "used": r.relation in used_rel}
                for r in self.table
            ]
            + [
                {"kind": r.kind, "relation": r.relation, "detuning": r.detuning, "used": True}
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
        return json.dumps(self.to_dict(), indent=1, ensure_ascii=False)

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
def _unit_modes(model: Model) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    lin = model.linearization()
    T = lin.modes.copy()
    for j in range(T.shape[1]):
        T[:, j] /= T[int(np.argmax(np.abs(T[:, j]))), j]
    return lin.q0, T, lin.frequencies


_TERM = re.compile(r"^\s*(\d*)\s*[*·]?\s*(.+?)\s*$")


def parse_relation(
    text: str, modes: Sequence[str], excitations: Sequence[str]
) -> tuple[dict[str, int], dict[str, int]]:
    """``"Omega ≈ omega[x]"``, ``"ω[xi] = 2*ω[phi]"`` → (mode coefficients, excitation coefficients)."""
    parts = re.split(r"≈|==|=|~", text)
    if len(parts) != 2:
        raise InputError(f"resonance {text!r} is not a relation; allowed: e.g. 'Omega ≈ ω[x]' or 'ω[a] = 2·ω[b]'")
    m: dict[str, int] = {}
    k: dict[str, int] = {}
    for sign, side in ((1, parts[0]), (-1, parts[1])):
        for term in re.split(r"\+", side.replace("-", "+-")):
            term = term.strip()
            if not term or term == "0":
                continue
            s = sign
            if term.startswith("-"):
                s, term = -s, term[1:]
            match = _TERM.match(term)
            assert match is not None
            c = int(match.group(1) or 1) * s
            name = match.group(2)
            mode = re.fullmatch(r"(?:ω|omega|w)\[(.+)\]", name)
            if mode:
                if mode.group(1) not in modes:
                    raise InputError(
                        f"resonance {text!r}: mode {mode.group(1)!r} is unknown; allowed: "
                        + ", ".join(f"ω[{x}]" for x in modes)
                    )
                m[mode.group(1)] = m.get(mode.group(1), 0) + c
            elif name in excitations:
                k[name] = k.get(name, 0) + c
            else:
                raise InputError(
                    f"resonance {text!r}: {name!r} is neither a mode nor an excitation "
                    f"frequency of the model; allowed: " + ", ".join([f"ω[{x}]" for x in modes] + list(excitations))
                )
    if not any(m.values()):
        raise InputError(f"resonance {text!r} involves no mode")
    return {a: b for a, b in m.items() if b}, {a: b for a, b in k.items() if b}


def _as_resonance(m: dict[str, int], k: dict[str, int], freqs: dict[str, float], exc: dict[str, float]) -> Resonance:
    from ._resonance import _kind, _text

    sigma = sum(c * freqs[n] for n, c in m.items()) + sum(c * exc[n] for n, c in k.items())
    scale = max([abs(c) * freqs[n] for n, c in m.items()] + [abs(c) * exc[n] for n, c in k.items()])
    return Resonance(_kind(m, k), _text(m, k), m, k, sigma, abs(sigma) / scale if scale else 0.0)


def _vector(res: Resonance, modes: Sequence[str], exc: Sequence[str]) -> np.ndarray:
    return np.array([res.modes.get(n, 0) for n in modes] + [res.excitations.get(n, 0) for n in exc], dtype=int)


def _small_parameters(model: Model) -> dict[str, str]:
    """Small parameter → what it belongs to: "damping", or the excitation frequency it drives."""
    out: dict[str, str] = {}
    for n, p in model.parameter_info.items():
        if p.role == "damping":
            out[n] = "damping"
    for e in model.excitations:
        out[e.amplitude] = e.frequency
    pivot = model.metadata["pivot"]
    freqs = pivot.get("frequencies", [])
    for n in pivot["parameters"]:
        out[n] = freqs[0] if freqs else "pivot"
    for n, p in model.parameter_info.items():
        if p.role == "forcing" and n not in out:
            out[n] = "forcing"
    return out


def default_ordering(used: Sequence[Resonance], small: Mapping[str, str], order: int) -> dict[str, int]:
    """Ordering weights: damping at ε^(s−1) and each excitation at the weakest order that still
    makes its resonance secular at ε^s, where s = 2 with a quadratic internal resonance and 3
    otherwise (weak, non-resonant excitations at ε^s)."""
    quadratic = any(not r.excitations and sum(abs(c) for c in r.modes.values()) == 3 for r in used)
    s = min(order, 2 if quadratic else 3)
    out: dict[str, int] = {}
    for name, owner in small.items():
        if owner == "damping":
            out[name] = max(1, s - 1)
            continue
        w = s
        for r in used:
            k = abs(r.excitations.get(owner, 0))
            if k:
                m = sum(abs(c) for c in r.modes.values())
                w = min(w, max(1, (s - m + 1) // k))
        out[name] = w
    return out


def _unperturbed_modes(
    model: Model, q0: np.ndarray, structural: Mapping[str, int]
) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[str]]:
    """Modes, frequencies, modal masses and names of the linear part without the structural
    small parameters (a paper's "uncoupled" system)."""
    from scipy.linalg import eigh

    from ._expand import expand, linear_part

    ex = expand(model, np.eye(model.n), q0, {k: 1 for k in structural}, 1, normalize=np.ones(model.n))
    Mm, Cm, Km = linear_part(ex)
    w2, vecs = eigh((Km + Km.T) / 2, (Mm + Mm.T) / 2)
    if np.any(w2 <= 0):
        raise InputError(f"model {model.id}: without {', '.join(structural)} the linear system is not oscillatory")
    T = vecs.copy()
    for j in range(T.shape[1]):
        T[:, j] /= T[int(np.argmax(np.abs(T[:, j]))), j]
    return T, np.sqrt(w2), np.diag(T.T @ Mm @ T), names_by_share(T, Mm, model.coordinates)


def asymptotic(
    model: Model,
    *,
    resonances: str | Sequence[str | Resonance] = "auto",
    order: int = 3,
    ordering: str | Mapping[str, int] | None = None,
    weights: Mapping[str, int] | None = None,
    within: float = 0.1,
    use_cache: bool = True,
) -> Asymptotic:
    """Multiple scales for ``model`` about its equilibrium.

    Args:
        model: any pendviz model with a stable equilibrium; a massless junction is eliminated
            order by order from its balance (algebraic, or first-order with junction dampers).
        resonances: ``"auto"`` declares the near-resonances with relative detuning below
            :data:`AUTO_WITHIN`, closest first, as long as they stay independent in their mode
            parts (at most one modified phase per mode, so a Cartesian form exists); ``"none"`` or ``[]`` the
            non-resonant case; or relations such as ``"Omega ≈ ω[x]"``, ``"ω[xi] = 2·ω[phi]"``, or
            :class:`Resonance` objects of :func:`resonances`.
        order: expansion order, 2 to 5 (3: cubic nonlinearities and three time scales).
        ordering: ``None``/``"modal"`` (exact linear modes, damping and excitations ordered from
            the resonances), ``"paper"`` (the seed paper's ordering, see :data:`PAPER_ORDERINGS`;
            its resonances too unless given), or weights to override (parameter → weight ≥ 1). A
            weight on a structural parameter (inertia, coupling, stiffness group) makes it a
            perturbation: the modes are then those of the linear system without it.
        weights: weights applied on top of ``ordering`` (e.g. ``ordering="paper"`` with one change).
        within: relative detuning up to which near-resonances are listed in the table.
        use_cache: reuse a solution cached on disk for the same model, values and options.
    """
    if order not in ORDERS:
        raise InputError(f"order={order!r} is not supported; allowed: {', '.join(map(str, ORDERS))}")
    label = "modal"
    if isinstance(ordering, str):
        if ordering == "modal":
            ordering = None
        elif ordering == "paper":
            if model.id not in PAPER_ORDERINGS:
                why = f" ({MISSING_ORDERINGS[model.id]})" if model.id in MISSING_ORDERINGS else ""
                raise InputError(
                    f"ordering='paper': no printed ordering is known for {model.id}{why}; allowed: "
                    f"'modal', a dict of weights, or 'paper' for {', '.join(PAPER_ORDERINGS)}"
                )
            weights_p, relations_p, label = PAPER_ORDERINGS[model.id]
            ordering = dict(weights_p)
            if isinstance(resonances, str) and resonances == "auto":
                resonances = list(relations_p)
            label = "paper: " + label
        else:
            raise InputError(f"ordering={ordering!r} is unknown; allowed: 'modal', 'paper' or a dict of weights")
    if weights:
        ordering = {**(ordering or {}), **weights}
    small_all = _small_parameters(model)
    values = {**model.parameters, **model.derived}
    structural = {k: v for k, v in (ordering or {}).items() if k not in small_all}
    for k in structural:
        if k not in values:
            raise InputError(
                f"ordering: {k!r} is not a small parameter of {model.id}; allowed: "
                f"{', '.join(small_all) or 'none'}, or any parameter as a structural perturbation"
            )
    if structural and getattr(model, "massless_junction", False):
        raise InputError("structural small parameters are not supported with a massless junction")
    if structural:
        q0 = model.equilibrium()
        T, freqs, masses, names = _unperturbed_modes(model, q0, structural)
        normalize = masses
    else:
        q0, T, freqs = _unit_modes(model)
        names = mode_names(model)
        normalize = None
    if np.any(freqs <= 0):
        raise InputError(
            f"model {model.id}: the equilibrium is not stable (ω² = {np.round(np.sign(freqs) * freqs**2, 6)}); "
            "multiple scales needs oscillatory linear modes"
        )
    exc = {**frequency_basis(model), **excitation_frequencies(model)}
    table = find_resonances(model, within=within, frequencies=freqs, modes=names)
    fmap = dict(zip(names, freqs))
    if isinstance(resonances, str):
        if resonances == "auto":
            candidates = [
                r
                for r in table
                if r.relative <= AUTO_WITHIN
                and sum(abs(c) for c in (*r.modes.values(), *r.excitations.values())) <= order + 1
            ]
        elif resonances in ("none", ""):
            candidates = []
        else:
            candidates = [_as_resonance(*parse_relation(x, names, list(exc)), fmap, exc) for x in resonances.split(";")]
    else:
        candidates = []
        for x in resonances:
            if isinstance(x, Resonance):
                candidates.append(x)
            else:
                candidates.append(_as_resonance(*parse_relation(str(x), names, list(exc)), fmap, exc))
    basis_names = list(frequency_basis(model))
    for r in candidates:
        for k in r.excitations:
            if k not in basis_names:
                raise InputError(f"resonance {r.relation!r}: {k} does not drive the equations")
    used: list[Resonance] = []
    vectors: list[np.ndarray] = []
    auto = isinstance(resonances, str) and resonances == "auto"
    for r in candidates:
        v = _vector(r, names, basis_names)
        trial = np.array(vectors + [v])
        modal = trial[:, : len(names)]
        if np.linalg.matrix_rank(trial) == len(trial) and (not auto or np.linalg.matrix_rank(modal) == len(trial)):
            used.append(r)
            vectors.append(v)
        elif not auto:
            raise InputError(f"resonance {r.relation!r} depends on the others declared; declare independent relations")
    small = small_all
    weights = default_ordering(used, small, order)
    from ._msm import _Lattice

    lattice = _Lattice(vectors, len(names) + len(basis_names))
    for name, owner in small.items():
        if weights.get(name) == 1 and owner in basis_names:
            ef = np.zeros(len(names) + len(basis_names), dtype=int)
            ef[len(names) + basis_names.index(owner)] = 1
            for j in range(len(names)):
                ej = np.zeros_like(ef)
                ej[j] = 1
                if lattice.coordinates(ef - ej) is not None or lattice.coordinates(ef + ej) is not None:
                    weights[name] = min(2, order)  # resonant with a mode: not at first order
    for k, v in (ordering or {}).items():
        if not isinstance(v, (int, np.integer)) or not 1 <= int(v) <= order:
            raise InputError(f"ordering: {k}={v!r} is not allowed; allowed: an integer weight in [1, {order}]")
        weights[k] = int(v)
    weights = {k: w for k, w in weights.items() if values.get(k, 0.0) != 0.0}

    key = _cache_key(model, order, weights, vectors)
    scales = _load_cached(key) if use_cache else None
    if scales is None:
        from ._expand import expand

        try:
            ex = expand(model, T, q0, weights, order, junction=_junction_direction(model), normalize=normalize)
            scales = multiple_scales(ex, freqs, vectors, order, names)
        except (ValueError, KeyError) as e:  # what the model or the ordering does not allow, in one line
            raise InputError(f"model {model.id}: {str(e).strip(chr(39))}") from None
        if use_cache:
            _store_cached(key, scales)
    return Asymptotic(
        model,
        order,
        {k: weights[k] for k in scales.small},
        T,
        names,
        freqs,
        q0,
        table,
        used,
        scales,
        list(scales.warnings),
        ordering_label=label,
    )


def _junction_direction(model: Model) -> np.ndarray | None:
    return model.junction_direction if getattr(model, "massless_junction", False) else None


def _cache_key(model: Model, order: int, weights: Mapping[str, int], vectors: Sequence[np.ndarray]) -> str:
    from pathlib import Path

    h = hashlib.sha256()
    here = Path(__file__).parent
    for f in sorted(here.glob("*.py")):
        h.update(f.read_bytes())
    h.update(json.dumps(model.metadata["srepr"], sort_keys=True).encode())
    h.update(
        json.dumps(
            {"p": model.parameters, "order": order, "w": dict(weights), "rel": [v.tolist() for v in vectors]},
            sort_keys=True,
        ).encode()
    )
    return h.hexdigest()[:24]


def _cache_path(key: str) -> Any:
    from ..mechanics import cache_dir

    return cache_dir() / "asymptotic" / f"{key}.pkl"


def _load_cached(key: str) -> Scales | None:
    path = _cache_path(key)
    try:
        with open(path, "rb") as f:
            obj = pickle.load(f)
        return obj if isinstance(obj, Scales) else None
    except (OSError, pickle.PickleError, EOFError, AttributeError):
        return None


def _store_cached(key: str, scales: Scales) -> None:
    path = _cache_path(key)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        write_bytes_atomic(path, pickle.dumps(scales))
    except OSError:
        pass  # an unwritable cache only costs speed


def accuracy(approx: Trajectory, run: Trajectory) -> dict[str, dict[str, float]]:
    """RMS and max error of an approximate run against a numerical one on the same grid, per
    coordinate, and relative to the numerical run's RMS deviation from its mean."""
    n = min(len(approx), len(run))
    if n == 0:
        return {}
    out: dict[str, dict[str, float]] = {}
    for i, c in enumerate(run.coordinates):
        err = approx.q[:n, i] - run.q[:n, i]
        ref = run.q[:n, i] - run.q[:n, i].mean()
        rms_ref = float(np.sqrt(np.mean(ref**2))) or math.nan
        rms = float(np.sqrt(np.mean(err**2)))
        out[c] = {"rms": rms, "max": float(np.abs(err).max()), "relative_rms": rms / rms_ref}
    return out
