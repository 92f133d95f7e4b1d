//! Continuum law against the ase pair sums (filled in by the next commit).
