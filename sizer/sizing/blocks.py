"""The variables of an NLP as named blocks: each declared once, with its size and bounds; offsets derived.

As AeroSandbox's ``Opti.variable(init_guess, scale, lower_bound)`` or OpenMDAO's ``add_design_var``
declare them: :meth:`VariableBlocks.add` creates a block's CasADi symbol and records where it sits in
``x``, so the vector, its bounds, a start point and the reading of a solution all follow from the one
list of declarations.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np


@dataclass(frozen=True)
class Block:
    """One block of ``x``: ``size`` entries from ``start``, each within [lower, upper] (scaled units)."""

    name: str
    start: int
    size: int
    lower: float = -np.inf
    upper: float = np.inf

    @property
    def slice(self) -> slice:
        return slice(self.start, self.start + self.size)

    @property
    def index(self) -> int:
        """The entry of a block of size one."""
        if self.size != 1:
            raise ValueError(f"block {self.name} has {self.size} entries, not one")
        return self.start


class VariableBlocks:
    """The blocks of an NLP's ``x`` in declaration order."""

    def __init__(self):
        self._blocks: dict[str, Block] = {}
        self._symbols: list = []
        self.size = 0

    def add(self, name: str, size: int = 1, lower: float = -np.inf, upper: float = np.inf):
        """Declare a block; returns its symbol (an SX column of ``size`` entries)."""
        if name in self._blocks:
            raise ValueError(f"block {name} declared twice")
        self._blocks[name] = Block(name, self.size, size, lower, upper)
        self.size += size
        symbol = ca.SX.sym(name, size)
        self._symbols.append(symbol)
        return symbol

    def __getitem__(self, name: str) -> Block:
        return self._blocks[name]

    def __contains__(self, name: str) -> bool:
        return name in self._blocks

    def __iter__(self):
        return iter(self._blocks.values())

    def vector(self):
        """``x``: every block's symbol, stacked in declaration order."""
        return ca.vertcat(*self._symbols)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """(lbx, ubx) of the declared bounds."""
        lbx, ubx = np.full(self.size, -np.inf), np.full(self.size, np.inf)
        for b in self:
            lbx[b.slice], ubx[b.slice] = b.lower, b.upper
        return lbx, ubx
