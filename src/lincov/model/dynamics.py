"""The dynamics matrix F and the noise matrix Q as lists of non-zero blocks.

Platform error dynamics (thesis 3.1, 3.2):
    orbiters and vehicles with a central body:  e_r' = e_v,  e_v' = G_R e_r + u_v + sum(velocity errors)
    free-space vehicles:                        e_r' = e_v,  e_v' = u_v + sum(velocity errors)
    rovers (errors in the body frame):          e_r' = e_v,  e_v' = u_v + R(t)' sum(velocity errors)
    beacons (position error fixed in the body frame): e_r' = 0
Sensor error terms (LANGUAGE.md section 5): a linear ``rate`` (+ ``noise``), a
first-order Gauss-Markov process ``x' = -x/tau + u`` with intensity
``2 sigma^2 / tau`` (steady-state sigma), a random walk, or a constant.
Entries are collected per (row group, column group) and emitted as one dense
block each (thesis 2.5.2, figure 2-2); blocks free of signals and time are
marked constant (thesis 4.4.1: set once at initialization).
"""
from __future__ import annotations

from collections import defaultdict

import sympy as sp

from lincov import expr as ex
from lincov.model.expressions import build_in, fail, make_scope
from lincov.model.layout import Layout, coupled_target
from lincov.model.problem import Block, T
from lincov.model.signals import World
from lincov.spec.mission import ErrorTerm, Manifestation, Mission


class BlockMatrix:
    """Sparse accumulation of a symbolic n x n matrix by state group."""

    def __init__(self, layout: Layout):
        self.layout = layout
        self.entries: dict[tuple[int, int], sp.Expr] = defaultdict(lambda: sp.Integer(0))
        self.labels: dict[tuple[str, str], str] = {}

    def add(self, row_path: str, col_path: str, value, label: str):
        rg, cg = self.layout.group(row_path), self.layout.group(col_path)
        m = sp.Matrix(value) if isinstance(value, sp.MatrixBase) else None
        for i in range(rg.size):
            for j in range(cg.size):
                v = m[i, j] if m is not None else (value if i == j else 0)
                if v != 0:
                    self.entries[(rg.start + i, cg.start + j)] += v
        self.labels.setdefault((row_path, col_path), label)

    def blocks(self, signal_symbols: set) -> tuple[Block, ...]:
        out = []
        time_like = signal_symbols | {T}
        for (rp, cp), label in self.labels.items():
            rg, cg = self.layout.group(rp), self.layout.group(cp)
            M = sp.zeros(rg.size, cg.size)
            for i in range(rg.size):
                for j in range(cg.size):
                    M[i, j] = self.entries.get((rg.start + i, cg.start + j), 0)
            if all(x == 0 for x in M):
                continue
            constant = not (M.free_symbols & time_like)
            out.append(Block(rg.start, cg.start, sp.ImmutableMatrix(M), constant, label))
        return tuple(out)


def _diag(value, size: int):
    if isinstance(value, sp.MatrixBase):
        return sp.ImmutableMatrix(sp.diag(*list(value)))
    return sp.ImmutableMatrix(sp.eye(size) * value) if size > 1 else sp.ImmutableMatrix([[value]])


def term_symbols(m: Manifestation, term: str, t: ErrorTerm):
    base = f"{m.path}.{term}"
    if t.shape == 3:
        return sp.ImmutableMatrix([sp.Symbol(f"{base}[{k}]", real=True) for k in range(3)])
    return sp.Symbol(base, real=True)


def error_values(mission: Mission, m: Manifestation, prefix: str = "") -> dict:
    """Error-term names of a manifestation as symbols; terms outside ``model`` are 0
    (issue 3: removed terms' references are dropped)."""
    sensor = mission.sensors[m.sensor]
    values = {}
    for name, t in sensor.error_terms.items():
        key = f"{prefix}{name}"
        if name in m.model:
            values[key] = term_symbols(m, name, t)
        else:
            values[key] = sp.ImmutableMatrix([0, 0, 0]) if t.shape == 3 else sp.Integer(0)
    return values


def parameter_values(mission: Mission, m: Manifestation) -> dict:
    sensor = mission.sensors[m.sensor]
    impl = sensor.implementations[m.implementation]
    out = {}
    for name in sensor.parameters:
        v = impl.parameters[name]
        out[name] = sp.ImmutableMatrix([sp.Float(c) for c in v]) if isinstance(v, tuple) else sp.Float(v)
    return out


def flatten_symbols(values) -> list[sp.Symbol]:
    out = []
    for v in values:
        if isinstance(v, sp.MatrixBase):
            out.extend(x for x in v if isinstance(x, sp.Symbol))
        elif isinstance(v, sp.Symbol):
            out.append(v)
    return out


def formulate_dynamics(mission: Mission, layout: Layout, world: World, signal_symbols: set):
    F, Q = BlockMatrix(layout), BlockMatrix(layout)
    gvals = world.global_values()

    for p in mission.platforms.values():
        r, v = f"{p.name}.r", f"{p.name}.v"
        if p.type != "beacon":
            F.add(r, v, sp.ImmutableMatrix(sp.eye(3)), f"{p.name}: e_r' = e_v")
            if p.type in ("orbiter", "vehicle") and p.central_body:
                G = world.platform_gravity(p.name, gradient=True)
                extra = f" + third bodies {', '.join(p.third_bodies)}" if p.third_bodies else ""
                F.add(v, r, G, f"{p.name}: G_R gravity gradient ({mission.bodies[p.central_body].gravity}{extra})")
            if p.process_noise_velocity is not None:
                Q.add(v, v, sp.ImmutableMatrix(sp.diag(*[sp.Float(q) for q in p.process_noise_velocity])),
                      f"{p.name}: velocity process noise u_v")

        host_dr = sp.ImmutableMatrix([sp.Symbol(f"{p.name}.dr[{k}]", real=True) for k in range(3)])
        host_dv = sp.ImmutableMatrix([sp.Symbol(f"{p.name}.dv[{k}]", real=True) for k in range(3)])
        for m in p.sensors.values():
            sensor = mission.sensors[m.sensor]
            evals = error_values(mission, m)
            values = dict(gvals)
            values.update(world.platform_values("host", p.name))
            values.update(parameter_values(mission, m))
            scope = make_scope(values, world, {"host": p.name}, context=f"sensor {sensor.name}")
            # support equations that use associated bodies belong to measurements, not to the
            # error dynamics (a manifestation's rates cannot depend on which body it measures)
            skipped = set(sensor.associated_bodies)
            for name, e in sensor.support.items():
                used = {n.split(".")[0] for n, _ in ex.names_in(e.tree)}
                if used & skipped:
                    skipped.add(name)
                    continue
                values[name] = build_in(e, scope)
                scope = make_scope(values, world, {"host": p.name}, context=f"sensor {sensor.name}")
            lin_values = dict(values)
            lin_values.update(evals)
            lin_values["host.dr"] = host_dr
            lin_values["host.dv"] = host_dv
            # coupled sensors (issue 14): host.<sensor>.<term> are the states of the host's
            # manifestation of <sensor>; their columns are that manifestation's groups
            coupled_syms = []
            for ref in sensor.coupled:
                other, term = coupled_target(mission, p.name, ref)
                sym = term_symbols(other, term, mission.sensors[other.sensor].error_terms[term])
                lin_values[f"host.{ref}"] = sym
                coupled_syms.append(sym)
            lin_scope = make_scope(lin_values, world, {"host": p.name}, context=f"a rate of {sensor.name}")
            own = [(n, evals[n]) for n in sensor.error_terms if n in m.model]
            own_syms = flatten_symbols([s for _, s in own] + coupled_syms)
            cols = own_syms + list(host_dr) + list(host_dv)

            def linear(e, what):
                val = build_in(e, lin_scope)
                try:
                    A, rest = ex.linear_coefficients(val, cols, what=what, wrt="the error states")
                except ex.ExprError as err:
                    fail(e.span, err.message, getattr(err, "hint", None))
                if any(x != 0 for x in rest):
                    fail(e.span, f"{what} has a term free of error states ({rest[0]}); an error rate must be linear "
                                 "in the error states", "move forcing terms into noise")
                return A

            def col_path(j):
                if j >= len(own_syms):
                    return (r if j < len(own_syms) + 3 else v), (j - len(own_syms)) % 3
                s = own_syms[j]
                base = s.name.split("[")[0]
                k = int(s.name.split("[")[1][:-1]) if "[" in s.name else 0
                return base, k

            def scatter(M: BlockMatrix, row_path, A, label):
                # A: rows of the row group x len(cols)
                by_col: dict[str, sp.Matrix] = {}
                rg = layout.group(row_path)
                for j in range(A.shape[1]):
                    cp, k = col_path(j)
                    if p.type == "beacon" and cp == v:
                        if any(A[i, j] != 0 for i in range(A.shape[0])):
                            fail(m.span, f"sensor {sensor.name} on beacon {p.name} uses host.dv, "
                                         "but beacons have no velocity error")
                        continue
                    cg = layout.group(cp)
                    blk = by_col.setdefault(cp, sp.zeros(rg.size, cg.size))
                    for i in range(A.shape[0]):
                        blk[i, k] += A[i, j]
                for cp, blk in by_col.items():
                    if any(x != 0 for x in blk):
                        M.add(row_path, cp, sp.ImmutableMatrix(blk), label)

            for name, term in sensor.error_terms.items():
                if name not in m.model:
                    continue
                path = f"{m.path}.{name}"
                size = term.shape
                label = f"{path} ({term.form})"
                if term.form == "rate" and term.rate is not None:
                    scatter(F, path, linear(term.rate, f"the rate of {name}"), label)
                if term.form == "markov":
                    tau = build_in(term.tau, scope)
                    F.add(path, path, _diag(-1 / tau if not isinstance(tau, sp.MatrixBase)
                                            else sp.ImmutableMatrix([-1 / x for x in tau]), size),
                          f"{path}: markov -1/tau")
                    if term.noise is not None:
                        q = build_in(term.noise, scope)
                    else:
                        sig = build_in(term.sigma, scope)
                        # steady-state sigma of x' = -x/tau + u: q = 2 sigma^2 / tau
                        q = (sp.ImmutableMatrix([2 * s**2 / tau for s in sig]) if isinstance(sig, sp.MatrixBase)
                             else 2 * sig**2 / tau)
                    Q.add(path, path, _diag(q, size), f"{path}: markov noise 2 sigma^2/tau")
                elif term.noise is not None:
                    Q.add(path, path, _diag(build_in(term.noise, scope), size), f"{path}: white noise")
            if sensor.velocity_error is not None:
                if p.type == "beacon":
                    fail(sensor.velocity_error.span, f"sensor {sensor.name} has a velocity_error but its host "
                                                     f"{p.name} is a beacon, which has no velocity error")
                A = linear(sensor.velocity_error, "velocity_error")
                if p.type == "rover":
                    # a rover's errors are in the body frame; velocity_error is written in the
                    # inertial frame (host.S, the IMU's misalignment): rotate it, C' A with
                    # C = R(t) B0 the geographic frame of the rover's body (R(t) for a pole along +z)
                    A = sp.ImmutableMatrix(sp.Matrix(world.body_fixed(p.body)).T * sp.Matrix(A))
                scatter(F, v, A, f"{m.path}: velocity error into {v}")
    return F.blocks(signal_symbols), Q.blocks(signal_symbols)
