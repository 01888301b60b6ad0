"""fuzzygear's mesh law in the rotordynamics tools (issue 32, part 3): a ROSS ``MultiRotor``
whose mesh stiffness follows the law's curve over the mesh period, and an openTorsion
``ElasticGear`` pair with its mean, referred to the driving gear.

Units: fuzzygear is mm, N, s, t; both tools are SI. The mesh stiffness is the law's local
stiffness dF/ddelta along the line of action at the case's torque (``MeshLaw.stiffness_at`` at
the deflection carrying it), N/um in fuzzygear, times 1e6 in N/m; a length in mm times 1e-3 in
m, a mass in t times 1e3 in kg, an inertia in t mm^2 times 1e-3 in kg m^2; the torsional mesh
stiffness on the driving gear k_t = k rb1^2 (N m/rad, rb1 in m).

ROSS 2.3.0 (the newest for Python 3.11) takes a constant ``gear_mesh_stiffness`` or computes its
own varying one (``GearElementTVMS``, potential energy method); it cannot be given a curve. With
``update_mesh_stiffness=True`` its time integration sets the mesh stiffness at each step from
``Mesh.interpolate_stiffness(theta)``, a linear interpolation (``np.interp``) of the driving
gear's angle theta, modulo one mesh period 2 pi / z1, in the table ``Mesh.theta_range``,
``Mesh.stiffness_range`` (N/m) that ROSS fills itself. ``ross_multirotor`` builds the rotor
with the law's mean as the constant stiffness and puts the law's curve in that table: two
attribute assignments and no subclass, which is why the extra pins ross-rotordynamics 2.3.0.
"""

import contextlib
import os
import sys
from dataclasses import dataclass

import numpy as np

from ..errors import InputError

UM = 1e6  # N/um to N/m
MM = 1e-3  # mm to m
TONNE = 1e3  # t to kg
INERTIA = TONNE * MM**2  # t mm^2 to kg m^2
EXTRA = "pip install 'fuzzygear[rotor]'"


def _tool(module, package):
    """Import a rotordynamics tool, or the one-line refusal naming its package."""
    import importlib

    try:
        with _quiet():
            return importlib.import_module(module)
    except ImportError as e:
        raise InputError(package, f"not installed ({e.name} missing): {EXTRA} installs the "
                         "pinned ross-rotordynamics 2.3.0, plotly<6 and opentorsion "
                         "0.3.2") from None


@contextlib.contextmanager
def _quiet():
    """The standard output sent to /dev/null and warnings ignored: ROSS pulls in ccp, whose
    CoolProp prints a REFPROP notice from C at import (a script's own output stays its
    own)."""
    import warnings

    try:
        sys.stdout.flush()
        keep = os.dup(1)
    except (OSError, ValueError):  # no file descriptor 1 (a notebook's output)
        keep = None
    try:
        if keep is not None:
            null = os.open(os.devnull, os.O_WRONLY)
            os.dup2(null, 1)
            os.close(null)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            yield
    finally:
        if keep is not None:
            os.dup2(keep, 1)
            os.close(keep)


@dataclass(frozen=True)
class GearBody:
    """A gear's rigid body in SI: the disc from its hub to its root circle and its teeth, with
    the case's ``dynamics.extra_inertia`` (shafts, rig) added as fuzzygear's dynamics does.

    Attributes
    ----------
    mass : float, kg
    polar : float, kg m^2 (about the axis)
    diametral : float, kg m^2 (about a diameter through the centre: polar / 2 + m b^2 / 12,
        a thick disc's)
    base_radius : float, m
    teeth : int
    """

    mass: float
    polar: float
    diametral: float
    base_radius: float
    teeth: int


def gear_bodies(case):
    """The (driving, driven) gears of ``case`` as ``GearBody`` (``load.driver`` is the driving
    one); a gear without a bore radius is a solid disc."""
    from ..case.build import bore_radii, build_model
    from ..model.inertia import disc_inertia, tooth_inertia

    model = build_model(case)
    pair, rho = model.pair, case.material.density
    bores = bore_radii(case.geometry, pair)
    out = []
    for g, bore, extra in zip((pair.pinion, pair.gear), bores, case.dynamics.extra_inertia,
                              strict=True):
        a, b = bore or 0.0, g.face_width
        tooth = tooth_inertia(g, rho, (g.root_radius, 0.0))
        m = rho * b * np.pi * (g.root_radius**2 - a**2) + g.teeth * tooth.mass
        ip = disc_inertia(rho, b, a, g.root_radius) + g.teeth * tooth.inertia_centre + extra
        out.append(GearBody(m * TONNE, ip * INERTIA, (ip / 2 + m * b**2 / 12) * INERTIA,
                            g.base_radius * MM, g.teeth))
    return tuple(out) if model.driver == "pinion" else tuple(out[::-1])


def mesh_stiffness_curve(law, torque=None, rtol=1e-6):
    """The law's local mesh stiffness along the line of action over one mesh period at
    ``torque`` (N mm on the driven gear; the case's ``load.torque`` when None), sampled so
    that the straight lines between the samples are the law within ``rtol`` at every cycle
    ratio (``_refine``).

    Returns
    -------
    cycle_ratio : ndarray
        0 to 1, ascending; the last point is the first's one period on.
    stiffness : ndarray, N/m
        ``law.stiffness_at(c, law.deflection(c, torque / rb2))`` times 1e6.

    Raises
    ------
    InputError
        Naming ``torque``: not finite, zero, or outside the torques the law tabulates on its
        flank (past them the law is an extrapolation).
    """
    t = law.case_torque if torque is None else float(torque)
    own = np.abs(law.torque[np.sign(law.torque) == np.sign(t)])
    if not np.isfinite(t) or t == 0 or own.size == 0 or not own.min() <= abs(t) <= own.max():
        held = (f"{np.sign(t) * own.min():g} to {np.sign(t) * own.max():g} N mm" if own.size
                else "no torque of that sign")
        raise InputError("torque", f"{t:g} N mm is not held by the mesh law's table ({held} "
                         "on that flank): build the law with torques around it")
    f = t / law.base_radius

    def curve(c):
        return UM * law.stiffness_at(c, law.deflection(c, f))

    return _refine(curve, law.cycle_ratio, rtol)


def _refine(curve, grid, rtol):
    """Samples (c, k) of ``curve`` over [0, 1]: the law's positions ``grid``, each also
    approached from the cell before it (1e-9 of the smallest cell), and the quarter points of
    every interval where the line between its ends misses the curve at one of them by more
    than ``rtol``, until
    none does or the interval is 4e-9 of a cell. At a tabulated torque the law is linear
    in c between its positions (nothing is added); between two tabulated torques its
    stiffness jumps where a pair comes in between them (at a position, or inside a cell
    where its tangents' form changes side: the piece past the jump can lie on the line
    between the cell's ends, which is why one midpoint is not enough), and the quartering
    closes in on the jump."""
    ends = np.r_[grid, 1.0]
    h = float(np.min(np.diff(ends)))  # the smallest cell
    c = np.sort(np.concatenate([ends, ends[1:] - 1e-9 * h]))
    k = curve(c)
    quarters = np.array([0.25, 0.5, 0.75])
    for _ in range(40):
        probe = c[:-1, None] + np.diff(c)[:, None] * quarters  # (intervals, 3)
        kp = curve(probe.ravel()).reshape(probe.shape)
        line = k[:-1, None] + np.diff(k)[:, None] * quarters
        miss = np.any(np.abs(kp - line) > rtol * np.abs(kp), axis=1)
        miss &= np.diff(c) > 4e-9 * h
        if not miss.any():
            break
        c = np.concatenate([c, probe[miss].ravel()])
        order = np.argsort(c, kind="stable")
        c, k = c[order], np.concatenate([k, kp[miss].ravel()])[order]
    return c, k


def _check_law(case, law):
    """Refuse a law of another pair (its driven base radius is not the case's)."""
    from ..case.build import build_model

    rb2 = build_model(case).mesh_pair.gear.base_radius
    if not np.isclose(law.base_radius, rb2, rtol=1e-9):
        raise InputError("law", f"is of a pair with driven base radius {law.base_radius:g} mm, "
                         f"not this case's {rb2:g} mm: build it with mesh_law(case, ...)")


def _mean(c, k):
    """The mean over the period of the curve joining the samples (N/m): the trapezoid rule."""
    return float(np.trapezoid(k, c))


@dataclass(frozen=True)
class Shafts:
    """The plain shafts and bearings ``ross_multirotor`` puts each gear on: illustrative values
    (a case has none), SI. Each rotor is a steel shaft of two equal elements with its gear in
    the middle and a bearing at each end.

    Attributes
    ----------
    length : float, m
        Each shaft's length (0.2).
    diameter : float or None, m
        Shaft diameter; None: twice each gear's hub radius (``geometry.bore_radius``), 0.4
        times its root diameter where it has none.
    bearing_stiffness : float, N/m
        kxx = kyy of each bearing (1e9, a stiff rolling bearing).
    bearing_damping : float, N s/m
        cxx = cyy of each bearing (1e3).
    """

    length: float = 0.2
    diameter: float | None = None
    bearing_stiffness: float = 1e9
    bearing_damping: float = 1e3


def ross_multirotor(case, law, torque=None, shafts=Shafts(), rtol=1e-6):
    """A ROSS ``MultiRotor`` of the case's two gears on ``shafts``, coupled through a mesh whose
    stiffness over the driving gear's angle is the law's at ``torque`` (``mesh_stiffness_curve``:
    ROSS's linear interpolation of its samples is the law within ``rtol``).

    ROSS's angle theta = 0 is the law's cycle ratio 0 (a pair's drive flanks reach the start
    of contact) and theta = 2 pi c / z1. ``mesh.stiffness`` (what ``run_modal`` and ``K``
    read) is the curve's mean; ``run_time_response(..., method="newmark")`` follows the curve
    (``update_mesh_stiffness``), and leaves ``mesh.stiffness`` at its last step's value.

    Parameters
    ----------
    case : CaseConfig
    law : MeshLaw
        ``mesh_law(case, ...)``, holding ``torque``.
    torque : float or None
        N mm on the driven gear; None: the case's ``load.torque``.
    shafts : Shafts
    rtol : float
        How far ROSS's interpolation may miss the law, relative.

    Raises
    ------
    InputError
        ross-rotordynamics missing; a law of another pair; a torque the law does not hold.
    """
    _check_law(case, law)
    c, k = mesh_stiffness_curve(law, torque, rtol)
    rs = _tool("ross", "ross-rotordynamics")
    from ..case.build import bore_radii, build_model

    model = build_model(case)
    bodies = gear_bodies(case)
    pair = model.mesh_pair
    bores = bore_radii(case.geometry, model.pair)
    bores = bores if model.driver == "pinion" else bores[::-1]
    m = case.material
    steel = rs.Material(name="fuzzygear_material", rho=m.density * 1e12, E=m.E * 1e6,
                        Poisson=m.nu)
    rotors = []
    for body, g, bore in zip(bodies, (pair.pinion, pair.gear), bores, strict=True):
        d = shafts.diameter or (2 * bore * MM if bore else 0.4 * 2 * g.root_radius * MM)
        shaft = [rs.ShaftElement(L=shafts.length / 2, idl=0.0, odl=d, material=steel)
                 for _ in range(2)]
        gear = rs.GearElement(n=1, m=body.mass, Id=body.diametral, Ip=body.polar,
                              n_teeth=body.teeth, base_diameter=2 * body.base_radius,
                              pr_angle=pair.operating_pressure_angle)
        bearings = [rs.BearingElement(n=n, kxx=shafts.bearing_stiffness,
                                      cxx=shafts.bearing_damping) for n in (0, 2)]
        rotors.append(rs.Rotor(shaft, [gear], bearings))
    k_mean = _mean(c, k)
    rotor = rs.MultiRotor(rotors[0], rotors[1], coupled_nodes=(1, 1),
                          gear_mesh_stiffness=k_mean, update_mesh_stiffness=True,
                          position="below")
    # the table Mesh.interpolate_stiffness reads: the law's curve in place of ROSS's constant
    rotor.mesh.theta_range = c * 2 * np.pi / bodies[0].teeth
    rotor.mesh.stiffness_range = k
    return rotor


def line_of_action(rotor):
    """The unit mesh deflection of a ROSS ``MultiRotor``: w (ndof,) with the mesh deflection
    along the line of action w . q (m) and the mesh's stiffness matrix k w w^T
    (``coupling_matrix``, rank one), its signs ROSS's."""
    cm = rotor.coupling_matrix()
    j = int(np.argmax(np.diag(cm)))
    w = np.zeros(rotor.ndof)
    dofs = [*rotor.mesh.driving_gear.dof_global_index.values(),
            *rotor.mesh.driven_gear.dof_global_index.values()]
    w[dofs] = cm[:, j] / np.sqrt(cm[j, j])
    return w


def mesh_torques(rotor, force):
    """The torques (N m) on the two gears' angles of a ROSS ``MultiRotor`` (ndof,) that load its
    mesh with ``force`` (N) along the line of action, balanced (no work on the rigid turning of
    the pair): the angles' part of ``force * line_of_action(rotor)``, rb1 F on the driving
    gear and rb2 F on the driven one."""
    w = line_of_action(rotor)
    out = np.zeros(rotor.ndof)
    for gear in (rotor.mesh.driving_gear, rotor.mesh.driven_gear):
        j = gear.dof_global_index[f"theta_{gear.n}"]
        out[j] = force * w[j]
    return out


@dataclass(frozen=True)
class TorsionPair:
    """An openTorsion model of the pair: the driving gear (node 0, the parent) and the driven
    gear (node 1) coupled by their mesh, no shafts (their ends free).

    Attributes
    ----------
    assembly : opentorsion.Assembly
    gears : (ElasticGear, ElasticGear)
        Driving, driven; the driven one holds the mesh stiffness.
    mesh_stiffness : float, N/m
        The law's mean stiffness along the line of action at the torque.
    torsional_stiffness : float, N m/rad
        ``mesh_stiffness`` rb1^2: the mesh referred to the driving gear.
    inertias : (float, float), kg m^2
    ratio : float
        rb2 / rb1, the driven gear's R over the driving gear's.
    frequency : float, Hz
        openTorsion's first non-zero undamped natural frequency (the mesh mode).
    """

    assembly: object
    gears: tuple
    mesh_stiffness: float
    torsional_stiffness: float
    inertias: tuple
    ratio: float
    frequency: float


def opentorsion_pair(case, law, torque=None):
    """The case's gears as an openTorsion ``ElasticGear`` pair with the law's mean mesh
    stiffness at ``torque`` (N mm on the driven gear; None: the case's), referred to the
    driving gear (k_t = k rb1^2), and openTorsion's first torsional natural frequency.

    openTorsion's mesh stiffness is constant (``ElasticGear.K``: k [[1, R], [R, R^2]] on
    the parent's and the child's angles, R the ratio of their radii); the gears' radii are
    their base radii in mm. The mean is that of the curve ROSS gets (``ross_multirotor``'s
    default samples, the trapezoid rule; at a tabulated torque the law's own mean exactly).
    The rigid-body mode (0 Hz) is not counted.

    Raises
    ------
    InputError
        opentorsion missing; a law of another pair; a torque the law does not hold.
    """
    _check_law(case, law)
    k = _mean(*mesh_stiffness_curve(law, torque))
    ot = _tool("opentorsion", "opentorsion")
    b1, b2 = gear_bodies(case)
    kt = k * b1.base_radius**2
    parent = ot.ElasticGear(0, b1.polar, b1.base_radius / MM, k=None, c=0.0)
    child = ot.ElasticGear(1, b2.polar, b2.base_radius / MM, k=kt, c=0.0, parent=parent)
    # openTorsion counts its nodes from shafts and disks only: two massless disks name them
    disks = [ot.Disk(0, 0.0), ot.Disk(1, 0.0)]
    assembly = ot.Assembly([], disk_elements=disks, elastic_gear_elements=[parent, child])
    wn = np.sort(assembly.modal_analysis()[0])
    wn = wn[wn > 1e-6 * wn.max()]
    return TorsionPair(assembly, (parent, child), k, kt, (b1.polar, b2.polar),
                       b2.base_radius / b1.base_radius, float(wn[0] / (2 * np.pi)))
