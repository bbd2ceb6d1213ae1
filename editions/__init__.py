"""The course's generated editions: a student edition and an nbgrader lab edition.

Both are derived from the lessons in ``notebooks/`` (never edited by hand)::

    python -m editions            # build/student/ and build/lab/ (source and release)

See ``editions/INSTRUCTORS.md`` for the nbgrader workflow.
"""
