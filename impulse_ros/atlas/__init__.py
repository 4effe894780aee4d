"""
The performability atlas (``impulse-atlas``): the paper's §5.4 answers for every goal at once.

:mod:`.goals` plans and answers goals (no Dask), :mod:`.run` distributes their chunks on Dask
and writes Parquet, :mod:`.figures` draws the maps, :mod:`.cli` is the command.  Dask, pyarrow
and matplotlib are optional extras of this tool only.
"""
