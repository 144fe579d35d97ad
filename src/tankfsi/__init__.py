"""tankfsi: ALE fluid-structure simulator for baffled liquid-fuel tanks under boost acceleration.

The method follows the coupled ALE finite element analysis of a cylindrical tank with disc
baffles under a vertical step acceleration (see docs/theory.md). SI units everywhere.
"""

__version__ = "0.1.0"
