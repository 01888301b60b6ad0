"""The fuzzy engine on a model that is not a gear: Hertz's line-contact half-width.

    python examples/fuzzy_any_model.py

The transformation method takes any callable of named parameters. Here the half-width
a = sqrt(4 F R / (pi E*)) (mm; F in N/mm, R in mm, E* in MPa; Johnson, Contact Mechanics, 4.2)
with a fuzzy load and a fuzzy radius; a rises with both, so the support of the fuzzy
half-width is the closed form at the support ends, which the script prints alongside.
"""

import numpy as np

from fuzzygear.fuzzy import TriangularFuzzyNumber, transformation_method

E_STAR = 206000.0 / (2 * (1 - 0.3**2))  # MPa, two steel bodies


def half_width(force, radius):
    return np.sqrt(4 * force * radius / (np.pi * E_STAR))


def main():
    params = {"force": TriangularFuzzyNumber(30.0, 35.0, 45.0),   # N/mm
              "radius": TriangularFuzzyNumber(10.0, 12.0, 13.0)}  # mm
    res = transformation_method(half_width, params, levels=4, scheme="general")
    print("mu     lower a (mm)  upper a (mm)")
    for mu, lo, up in zip(res.mu, res.lower, res.upper, strict=True):
        print(f"{mu:.2f}   {float(lo):.5f}       {float(up):.5f}")
    print(f"closed form at the support: [{half_width(30.0, 10.0):.5f}, "
          f"{half_width(45.0, 13.0):.5f}] mm")
    inf = res.influence("hanss")
    print("Hanss degrees of influence: "
          + ", ".join(f"{n} {float(np.squeeze(inf.rho[n])):.3f}" for n in res.names))


if __name__ == "__main__":
    main()
