//! Verification panel of the coarse-grained Lennard-Jones law: writes `figures/verification/potential/`
//! (CSV data, `potential.svg`, `README.md`).
//!
//! (i) the LJ pair potential and its coarse-grained half-space laws T, B, W (paper eq. 2, 3, 12);
//! (ii) the normalised max error of the continuum law against the ase pair sums
//!      (`verification/data/ase/`) against the lattice constant, with the dividing plane d/2 outside the
//!      atoms (second order) and through the atoms (first order);
//! (iii) curvature convergence: the flat law's (f1 = f2 = 1) traction error near a sphere against r/R
//!      (the exact reference is the point-ball integral, verified by quadrature in
//!      `verification/tests/coarse_graining/integrals.rs`), and the Derjaguin force error against D/R.
//!
//! Run: `cargo run --release -p reproduce --bin verify_potential`.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use cgcm::potential::bodies::{derjaguin_force, sphere_halfspace_force};
use cgcm::potential::{HamakerLaw, LennardJones};
use reproduce::plot::{panels, write_csv, Chart, Series, Style};

const LAW: HamakerLaw = HamakerLaw::PAPER;

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// A numeric CSV with `#` comments and a header line (the verification data format).
struct Table {
    names: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl Table {
    fn read(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).with_context(|| format!("{}", path.display()))?;
        let mut lines = text
            .lines()
            .filter(|l| !l.starts_with('#') && !l.trim().is_empty());
        let names = lines
            .next()
            .context("no header")?
            .split(',')
            .map(|s| s.trim().to_string())
            .collect();
        let rows = lines
            .map(|l| l.split(',').map(|v| v.trim().parse::<f64>()).collect())
            .collect::<Result<_, _>>()?;
        Ok(Self { names, rows })
    }

    fn col(&self, name: &str) -> Result<Vec<f64>> {
        let i = self
            .names
            .iter()
            .position(|n| n == name)
            .with_context(|| format!("column {name}"))?;
        Ok(self.rows.iter().map(|r| r[i]).collect())
    }
}

/// `(a/r0, normalised max energy error)` per lattice level; `offset` moves the continuum surface by
/// `offset * d` towards the atoms (0: dividing plane d/2 outside the atoms).
fn ase_errors(lattice: &str, kind: &str, offset: f64) -> Result<Vec<(f64, f64)>> {
    let path = workspace().join(format!("verification/data/ase/{lattice}_{kind}.csv"));
    let t = Table::read(&path)?;
    let a = t.col("a_over_r0")?;
    let d = t.col("d")?;
    let beta = t.col("beta")?;
    let (x, e_d, cont): (Vec<f64>, Vec<f64>, Vec<f64>) = if kind == "probe" {
        let z = t.col("z")?;
        let e = t.col("energy")?;
        let c = (0..z.len())
            .map(|i| LAW.point_energy(z[i] + offset * d[i], beta[i]))
            .collect();
        (z, e, c)
    } else {
        let g = t.col("gap")?;
        let l = t.col("thickness")?;
        let e = t.col("energy_per_area")?;
        let c = (0..g.len())
            .map(|i| {
                let gg = g[i] + 2.0 * offset * d[i];
                LAW.energy_per_area(gg) - LAW.energy_per_area(gg + l[i])
            })
            .collect();
        (g, e, c)
    };
    let _ = x;
    let mut out: Vec<(f64, f64)> = Vec::new();
    let mut i = 0;
    while i < a.len() {
        let mut j = i;
        let (mut num, mut den) = (0.0f64, 0.0f64);
        while j < a.len() && a[j] == a[i] {
            num = num.max((e_d[j] - cont[j]).abs());
            den = den.max(cont[j].abs());
            j += 1;
        }
        out.push((a[i], num / den));
        i = j;
    }
    Ok(out)
}

fn main() -> Result<()> {
    reproduce::cli::no_options("verify_potential", "Verification panel of the coarse-grained Lennard-Jones law (writes figures/verification/potential)");
    let out = workspace().join("figures/verification/potential");
    std::fs::create_dir_all(&out)?;
    let r0 = LAW.r0;
    let c = LAW.traction_scale();

    // (i) the laws, normalised: phi/eps, T/c, B r0/c, W/(c r0) against r/r0.
    let lj = LennardJones { epsilon: 1.0, r0 };
    let xs: Vec<f64> = (0..=300).map(|i| 0.62 + 2.4 * i as f64 / 300.0).collect();
    let mut law_rows = Vec::new();
    for &x in &xs {
        let r = x * r0;
        law_rows.push(vec![
            x,
            lj.energy(r),
            LAW.traction(r) / c,
            LAW.body_force(r) * r0 / c,
            LAW.energy_per_area(r) / (c * r0),
        ]);
    }
    write_csv(
        &out.join("laws.csv"),
        &[
            "generator: reproduce/src/bin/verify_potential.rs",
            "LJ phi/eps (paper eq. 2), traction T/c (eq. 12), body force B r0/c (eq. 3), energy per area W/(c r0); c = A_H/(2 pi r0^3)",
            "A_H = 1e-19 J, r0 = 0.4 nm (paper Sec. 4)",
        ],
        &["r_over_r0", "phi_over_eps", "t_over_c", "b_r0_over_c", "w_over_c_r0"],
        &law_rows,
    )?;
    let pick = |k: usize| law_rows.iter().map(|r| (r[0], r[k])).collect::<Vec<_>>();
    let laws = Chart {
        title: "LJ law and its coarse graining".into(),
        x_label: "r / r0".into(),
        y_label: "normalised".into(),
        y_range: Some((-1.2, 1.0)),
        series: vec![
            Series::new("phi / eps (eq. 2)", pick(1), Style::line(0)),
            Series::new("T / c (eq. 12)", pick(2), Style::line(1)),
            Series::new("B r0 / c (eq. 3)", pick(3), Style::line(2)),
            Series::new("W / (c r0)", pick(4), Style::line(3)),
        ],
        ..Default::default()
    };

    // (ii) ase vs continuum.
    let mut ase_rows = Vec::new();
    let mut ase_series = Vec::new();
    let mut colour = 0;
    for lattice in ["fcc100", "bcc100"] {
        for kind in ["probe", "slabs"] {
            let plane = ase_errors(lattice, kind, 0.0)?;
            let atoms = ase_errors(lattice, kind, 0.5)?;
            for (p, q) in plane.iter().zip(&atoms) {
                ase_rows.push(vec![
                    if lattice == "fcc100" { 0.0 } else { 1.0 },
                    if kind == "probe" { 0.0 } else { 1.0 },
                    p.0,
                    p.1,
                    q.1,
                ]);
            }
            if lattice == "fcc100" {
                ase_series.push(Series::new(
                    format!("fcc100 {kind}, plane d/2 out"),
                    plane,
                    Style::line_markers(colour),
                ));
                ase_series.push(Series::new(
                    format!("fcc100 {kind}, plane at atoms"),
                    atoms,
                    Style::markers(colour),
                ));
            } else {
                ase_series.push(Series::new(
                    format!("bcc100 {kind}, plane d/2 out"),
                    plane,
                    Style::line(colour + 2),
                ));
            }
            colour += 1;
        }
    }
    let slope2: Vec<(f64, f64)> = [0.2, 1.0]
        .iter()
        .map(|&a: &f64| (a, 0.06 * a * a))
        .collect();
    ase_series.push(Series::new("slope 2", slope2, Style::line(6)));
    write_csv(
        &out.join("ase_errors.csv"),
        &[
            "generator: reproduce/src/bin/verify_potential.rs from verification/data/ase/ (verification/python/ase_slabs.py)",
            "normalised max energy error max|discrete - continuum| / max|continuum| over z (probe) or g (slabs) = 1..3 r0",
            "lattice: 0 = fcc100, 1 = bcc100; kind: 0 = probe above half-space, 1 = half-space and slab",
            "error_plane: dividing plane d/2 outside the outermost layer; error_atoms: plane through the outermost atoms",
        ],
        &["lattice", "kind", "a_over_r0", "error_plane", "error_atoms"],
        &ase_rows,
    )?;
    let ase = Chart {
        title: "ase LJ sums vs continuum (energy)".into(),
        x_label: "lattice constant a / r0".into(),
        y_label: "normalised max error".into(),
        log_x: true,
        log_y: true,
        series: ase_series,
        ..Default::default()
    };

    // (iii) curvature convergence.
    let radii: Vec<f64> = (0..=16)
        .map(|i| 10f64.powf(1.0 + 2.0 * i as f64 / 16.0))
        .collect();
    let mut curv_rows = Vec::new();
    for &rr in &radii {
        let radius = rr * r0;
        let t_err = |r: f64| {
            let exact = LAW.traction_near_sphere(r, radius);
            ((LAW.traction(r) - exact) / exact).abs()
        };
        let f_exact = sphere_halfspace_force(&LAW, radius, r0);
        let f_err = ((derjaguin_force(&LAW, radius, r0) - f_exact) / f_exact).abs();
        curv_rows.push(vec![rr, t_err(r0), t_err(0.7 * r0), f_err]);
    }
    write_csv(
        &out.join("curvature.csv"),
        &[
            "generator: reproduce/src/bin/verify_potential.rs",
            "flat-law traction error |T(r) - T_sphere(r, R)| / |T_sphere| at r = r0 and 0.7 r0 (T_sphere: eq. 4 with f1, f2, exact for a sphere)",
            "Derjaguin force error |2 pi R W(D) - F_exact| / |F_exact| at D = r0 (F_exact: sphere - half-space closed form)",
        ],
        &["radius_over_r0", "traction_error_r0", "traction_error_0p7r0", "derjaguin_error_d_r0"],
        &curv_rows,
    )?;
    let col = |k: usize| {
        curv_rows
            .iter()
            .map(|r| (1.0 / r[0], r[k]))
            .collect::<Vec<_>>()
    };
    let curvature = Chart {
        title: "curvature convergence".into(),
        x_label: "r0 / R".into(),
        y_label: "relative error".into(),
        log_x: true,
        log_y: true,
        series: vec![
            Series::new("flat-law T, r = r0", col(1), Style::line(0)),
            Series::new("flat-law T, r = 0.7 r0", col(2), Style::line(1)),
            Series::new("Derjaguin F, D = r0", col(3), Style::line(2)),
            Series::new("slope 1", vec![(1e-3, 1e-3), (1e-1, 1e-1)], Style::line(6)),
        ],
        ..Default::default()
    };

    panels(
        &out.join("potential.svg"),
        &[laws, ase, curvature],
        3,
        (560, 440),
    )?;
    std::fs::write(out.join("README.md"), CAPTION)?;
    println!("wrote {}", out.display());
    Ok(())
}

const CAPTION: &str = "# Verification: the coarse-grained Lennard-Jones law

Regenerate: `cargo run --release -p reproduce --bin verify_potential` (reads `verification/data/ase/`).

`potential.svg`, left: the LJ pair potential (paper eq. 2) and the coarse-grained half-space laws for
A_H = 1e-19 J, r0 = 0.4 nm (paper Sec. 4): traction T (eq. 12), body force B = -dT/dr (eq. 3), energy
per area W (T = -dW/dr), normalised by c = A_H/(2 pi r0^3) = 248.68 MPa. T vanishes at g0 = 15^(-1/6) r0
= 0.2547 nm, its minimum -123.57 MPa lies at 5^(-1/6) r0, and -W(g0) = 30.66 mJ/m^2. Data: `laws.csv`.

Middle: the continuum law against explicit LJ pair sums over ase fcc(100) and bcc(100) crystals
(`verification/python/ase_slabs.py`), for a probe atom above a half-crystal and for a slab above a
half-crystal, as the lattice is refined at fixed A_H. With the dividing plane half a layer spacing
outside the outermost atoms the error falls at second order (fitted rate 2.0-2.1, 2.1e-3 / 3.5e-3 at
a = r0/4/sqrt 2); with the plane through the atoms it falls at first order only. Data: `ase_errors.csv`.

Right: the flat law (f1 = f2 = 1) near a sphere of radius R errs like r/R (rate 1; 1.5e-3 at R = 1000 r0,
r = r0); with the curvature factors f1, f2 of eq. (4) it is exact (verified to 1e-13 by quadrature in
`verification/tests/coarse_graining/`). The Derjaguin approximation of the sphere - half-space force
also errs like D/R. The surface formulation with the angle factor theta_k (rates 1, exact for a flat
neighbour) is reported by the same tests. Data: `curvature.csv`.

The paper shows no such figure; it states eq. (3)-(4) are accurate for curvature radii above 10 nm
(R/r0 > 25), consistent with errors of a few per cent there.
";
