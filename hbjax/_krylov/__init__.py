"""Newton's Krylov option: GMRES with the harmonic-block preconditioner (:mod:`hbjax._krylov._gmres`)."""

from ._gmres import (blocks_of as blocks_of, block_factor as block_factor, block_solve as block_solve, gmres_solve as gmres_solve,
                     harmonic_blocks as harmonic_blocks, lineax_gmres_solve as lineax_gmres_solve)

__all__ = ["blocks_of", "harmonic_blocks", "block_factor", "block_solve", "gmres_solve", "lineax_gmres_solve"]
