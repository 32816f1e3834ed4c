"""Cross-check of lincov against Orekit on a ground-station tracking mission.

The mission (validation/missions/leo_two_stations.yaml) is run by lincov's
numpy engine; the same problem is then built in Orekit, with nothing taken
from lincov but the mission's input numbers (lincov.load is only the YAML
parser here: mu, radius, J2, rotation rate, elements, sites, masks, process
noise, step, end, P0):

* nominal orbit and state transition matrix: Orekit's NumericalPropagator
  (Dormand-Prince 8(5,3), tight tolerances) with J2OnlyPerturbation, the STM
  from the propagator's MatricesHarvester (variational equations);
* Earth: a OneAxisEllipsoid with flattening 0 (lincov's sphere) attached to a
  body frame that turns about the GCRF z axis at the mission's rate, equal to
  GCRF at t = 0 (lincov's convention, docs/SEMANTICS.md);
* stations: TopocentricFrames / GroundStations on that ellipsoid; visibility
  from TopocentricFrame.getElevation against each station's mask;
* sensitivities, two variants:
    - "geometric": Orekit's instantaneous topocentric range and range-rate
      (TopocentricFrame.getRange / getRangeRate) differentiated by Hipparchus
      automatic differentiation (Gradient) with respect to the Cartesian
      state: the same physical model as lincov's library sensors;
    - "orekit-meas": Orekit's Range and RangeRate measurement models (two-way,
      with light time) and EstimatedMeasurement.getStateDerivatives, which
      differ from lincov's instantaneous model by terms of order v/c;
* covariance: P <- Phi P Phi' + Qd in numpy, Qd by Simpson's rule on
  Phi(t_k+1, s) G q G' Phi(t_k+1, s)' (Phi from Orekit at the step's ends and
  midpoint), then sequential scalar Kalman updates in Joseph form in numpy,
  carried in extended precision (numpy.longdouble; 80-bit on x86-64 Linux):
  from a 1 km prior to a 0.2 m posterior the double-precision update forms
  themselves scatter by a few 1e-7 (Joseph against the standard form), so
  the reference keeps more digits than the tool it checks,
  with the library sensors' noise: range variance 1e-6 rho sigma^2 with
  sigma = 3 m (lib:sensors/two_way_range, litton_cc121), range-rate sigma
  1 mm/s (lib:sensors/range_rate, generic_doppler).

Compared: which measurements are taken and when; the prior residual sigma of
every update; the RIC 1-sigma of position and velocity at every output time
(RIC from Orekit's LOFType.QSW on Orekit's state for the Orekit side). The
agreement table is printed and written as markdown (--markdown FILE).

Run with `make validate` (installs the `validation` extras) or
`PYTHONPATH=src python validation/orekit_crosscheck.py`.
"""
from __future__ import annotations

import argparse
import dataclasses
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
MISSION = HERE / "missions" / "leo_two_stations.yaml"

#: the library radios' noise, from lib:sensors/two_way_range (litton_cc121) and
#: lib:sensors/range_rate (generic_doppler); written here, not read from lincov
RANGE_SIGMA = 3.0          # m, in alpha^2 = 1e-6 rho sigma^2
RANGE_RATE_SIGMA = 1e-3    # m/s


# --------------------------------------------------------------------------- lincov side
@dataclasses.dataclass
class Run:
    """What is compared, from either tool."""
    t: np.ndarray                 # (T,) output times
    sig_r: np.ndarray             # (T, 3) RIC position 1-sigma, m
    sig_v: np.ndarray             # (T, 3) RIC velocity 1-sigma, m/s
    updates: list                 # [(t, sensor, station, residual_sigma)] in processing order
    r: np.ndarray | None = None   # (T, 3) nominal inertial position
    sites: np.ndarray | None = None  # (T, 2, 6) inertial position and velocity of station_a, station_b


def run_lincov(mission, integrator: str) -> Run:
    import lincov

    m = dataclasses.replace(mission, simulation=dataclasses.replace(mission.simulation, integrator=integrator))
    res = lincov.run(lincov.formulate(m), backend="numpy")
    log = res.measurements
    ups = [(float(t), s.split(".")[1], str(o), float(rs))
           for t, s, o, rs, k in zip(log.time, log.sensor, log.target, log.residual_sigma, log.taken) if k]
    sites = np.stack([np.concatenate([res.nominal(f"{n}.r"), res.nominal(f"{n}.v")], axis=1)
                      for n in ("station_a", "station_b")], axis=1)
    return Run(res.time, res.sigma("sat.r", frame="ric(sat)"), res.sigma("sat.v", frame="ric(sat)"),
               ups, res.nominal("sat.r"), sites)


# --------------------------------------------------------------------------- Orekit side
def start_orekit():
    try:
        import orekit_jpype
    except ImportError:
        sys.exit("orekit-jpype is not installed: `make validate` installs it (pip install -e '.[validation]')")
    try:
        orekit_jpype.initVM()
    except Exception as exc:  # JPype: no JVM found
        sys.exit(f"cannot start a Java VM ({exc}); install a JDK 11+ (Debian: openjdk-17-jdk-headless) "
                 "or set JAVA_HOME")
    from java.util import ArrayList
    from java.util.function import BiFunction
    from jpype import JImplements, JOverride
    from org.orekit.time import DateComponents, OffsetModel, TimeScales

    @JImplements(BiFunction)
    class NoEOP:  # an empty Earth-orientation history: nothing is read from orekit-data
        @JOverride
        def apply(self, conventions, scales):
            return ArrayList()

    offsets = ArrayList()  # UTCScale needs one entry; TAI-UTC = 37 s since 2017 (IERS Bulletin C)
    offsets.add(OffsetModel(DateComponents(2017, 1, 1), 37))
    return TimeScales.of(offsets, NoEOP())


def orekit_versions() -> str:
    """The jars orekit-jpype bundles (their manifests carry no version) and the package's own."""
    from importlib.metadata import version

    import orekit_jpype

    jars = sorted(p.stem for p in (Path(orekit_jpype.__file__).parent / "jars").glob("*.jar")
                  if p.stem.startswith(("orekit-", "hipparchus-core")))
    return f"orekit-jpype {version('orekit-jpype')} ({', '.join(jars)}), JPype1 {version('JPype1')}"


def make_earth_frame(parent, epoch, rate: float):
    """A frame turning about parent z at ``rate`` (rad/s), equal to parent at ``epoch``:
    coordinates x_body = Rz(-rate t) x_parent (lincov: R(t) = exp(cross(w) t) body -> inertial)."""
    from jpype import JImplements, JOverride
    from org.hipparchus.geometry.euclidean.threed import (FieldRotation, FieldVector3D, Rotation,
                                                          RotationConvention, Vector3D)
    from org.orekit.frames import Frame, Transform, TransformProvider
    from org.orekit.time import AbsoluteDate

    axis = Vector3D.PLUS_K
    omega = Vector3D(0.0, 0.0, rate)

    @JImplements(TransformProvider)
    class Spin:
        @JOverride
        def getTransform(self, date):
            if isinstance(date, AbsoluteDate):
                theta = rate * date.durationFrom(epoch)
                return Transform(date, Rotation(axis, theta, RotationConvention.FRAME_TRANSFORM), omega)
            from org.orekit.frames import FieldTransform

            field = date.getField()
            zero = field.getZero()
            theta = date.durationFrom(epoch).multiply(rate)
            faxis = FieldVector3D(zero, zero, zero.add(1.0))
            fomega = FieldVector3D(zero, zero, zero.add(rate))
            return FieldTransform(date, FieldRotation(faxis, theta, RotationConvention.FRAME_TRANSFORM), fomega)

    spin = Spin()
    return Frame(parent, spin, "lincov earth", False), spin


def run_orekit(mission, scales, variant: str) -> Run:
    from jpype import JArray
    from org.hipparchus.analysis.differentiation import Gradient
    from org.hipparchus.geometry.euclidean.threed import FieldVector3D, Vector3D
    from org.hipparchus.ode.nonstiff import DormandPrince853Integrator
    from org.orekit.bodies import GeodeticPoint, OneAxisEllipsoid
    from org.orekit.estimation.measurements import GroundStation, ObservableSatellite, Range, RangeRate
    from org.orekit.forces.gravity import J2OnlyPerturbation
    from org.orekit.frames import Frame, LOFType, TopocentricFrame
    from org.orekit.orbits import KeplerianOrbit, OrbitType, PositionAngleType
    from org.orekit.propagation import SpacecraftState
    from org.orekit.propagation.numerical import NumericalPropagator
    from org.orekit.time import AbsoluteDate, FieldAbsoluteDate
    from org.orekit.utils import FieldPVCoordinates, IERSConventions

    earth = mission.bodies["earth"]
    sat = mission.platforms["sat"]
    sim = mission.simulation
    assert earth.rotation[0] == earth.rotation[1] == 0.0, "the check assumes a z rotation axis"
    rate = earth.rotation[2]
    (_, step), = sim.phases
    gcrf = Frame.getRoot()
    epoch = AbsoluteDate(2026, 1, 1, 0, 0, 0.0, scales.getTAI())  # any epoch: lincov time is t - epoch
    body_frame, _spin = make_earth_frame(gcrf, epoch, rate)  # _spin: keep the Python provider alive
    shape = OneAxisEllipsoid(earth.radius, 0.0, body_frame)  # flattening 0: lincov's sphere
    eop = scales.getUT1(IERSConventions.IERS_2010, True).getEOPHistory()

    stations = []
    for name in ("station_a", "station_b"):
        p = mission.platforms[name]
        topo = TopocentricFrame(shape, GeodeticPoint(p.latitude, p.longitude, p.altitude), name)
        gs = GroundStation(topo, eop)
        for driver in (gs.getPrimeMeridianOffsetDriver(), gs.getPrimeMeridianDriftDriver(),
                       gs.getPolarOffsetXDriver(), gs.getPolarDriftXDriver(), gs.getPolarOffsetYDriver(),
                       gs.getPolarDriftYDriver(), gs.getClockOffsetDriver(), gs.getClockDriftDriver(),
                       gs.getClockAccelerationDriver()):
            driver.setReferenceDate(epoch)  # all zero: the estimated Earth frame is the body frame
        stations.append((name, topo, gs, p.elevation_mask))

    e = sat.elements
    orbit = KeplerianOrbit(e.a, e.e, e.i, e.argp, e.raan, e.nu, PositionAngleType.TRUE, gcrf, epoch, earth.mu)
    integ = DormandPrince853Integrator(1e-3, 30.0, 1e-7, 1e-14)
    prop = NumericalPropagator(integ)
    prop.setOrbitType(OrbitType.CARTESIAN)
    prop.setMu(earth.mu)
    prop.addForceModel(J2OnlyPerturbation(earth.mu, earth.radius, earth.j2, gcrf))  # pole = GCRF z
    prop.setInitialState(SpacecraftState(orbit))
    harvester = prop.setupMatricesComputation("stm", None, None)

    def at(t):
        s = prop.propagate(epoch.shiftedBy(float(t)))
        m = harvester.getStateTransitionMatrix(s)
        phi = np.array([[m.getEntry(i, j) for j in range(6)] for i in range(6)])
        pv = s.getPVCoordinates(gcrf)
        p, v = pv.getPosition(), pv.getVelocity()
        return s, np.array([p.getX(), p.getY(), p.getZ()]), np.array([v.getX(), v.getY(), v.getZ()]), phi

    def gradient_row(value):
        return np.array(list(value.getGradient()))

    def sensitivities(topo, station, s, r, v):
        if variant == "geometric":
            g = [Gradient.variable(6, k, float(x)) for k, x in enumerate(np.r_[r, v])]
            fr = FieldVector3D(g[0], g[1], g[2])
            fv = FieldVector3D(g[3], g[4], g[5])
            fdate = FieldAbsoluteDate(g[0].getField(), s.getDate())
            rho = topo.getRange(fr, gcrf, fdate)
            rdot = topo.getRangeRate(FieldPVCoordinates(fr, fv), gcrf, fdate)
            return (rho.getValue(), gradient_row(rho)), (rdot.getValue(), gradient_row(rdot))
        obs = ObservableSatellite(0)
        states = JArray(SpacecraftState)([s])
        er = Range(station, True, s.getDate(), 0.0, 1.0, 1.0, obs).estimate(0, 0, states)
        ed = RangeRate(station, s.getDate(), 0.0, 1.0, 1.0, True, obs).estimate(0, 0, states)
        hr = np.array(list(er.getStateDerivatives(0)[0]))
        hd = np.array(list(ed.getStateDerivatives(0)[0]))
        return (er.getEstimatedValue()[0], hr), (ed.getEstimatedValue()[0], hd)

    def ric_sigma(P, s):
        rot = LOFType.QSW.rotationFromInertial(s.getPVCoordinates(gcrf))  # Q radial, S along, W normal
        M = np.array([list(row) for row in rot.getMatrix()])
        P = P.astype(float)
        cr = M @ P[:3, :3] @ M.T
        cv = M @ P[3:, 3:] @ M.T
        return np.sqrt(np.maximum(np.diag(cr), 0)), np.sqrt(np.maximum(np.diag(cv), 0))

    LD = np.longdouble  # extended precision for the covariance (see the module docstring)
    P = np.diag(initial_variances(mission)).astype(LD)
    q = np.diag(sat.process_noise_velocity)
    GqG = np.zeros((6, 6), dtype=LD); GqG[3:, 3:] = q

    times = simulation_times(sim.start, sim.end, step)
    every = sim.output_every
    def site_pv(date):
        out = []
        for _, topo, _, _ in stations:
            pv = topo.getPVCoordinates(date, gcrf)
            out.append([pv.getPosition().getX(), pv.getPosition().getY(), pv.getPosition().getZ(),
                        pv.getVelocity().getX(), pv.getVelocity().getY(), pv.getVelocity().getZ()])
        return out

    s, r, v, S0 = at(times[0])
    out_t, out_r, out_v, out_pos, ups = [times[0]], [], [], [r], []
    out_sites = [site_pv(s.getDate())]
    sr, sv = ric_sigma(P, s); out_r.append(sr); out_v.append(sv)
    S_prev = S0
    schedules = []
    for md in mission.measurements:
        assert md.bindings == {"other": ("station_a", "station_b")} and not md.off
        schedules.append((md.sensor.split(".")[1], md.frequency))
    assert [k for k, _ in schedules] == ["ranging", "doppler"]
    nxt = [sim.start] * len(schedules)
    for t0, t1 in zip(times[:-1], times[1:]):
        _, _, _, Sm = at(0.5 * (t0 + t1))
        s, r, v, S1 = at(t1)
        inv0 = np.linalg.inv(S_prev)
        phi = (S1 @ inv0).astype(LD)                         # Phi(t1, t0)
        phi_m = (S1 @ np.linalg.inv(Sm)).astype(LD)          # Phi(t1, tm)
        dt = t1 - t0
        Qd = dt / 6.0 * (phi @ GqG @ phi.T + 4.0 * phi_m @ GqG @ phi_m.T + GqG)
        P = phi @ P @ phi.T + Qd
        P = 0.5 * (P + P.T)
        S_prev = S1
        # measurements due at t1 (docs/SEMANTICS.md: a schedule is due when next <= t + 1e-9,
        # then next += 1/f), in the mission's order: each schedule, then its stations
        rows = None
        for j, (kind, freq) in enumerate(schedules):
            if not nxt[j] <= t1 + 1e-9:
                continue
            nxt[j] += 1.0 / freq
            if rows is None:
                rows = {}
                for name, topo, station, mask in stations:
                    if topo.getElevation(Vector3D(*r), gcrf, s.getDate()) > mask:
                        rows[name] = sensitivities(topo, station, s, r, v)
            for name, *_ in stations:
                if name not in rows:
                    continue
                value, h = rows[name][0 if kind == "ranging" else 1]
                h = h.astype(LD)
                R = 1e-6 * value * RANGE_SIGMA ** 2 if kind == "ranging" else RANGE_RATE_SIGMA ** 2
                U = P @ h
                s2 = h @ U
                K = U / (s2 + R)
                IKH = np.eye(6, dtype=LD) - np.outer(K, h)
                P = IKH @ P @ IKH.T + R * np.outer(K, K)  # Joseph form
                P = 0.5 * (P + P.T)
                ups.append((float(t1), kind, name, float(np.sqrt(s2))))
        # outputs (docs/SEMANTICS.md): every boundary >= last output + every, and the end
        if every is None or t1 >= out_t[-1] + every - 1e-9 or t1 == times[-1]:
            out_t.append(t1); out_pos.append(r); out_sites.append(site_pv(s.getDate()))
            sr, sv = ric_sigma(P, s); out_r.append(sr); out_v.append(sv)
    return Run(np.array(out_t), np.array(out_r), np.array(out_v), ups, np.array(out_pos), np.array(out_sites))


def initial_variances(mission) -> np.ndarray:
    """Diagonal P0 of the orbiter from the mission's initial_covariance (1-sigma per axis)."""
    ic = mission.initial_covariance
    assert not ic.correlations and not ic.blocks, "the check assumes a diagonal P0"
    entries = {e.path: e for e in ic.entries}
    for name in ("station_a", "station_b"):
        assert not any(entries[f"{name}.r"].values), "the check assumes perfectly known stations"
    out = []
    for path in ("sat.r", "sat.v"):
        e = entries[path]
        vals = np.asarray(e.values, dtype=float)
        out.extend(vals if e.is_variance else vals ** 2)
    return np.array(out)


def simulation_times(start, end, step):
    n = int(np.floor((end - start) / step + 1e-9))
    t = list(start + step * np.arange(n + 1))
    if end - t[-1] > 1e-9:
        t.append(end)
    return np.array(t, dtype=float)


# --------------------------------------------------------------------------- comparison
def compare(ref: Run, other: Run) -> dict:
    """Max relative differences of ``other`` against the Orekit run ``ref``."""
    same_t = ref.t.shape == other.t.shape and np.allclose(ref.t, other.t)
    key_ref = [(round(t, 6), k, n) for t, k, n, _ in ref.updates]
    key_oth = [(round(t, 6), k, n) for t, k, n, _ in other.updates]
    same_updates = key_ref == key_oth
    row = {"updates": (len(ref.updates), len(other.updates)), "same_updates": same_updates,
           "only_ref": sorted(set(key_ref) - set(key_oth))[:5], "only_other": sorted(set(key_oth) - set(key_ref))[:5]}
    if same_t:
        rel_r = np.abs(other.sig_r - ref.sig_r) / ref.sig_r
        rel_v = np.abs(other.sig_v - ref.sig_v) / ref.sig_v
        row["pos"] = rel_r.max(axis=0)
        row["vel"] = rel_v.max(axis=0)
        row["pos_t"] = ref.t[rel_r.argmax(axis=0)]
        row["vel_t"] = ref.t[rel_v.argmax(axis=0)]
        row["end_pos"] = (other.sig_r[-1] - ref.sig_r[-1]) / ref.sig_r[-1]
        if ref.r is not None and other.r is not None:
            row["nominal"] = float(np.max(np.linalg.norm(other.r - ref.r, axis=1)))
            d = other.sites - ref.sites
            row["site_r"] = float(np.max(np.linalg.norm(d[..., :3], axis=-1)))
            row["site_v"] = float(np.max(np.linalg.norm(d[..., 3:], axis=-1)))
    if same_updates:
        a = np.array([u[3] for u in ref.updates]); b = np.array([u[3] for u in other.updates])
        row["resid"] = float(np.max(np.abs(b - a) / a))
    return row


def fmt(x):
    return f"{x:.1e}"


def table(rows: list[tuple[tuple[str, str], dict]]) -> str:
    lines = [
        "| lincov run | vs Orekit sensitivities | updates (Orekit / lincov) | same times | "
        "pos R | pos I | pos C | vel R | vel I | vel C | prior residual sigma | orbit (m) | sites (m, m/s) |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for label, row in rows:
        p, v = row.get("pos", [np.nan] * 3), row.get("vel", [np.nan] * 3)
        lines.append(
            f"| {label[0]} | {label[1]} | {row['updates'][0]} / {row['updates'][1]} | "
            f"{'yes' if row['same_updates'] else 'no'} | "
            + " | ".join(fmt(x) for x in (*p, *v)) + f" | {fmt(row['resid']) if 'resid' in row else '-'} | "
            f"{row['nominal']:.3f} | {row['site_r']:.1e}, {row['site_v']:.1e} |"
        )
    return "\n".join(lines)


def git_commit() -> str:
    """The last commit that touched src/ (what lincov computes), and the checkout's HEAD."""
    def git(*a):
        return subprocess.run(["git", *a], cwd=HERE.parent, capture_output=True, text=True, check=True).stdout.strip()

    try:
        src, head = git("log", "-1", "--format=%h", "--", "src"), git("rev-parse", "--short", "HEAD")
        dirty = " (src modified)" if git("status", "--porcelain", "--", "src") else ""
        return f"src {src}{dirty}, HEAD {head}"
    except Exception:  # noqa: BLE001  (not a git checkout)
        return "unknown commit"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--mission", default=str(MISSION))
    ap.add_argument("--markdown", help="write the agreement table to this file")
    ap.add_argument("--step", type=float, help="override the mission's step (s), for a convergence check")
    ap.add_argument("--integrators", default="stm,rk4", help="lincov integrators to compare (default stm,rk4)")
    ap.add_argument("--tolerance", type=float, default=1e-6,
                    help="max relative sigma difference allowed for lincov stm vs Orekit (geometric)")
    args = ap.parse_args(argv)

    import lincov

    mission = lincov.load(args.mission)
    if args.step:
        sim = mission.simulation
        mission = dataclasses.replace(mission, simulation=dataclasses.replace(
            sim, phases=((sim.end, args.step),)))
    t0 = time.time()
    scales = start_orekit()
    versions = orekit_versions()
    runs = {}
    for variant in ("geometric", "orekit-meas"):
        runs[variant] = run_orekit(mission, scales, variant)
        print(f"Orekit ({variant}): {len(runs[variant].updates)} updates, {time.time() - t0:.0f} s", file=sys.stderr)
    lin = {}
    failed = {}
    for integ in args.integrators.split(","):
        try:
            lin[integ] = run_lincov(mission, integ)
        except Exception as exc:  # lincov.engine NumericalError (exit 3 on the command line)
            failed[integ] = f"{type(exc).__name__}: {exc}"
            print(f"lincov ({integ}) failed: {failed[integ]}", file=sys.stderr)
            continue
        print(f"lincov ({integ}): {len(lin[integ].updates)} updates, {time.time() - t0:.0f} s", file=sys.stderr)

    rows = [((f"`{i}`", v), compare(runs[v], lin[i])) for v in ("geometric", "orekit-meas") for i in lin]
    rows.append((("Orekit geometric", "orekit-meas"), compare(runs["orekit-meas"], runs["geometric"])))
    md = table(rows)
    step = mission.simulation.phases[0][1]
    head = (f"Mission `{Path(args.mission).name}` (step {step:g} s); {versions}; lincov {lincov.__version__} at {git_commit()}; "
            f"Java {java_version()}.\nMax over all output times of |sigma_lincov - sigma_Orekit| / sigma_Orekit "
            f"per RIC component; prior residual sigma: the same for sqrt(h'Ph) over all updates; orbit: max "
            f"distance between the two nominal orbits; sites: max station position and velocity difference.")
    for integ, why in failed.items():
        md += f"\n\nlincov `{integ}` did not finish: {why}"
    print(head); print(); print(md)
    for (label, row) in rows:
        if not row["same_updates"]:
            print(f"{label}: updates differ; only Orekit: {row['only_ref']} only other: {row['only_other']}")
    if args.markdown:
        Path(args.markdown).write_text(head + "\n\n" + md + "\n")
    ok_row = dict(rows).get(("`stm`", "geometric"))
    ok = (ok_row is not None and ok_row["same_updates"] and "pos" in ok_row
          and max(ok_row["pos"].max(), ok_row["vel"].max()) <= args.tolerance)
    print("PASS" if ok else "FAIL", f"(lincov stm vs Orekit geometric, tolerance {args.tolerance:g})")
    return 0 if ok else 1


def java_version() -> str:
    from java.lang import System

    return str(System.getProperty("java.version"))


if __name__ == "__main__":
    sys.exit(main())
