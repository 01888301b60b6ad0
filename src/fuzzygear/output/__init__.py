"""What the commands and the studies write and print: files renamed into place whole
(``atomic``), the CSV files (``files``), the figures (``figures``, with the curves' values
between positions in ``curves``), the study's netCDF dataset (``dataset``) and HTML report
(``report``), the helper processes that draw and write them (``drawing``) and the terminal's
lines and tables (``terminal``).

Nothing is imported here: matplotlib and xarray load only in the modules that draw and write,
and these run in helper processes where they can.
"""
