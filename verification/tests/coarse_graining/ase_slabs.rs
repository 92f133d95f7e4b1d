//! The continuum half-space laws against explicit Lennard-Jones pair sums over ase crystal slabs.
//!
//! Reference data: `verification/data/ase/{fcc100,bcc100}_{probe,slabs}.csv` and `convergence.csv`,
//! written by `verification/python/ase_slabs.py` (ase 3.29.0; explicit pair sums with a smooth cutoff
//! and a continuum tail; the cutoff changes the sums by <= 1.2e-3 relative on a = r0 and <= 2.4e-5 on
//! the finest lattice, below 5 % of the errors measured here, see `convergence.csv`).
//!
//! **Where a lattice's surface lies (the dividing plane).** We put the continuum surface half a layer
//! spacing `d/2` outside the outermost atom layer. Justification: a lattice of layers at spacing `d`
//! with areal density `beta d` is, along the normal, a midpoint-rule quadrature of the continuum
//! integral when each layer owns the slab `[z_j - d/2, z_j + d/2]`; the continuum body then begins
//! `d/2` outside the last layer, and the discrete-to-continuum error is `O(d^2)` (the in-plane sums of
//! a smooth function converge exponentially, Poisson summation). Any other plane, e.g. through the
//! atom centres, shifts the continuum by `O(d)` and leaves an `O(d)` error: the test
//! `dividing_plane_through_the_atoms_is_first_order` shows the rate drops to 1. With this plane two
//! half-crystals at gap 0 are the perfect crystal, and the volume per atom is exactly `1/beta`.
//!
//! Error measure for a lattice constant `a`: `max_x |discrete - continuum| / max_x |continuum|` over the
//! tabulated distances (a normalised max-norm; pointwise relative errors are meaningless at the zeros
//! of the energy and the force, which lie inside the range 0.6..2 r0).

use super::quad::log_log_slope;
use cgcm::potential::{HamakerLaw, LennardJones};
use verification::{read_table, Table};

const LAW: HamakerLaw = HamakerLaw::PAPER;
pub const LATTICES: [&str; 2] = ["fcc100", "bcc100"];

/// One refinement level: `(a/r0, energy error, force error)`.
pub type Level = (f64, f64, f64);

/// Rows of `table` grouped by the column `a_over_r0` (in file order).
fn levels(table: &Table) -> Vec<(f64, Vec<usize>)> {
    let mut out: Vec<(f64, Vec<usize>)> = Vec::new();
    for (i, &a) in table.col("a_over_r0").iter().enumerate() {
        match out.last_mut() {
            Some((b, rows)) if *b == a => rows.push(i),
            _ => out.push((a, vec![i])),
        }
    }
    out
}

fn normalised_max_error(discrete: &[f64], continuum: &[f64]) -> f64 {
    let num = discrete
        .iter()
        .zip(continuum)
        .map(|(d, c)| (d - c).abs())
        .fold(0.0, f64::max);
    let den = continuum.iter().map(|c| c.abs()).fold(0.0, f64::max);
    num / den
}

/// The data's `eps` and `beta` must give A_H = 1e-19 J (PAPER): checked, since the continuum side
/// uses `HamakerLaw::PAPER`.
fn check_hamaker(t: &Table, i: usize) {
    let lj = LennardJones {
        epsilon: t.col("eps")[i],
        r0: LAW.r0,
    };
    let beta = t.col("beta")[i];
    let ah = lj.hamaker_constant(beta, beta);
    assert!(
        ((ah - LAW.hamaker) / LAW.hamaker).abs() < 1e-10,
        "A_H = {ah:e}"
    );
}

/// Probe above a half-space: errors per level. `plane_offset` moves the continuum surface from the
/// data's dividing plane (`d/2` outside the atoms) by `plane_offset * d` towards the atoms.
pub fn probe_errors(lattice: &str, plane_offset: f64) -> Vec<Level> {
    let t = read_table(format!("ase/{lattice}_probe.csv"));
    levels(&t)
        .into_iter()
        .map(|(a, rows)| {
            let (mut e_d, mut e_c, mut f_d, mut f_c) = (vec![], vec![], vec![], vec![]);
            for &i in &rows {
                check_hamaker(&t, i);
                let beta = t.col("beta")[i];
                let z = t.col("z")[i] + plane_offset * t.col("d")[i];
                e_d.push(t.col("energy")[i]);
                f_d.push(t.col("force")[i]);
                e_c.push(LAW.point_energy(z, beta));
                f_c.push(-LAW.point_energy_derivative(z, beta));
            }
            (
                a,
                normalised_max_error(&e_d, &e_c),
                normalised_max_error(&f_d, &f_c),
            )
        })
        .collect()
}

/// Half-space and slab of thickness L at gap g: continuum `W(g) - W(g + L)`, `T(g) - T(g + L)`.
pub fn slab_errors(lattice: &str, plane_offset: f64) -> Vec<Level> {
    let t = read_table(format!("ase/{lattice}_slabs.csv"));
    levels(&t)
        .into_iter()
        .map(|(a, rows)| {
            let (mut e_d, mut e_c, mut f_d, mut f_c) = (vec![], vec![], vec![], vec![]);
            for &i in &rows {
                check_hamaker(&t, i);
                let d = t.col("d")[i];
                // thickness L = n d exactly (the layers own d each)
                let l = t.col("thickness")[i];
                assert!((l - t.col("n_layers")[i] * d).abs() < 1e-6 * l);
                let g = t.col("gap")[i] + 2.0 * plane_offset * d;
                e_d.push(t.col("energy_per_area")[i]);
                f_d.push(t.col("traction")[i]);
                e_c.push(LAW.energy_per_area(g) - LAW.energy_per_area(g + l));
                f_c.push(LAW.traction(g) - LAW.traction(g + l));
            }
            (
                a,
                normalised_max_error(&e_d, &e_c),
                normalised_max_error(&f_d, &f_c),
            )
        })
        .collect()
}

/// Fitted rates (energy, force) of the error against `a`, over the asymptotic levels `a/r0 <= 1/2`.
pub fn rates(rows: &[Level]) -> (f64, f64) {
    let rows: Vec<&Level> = rows.iter().filter(|r| r.0 <= 0.5 + 1e-12).collect();
    let a: Vec<f64> = rows.iter().map(|r| r.0).collect();
    let e: Vec<f64> = rows.iter().map(|r| r.1).collect();
    let f: Vec<f64> = rows.iter().map(|r| r.2).collect();
    (log_log_slope(&a, &e), log_log_slope(&a, &f))
}

fn print(name: &str, rows: &[Level]) {
    for r in rows {
        println!(
            "{name}: a/r0 = {:.4}: energy error {:.3e}, force error {:.3e}",
            r.0, r.1, r.2
        );
    }
    let (re, rf) = rates(rows);
    println!("{name}: fitted rates (a/r0 <= 1/2): energy {re:.3}, force {rf:.3}");
}

/// Goal: the continuum laws (point energy `Phi = T/beta`, force `B/beta`; slab energy per area
/// `W(g) - W(g+L)` and traction `T(g) - T(g+L)`) converge to the discrete LJ sums at second order in
/// the lattice constant, with the dividing plane d/2 outside the outermost layer.
/// Setup: fcc(100) and bcc(100), a/r0 = 1 .. 2^-5/2 (six levels, ratio 2^-1/2), eps scaled to keep
/// A_H = 1e-19 J; probe distances z/r0 = 1..3, slab gaps g/r0 = 1..3, upper slab L ~ 2 r0.
/// Reference: `verification/data/ase/*_{probe,slabs}.csv` (`verification/python/ase_slabs.py`).
/// Tolerance: fitted rates on a/r0 <= 1/2 in [1.8, 2.2] (midpoint rule: error = c2 d^2 + c4 d^4, the
/// d^4 part shifts the slope by < 0.1 for d/z <= 1/4); finest normalised errors below 5e-3 (measured
/// 2.1e-3 probe, 3.5e-3 slabs). A factor, sign or exponent error in Phi, B, W or T gives an O(1) error
/// that does not decrease, failing both the rate and the bound.
#[test]
fn continuum_law_converges_to_the_ase_sums_at_second_order() {
    for lattice in LATTICES {
        for (kind, rows) in [
            ("probe", probe_errors(lattice, 0.0)),
            ("slabs", slab_errors(lattice, 0.0)),
        ] {
            let name = format!("{lattice} {kind}");
            print(&name, &rows);
            let (re, rf) = rates(&rows);
            assert!((re - 2.0).abs() < 0.2, "{name}: energy rate {re}");
            assert!((rf - 2.0).abs() < 0.2, "{name}: force rate {rf}");
            let finest = rows.last().expect("levels");
            assert!(
                finest.1 < 5e-3 && finest.2 < 5e-3,
                "{name}: finest {finest:?}"
            );
            // and the error does decrease monotonically from level to level
            for w in rows.windows(2) {
                assert!(w[1].1 < w[0].1 && w[1].2 < w[0].2, "{name}: {w:?}");
            }
        }
    }
}

/// Goal: justify the dividing plane: with the continuum surface through the outermost atom centres
/// (d/2 further in) the error is first order and 30 times larger on the finest lattice.
/// Setup and reference: as above, continuum distances increased by d/2 (probe) and d (two surfaces).
/// Tolerance: rates in [0.85, 1.25] (an O(d) shift of an O(1) law); finest error > 20x the d/2-plane
/// error (measured 0.12 vs 2.1e-3 and 0.19 vs 3.5e-3).
#[test]
fn dividing_plane_through_the_atoms_is_first_order() {
    for lattice in LATTICES {
        for (kind, atoms, plane) in [
            (
                "probe",
                probe_errors(lattice, 0.5),
                probe_errors(lattice, 0.0),
            ),
            (
                "slabs",
                slab_errors(lattice, 0.5),
                slab_errors(lattice, 0.0),
            ),
        ] {
            let name = format!("{lattice} {kind}, atom plane");
            print(&name, &atoms);
            let (re, rf) = rates(&atoms);
            assert!(re > 0.85 && re < 1.25, "{name}: energy rate {re}");
            assert!(rf > 0.85 && rf < 1.25, "{name}: force rate {rf}");
            let (a, p) = (atoms.last().expect("levels"), plane.last().expect("levels"));
            assert!(
                a.1 > 20.0 * p.1 && a.2 > 20.0 * p.2,
                "{name}: {a:?} vs {p:?}"
            );
        }
    }
}

/// Goal: the reference sums are converged far below the errors they are used to measure.
/// Setup: `convergence.csv`: relative changes of energy and force when the smooth cutoff (r_on, r_c)
/// grows from (1, 2) nm by 1.5, on the coarsest and finest lattices; and the ase-calculator cross-check
/// recorded in its header.
/// Tolerance: every cutoff change < 5 % of the discretisation error measured on that lattice and
/// quantity (so the rates above are not produced by the cutoff); dropping the tail changes the results
/// by more than the finest discretisation error (the tail correction matters); the ase calculator and
/// the numpy sum agree to 1e-10 (the same sum in two codes; round-off only).
#[test]
fn ase_reference_sums_are_converged() {
    let t = read_table("ase/convergence.csv");
    for i in 0..t.len() {
        let lattice = LATTICES[t.col("lattice_id")[i] as usize];
        let kind = t.col("kind")[i] as usize;
        let a = t.col("a_over_r0")[i];
        let rows = if kind == 0 {
            probe_errors(lattice, 0.0)
        } else {
            slab_errors(lattice, 0.0)
        };
        let level = rows
            .iter()
            .find(|r| (r.0 - a).abs() < 1e-9)
            .expect("level in the data");
        let (de, df) = (
            t.col("energy_change_cutoff")[i],
            t.col("force_change_cutoff")[i],
        );
        println!("{lattice} kind {kind} a/r0 = {a:.3}: cutoff changes {de:.1e}, {df:.1e} vs errors {:.1e}, {:.1e}", level.1, level.2);
        assert!(de < 0.05 * level.1 && df < 0.05 * level.2, "row {i}");
        let finest = rows.last().expect("levels");
        assert!(t.col("energy_change_no_tail")[i] > finest.1, "row {i}");
    }
    let line = t
        .comments
        .iter()
        .find(|c| c.starts_with("ase cross-check"))
        .expect("cross-check line");
    let diffs: Vec<f64> = line
        .split("rel. diff ")
        .skip(1)
        .map(|s| {
            s.split(|c: char| c == ',' || c.is_whitespace())
                .next()
                .expect("number")
                .parse()
                .expect("a number")
        })
        .collect();
    assert_eq!(diffs.len(), 2, "{line}");
    assert!(diffs.iter().all(|&d| d < 1e-10), "{line}");
}
