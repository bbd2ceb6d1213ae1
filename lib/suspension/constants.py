"""Physical constants of the course, defined once.

GRAVITY  gravitational acceleration [m/s^2], the source report's g = 9.81.
"""

__all__ = ["GRAVITY"]

#: Gravitational acceleration [m/s^2] (the report's value; used wherever a weight acts).
GRAVITY = 9.81
