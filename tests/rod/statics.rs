//! Static reference cases (PHYSICS.md Sec. 4).
