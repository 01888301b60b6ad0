"""The table ``fuzzygear params`` prints: the analytic values behind the modal parameters
(``stiffness.modal``: Hertz, Weber-Banaschek, ISO 6336-1 method B), the stiffnesses from the
geometry (``stiffness.pseudo_rigid``) and the body springs, beside the case's own (mm, N, rad).
"""

from ..case.build import bore_radii
from ..stiffness import analytic_parameters, modal_parameters


def modal_table(case, model):
    """``fuzzygear params``: the title and the rows (quantity, value, unit, source) of the modal
    parameters, the ISO 6336-1 method B stiffnesses and the stiffnesses from geometry."""
    mp = modal_parameters(model, case.material.E, case.material.nu)
    iso = mp.iso
    title = (f"Modal parameters (E = {case.material.E:g} MPa, nu = {case.material.nu:g}, "
             f"normal load {mp.load:.1f} N)")
    rows = [
        ("k_con, Hertz line contact pi E b / (4 (1 - nu^2))", f"{mp.k_hertz:.4e}", "N/mm",
         "Hertz"),
        ("k_con, Weber-Banaschek secant at the load", f"{mp.k_weber:.4e}", "N/mm",
         "Weber & Banaschek 1953"),
        ("Weber-Banaschek contact deflection", f"{mp.weber_deflection * 1e3:.4f}", "um", ""),
        ("c'_th (theoretical single stiffness)", f"{iso['c_th']:.3f}", "N/(mm um)",
         "ISO 6336-1 B"),
        ("C_M, C_R, C_B, low-load factor",
         f"{iso['C_M']:.2f}, {iso['C_R']:.2f}, {iso['C_B']:.3f}, {iso['load_factor']:.3f}",
         "-", f"h_fP/m = {iso['h_fP/m']:.3f}"),
        ("c' single tooth-pair stiffness", f"{iso['c_single']:.3f}", "N/(mm um)",
         "ISO 6336-1 B"),
        ("c_gamma mesh stiffness", f"{iso['c_mesh']:.3f}", "N/(mm um)", "ISO 6336-1 B"),
        ("joint lever arms d1, d2 at the pitch point",
         f"{mp.lever_arms[0]:.4f}, {mp.lever_arms[1]:.4f}", "mm", "model geometry"),
        ("k_phi matching ISO c' (with Hertz k_con)", f"{mp.k_phi_iso:.4e}", "N mm/rad",
         "1/(c'b) = 1/k_con + (d1^2+d2^2)/k_phi"),
        ("k_phi matching ISO c' (with config k_con)", f"{mp.k_phi_iso_config:.4e}", "N mm/rad",
         ""),
        ("config k_con", f"{model.contact.k_con:.4e}", "N/mm", "config"),
        ("config k_phi", f"{model.tooth.k_phi:.4e}", "N mm/rad", "config"),
    ]
    return title, rows + analytic_rows(case, model)


def analytic_rows(case, model):
    """``fuzzygear params`` rows: the stiffnesses from geometry (``fuzzygear.stiffness``) and the
    body springs, as (quantity, value, unit, source)."""
    radii = bore_radii(case.geometry, model.pair)
    rows = []
    if None not in radii:
        ap = analytic_parameters(model.pair, model.tooth, case.material.E, case.material.nu,
                                 radii)
        i = len(ap.path) // 2
        parts = [getattr(ap.pinion, k)[i] + getattr(ap.gear, k)[i]
                 for k in ("bending", "shear", "axial", "foundation")]
        b = min(model.pair.pinion.face_width, model.pair.gear.face_width)
        used = {"model.tooth.k_phi": case.model.tooth.k_phi == "analytic",
                "model.contact.k_con": case.model.contact.k_con == "analytic"}
        rows += [
            ("tooth compliance at mid-path: bending, shear, axial, foundation (pair)",
             ", ".join(f"{1e3 * b * v:.4f}" for v in parts), "um/(N/mm)",
             "potential energy, Sainsot 2004"),
            ("k_phi from geometry (mean mesh compliance over the cycle)", f"{ap.k_phi:.4e}",
             "N mm/rad", "used" if used["model.tooth.k_phi"] else "not used"),
            ("k_con from geometry (Hertz line contact)", f"{ap.k_con:.4e}", "N/mm",
             "used" if used["model.contact.k_con"] else "not used"),
            ("pseudo-rigid pair compliance: RMS misfit along the path", f"{100 * ap.fit_error:.1f}",
             "%", ""),
        ]
    if model.body is not None:
        rows.append(("body torsional stiffness, pinion / gear",
                     f"{model.body.k_pinion:.4e}, {model.body.k_gear:.4e}", "N mm/rad",
                     "annulus hub-root (or given)"))
    else:
        rows.append(("gear bodies", "rigid", "", "model.body"))
    return rows
