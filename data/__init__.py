"""The course's parameter sets (JSON), shipped as the package data ``suspension.parameter_sets``.

This file only makes the folder a package, so that pyproject.toml can map it into the
library (wheel and editable install alike) and ``suspension.data`` finds it with
``importlib.resources``. The data are the ``*.json`` files beside it.
"""
