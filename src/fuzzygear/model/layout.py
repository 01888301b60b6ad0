"""Layouts of the flat vectors handed to the compiled kernels (mm, rad, N).

Plain constants, free of numba, so that the Python that packs the vectors (``system``,
``flank_vector``) and reads the kernels' outputs (``statics``) runs without numba's runtime
when the kernel was compiled ahead of time (``aot``). The kernels read them as compile-time
constants: this file is part of the ahead-of-time kernel's source (``aot.KERNEL_FILES``).
"""

# geometry vector (``system.geometry_vector``)
RB1, RB2, PSI1, PSI2, TA1, TA2, TF1, TF2, A, EPS2, RJ1, RJ2, JA1, JA2, Z1, Z2 = range(16)
NGEO = 16

# contact kinds: none, flank-flank, pinion tip, gear tip
NONE, FLANK, TIP1, TIP2 = 0, 1, 2, 3
NINFO = 7  # kind, contact point (2), force direction on the gear (2), roll lengths (2)

# law vector (``system.law_vector``): the static kernel reads the first six entries
KPHI, NKPHI, T0, PHI0, KCON, M1, CPHI, NCPHI, CCON, M2, M3 = range(11)

# flank vector (``flank_vector.flank_vector``): a header, each gear's profile sampled uniformly
# in roll length, each gear's teeth's pitch positions along the normal; ON = 0: perfect gears
ON, NS, S01, DS1, S02, DS2, E1, PH1, E2, PH2, NZ1, NZ2 = range(12)
NHEAD = 12
