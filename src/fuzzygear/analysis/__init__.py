"""Analyses of a case that join the case file and the solvers, without fuzzy numbers: the
``fuzzygear params`` table, the Harris map, the validation against stored FE curves, and
MUBOCO-PR identified on (or compared with) a reference STE curve."""
