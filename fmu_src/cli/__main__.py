"""``python -m fmu_src.cli``: the ``ancf`` command without the console script."""
from . import console

console()
