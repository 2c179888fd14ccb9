"""Build-time sources of the ANCF beam FMU (see ``build_fmu.py``).

``slave.py`` and ``runtime/`` are copied into the FMU (under build-unique names);
``variables.py``, ``model_description.py`` and ``documentation.py`` run only at build time.
"""
