"""Errors of the shell structure: every message names the cause and what to change."""

from __future__ import annotations


class ShellError(ValueError):
    """Invalid shell input (thickness, material, supports) or an unsolvable structure."""


class ConvergenceError(ShellError):
    """Newton-Raphson did not converge (static increment or Newmark step)."""
