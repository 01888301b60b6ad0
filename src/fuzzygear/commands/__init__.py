"""The command line's commands, one module each (``fuzzygear ste`` is ``commands.ste``): its
typer-annotated function, whose options and docstring are the command's help, and the wiring
from the options to the modules that do the work. ``fuzzygear.cli`` registers them.
"""
