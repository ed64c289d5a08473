"""The ranges a level's numbers must lie in: the one place they are declared.

The original levels (ORIGINAL-SEMANTICS §1-§2) are 600 x 600 px worlds with gravity 200 px/s²,
densities 0 or 1, friction 0.1-0.5, elasticity 0.5 and tools within ±45 px of their placement
point. The limits below leave generous room around that and refuse only values that cannot be
meant, or that chipmunk-js would turn into an assertion, a hang or NaN:

* every number is finite (NaN and ±Infinity are refused anywhere in a file, ``meta`` included);
* ``world.dims``: two numbers in [MIN_DIM, MAX_DIM] px;
* object and block coordinates (vertices, points, positions, segment ends) lie within one
  world size of the world on every side: x in [-w, 2w], y in [-h, 2h];
* tool vertices (relative to the placement point) lie within max(w, h) of it;
* radii and widths are in [MIN_SIZE, max(w, h)]; a dynamic Segment's ends are at least
  MIN_SIZE apart; every polygon has an area of at least MIN_AREA px² (so that every dynamic
  body has a positive mass and moment, which chipmunk-js asserts);
* ``density`` is 0 (static) or in [MIN_DENSITY, MAX_DENSITY]; ``friction`` in [0, MAX_FRICTION];
  ``elasticity`` in [0, MAX_ELASTICITY] (above 1 a bounce adds energy and runs diverge);
* an initial ``velocity`` has a magnitude of at most MAX_SPEED px/s;
* ``gravity`` in [-MAX_GRAVITY, MAX_GRAVITY] px/s² (positive pulls down), ``bts`` in (0, MAX_BTS];
* a goal ``duration`` in [0, MAX_DURATION] world seconds;
* JSON nesting at most MAX_DEPTH levels deep (the suite's files nest 7 deep).
"""

from __future__ import annotations

MIN_DIM = 1.0
MIN_SIZE = 1e-3
MIN_AREA = 1e-6
MAX_DIM = 10_000.0
MIN_DENSITY = 1e-4
MAX_DENSITY = 1e4
MAX_FRICTION = 10.0
MAX_ELASTICITY = 1.0
MAX_SPEED = 10_000.0
MAX_GRAVITY = 10_000.0
MAX_BTS = 1.0
MAX_DURATION = 1_000.0
MAX_DEPTH = 32
