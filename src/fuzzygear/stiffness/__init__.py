"""Every stiffness formula of MUBOCO-PR's parameters (mm, N, rad), from the geometry and the
material alone (no case file):

* ``energy``: a tooth's compliance by the potential-energy method, with Sainsot's foundation;
* ``pseudo_rigid``: the joint stiffness k_phi that gives the pseudo-rigid teeth that compliance
  over the mesh cycle (``analytic_parameters``, what ``"analytic"`` in a case means);
* ``hertz``: the Hertzian line-contact and Weber-Banaschek contact stiffnesses;
* ``iso6336``: ISO 6336-1 method B single-pair and mesh stiffnesses c' and c_gamma;
* ``modal``: the analytic values behind the modal parameters at the pitch point
  (``fuzzygear params``).
"""

from .energy import ToothCompliance, sainsot_coefficients, tooth_compliance
from .hertz import hertz_line_stiffness, weber_banaschek_deflection
from .iso6336 import iso_single_stiffness
from .modal import ModalParameters, modal_parameters, pitch_point_lever_arms
from .pseudo_rigid import (
    AnalyticParameters,
    analytic_parameters,
    lever_arms,
    mean_compliance_k_phi,
    mesh_compliance,
)

__all__ = [
    "AnalyticParameters", "ModalParameters", "ToothCompliance", "analytic_parameters",
    "hertz_line_stiffness", "iso_single_stiffness", "lever_arms", "mean_compliance_k_phi",
    "mesh_compliance", "modal_parameters", "pitch_point_lever_arms", "sainsot_coefficients",
    "tooth_compliance", "weber_banaschek_deflection",
]
