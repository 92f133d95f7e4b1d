//! The adhesion line load of the paper (eq. 10-13) on a 3-D rod element against a rigid flat
//! substrate.
//!
//! # Formulation
//! The substrate is the plane `n_s . x = h_s` with unit normal `n_s` pointing to the rod. At a
//! point of the element's axis ([`super::element`]'s interpolation: centreline `phi`, rotation
//! `Lambda`), the section's centre is at the height `r = n_s . phi - h_s`; its thickness
//! director `a2 = Lambda e2` and width director `a3 = Lambda e3` ([`super::section`]) have the
//! components `c2 = n_s . a2` and `c3 = n_s . a3` along the normal. The coarse-grained body force
//! depends on a material point only through its distance to the plane, so the section's energy
//! per reference length is an integral over its width of the planar rod's through-thickness
//! integral `G_W` ([`crate::adhesion::section`]; per unit width, at centre height `r`, `cos theta
//! = c`, thickness `h`):
//!
//! ```text
//! e = int_{-w/2}^{w/2} G_W(r + eta c3, c2; h) d eta
//! ```
//!
//! For a section whose width direction is parallel to the substrate (`c3 = 0`: every section of
//! a rod bent in a plane normal to the substrate, the paper's spatula) this is exactly the planar
//! rod's `e = w G_W(r, c2)`, with `c2 = cos theta` of the planar director angle. The width
//! integral is evaluated with a Gauss rule of [`LineLoad3::with_width_points`] points (1 point is the
//! planar rule `w G_W(r, c2)` at every orientation: the section's orientation enters only through
//! the angle between its thickness direction and the substrate normal; more points resolve a
//! section rolled about its axis, whose one edge comes closer to the substrate).
//!
//! The derivatives of `G_W` are the planar section integrals: with `c = cos theta` the planar
//! code's `theta` derivatives (`dc/dtheta = -sin theta`) give
//!
//! ```text
//! dG_W/dr = -G_T    dG_W/dc = H_W    d2G_W/dr2 = G_B    d2G_W/drdc = -H_T    d2G_W/dc2 = K_W
//! ```
//!
//! The element energy `Pi = sum_q sum_k w_k e_k ds_q` (axial Gauss points `q` with the reference
//! arc length `ds_q = |X_xi| w_q`, width points `k`, width `w` and thickness `h` linear between
//! the element ends) is evaluated once over [`super::jet`] numbers seeded with the element's
//! increments, as the rod element's strain energy, and gives:
//!
//! - [`MomentTreatment::Consistent`]: force `f = dPi` on all six dofs of each node (the spatial
//!   moment on the rotations) and the tangent `K = H - 1/2 hat(f_psi)` of the multiplicative
//!   update ([`super::element`] module docs);
//! - [`MomentTreatment::Neglected`] (the paper's choice, Sec. 4): the force on the translations
//!   only, `f_u = dPi/du`, `f_psi = 0`, and its exact derivative `K[u, .] = H[u, .]`, `K[psi, .]
//!   = 0` (unsymmetric).
//!
//! The force is the gradient of the energy (the rod element's internal-force convention:
//! equilibrium is `f_int + f_adh = f_ext`).
//!
//! # Checks (`tests/rod3d_adhesion.rs`)
//! The planar cases equal the planar [`crate::adhesion::AdhesionLineLoad`] element by element
//! (force and tangent, both moment treatments); the force and tangent match central differences
//! of the energy and of the force (perturbed through the multiplicative update) for an element
//! tilted and rolled out of plane; the energy is invariant under rotations about the substrate
//! normal and translations along the substrate; the width rule converges to an adaptive
//! reference integral for a rolled section.

use super::element::{multiplicative_correction, Rod3Element, MAX_NODES, NODE_DOFS};
use super::jet::{Dual, Jet, Scalar};
use crate::adhesion::section::{lowest_height, section_integrals};
use crate::adhesion::MomentTreatment;
use crate::potential::HamakerLaw;
use crate::rod::shape::{gauss_legendre, lagrange};
use crate::{Error, Result};
use nalgebra::{UnitQuaternion, Vector3};

/// A rigid flat substrate: the plane `normal . x = height`, `normal` a unit vector pointing to
/// the rod.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane {
    /// Unit outward normal `n_s`.
    pub normal: Vector3<f64>,
    /// `n_s . x` on the plane \[m\].
    pub height: f64,
}

/// The width and thickness of an adhesive element's sections, each linear in the parent
/// coordinate between the element ends (`xi = -1, +1`) \[m\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdhesiveSection {
    /// Width `w` (along `a3`) at the two ends \[m\].
    pub width: [f64; 2],
    /// Thickness `h` (along `a2`) at the two ends \[m\].
    pub thickness: [f64; 2],
}

/// The line load's law, substrate and quadrature (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct LineLoad3 {
    law: HamakerLaw,
    plane: Plane,
    moment: MomentTreatment,
    axial_rule: (Vec<f64>, Vec<f64>),
    width_rule: (Vec<f64>, Vec<f64>),
}

impl LineLoad3 {
    /// A line load with `points` Gauss points along each element and one across the width (the
    /// planar rule); the plane's normal must be a unit vector (to 1e-12) and its height finite.
    pub fn new(
        law: HamakerLaw,
        plane: Plane,
        moment: MomentTreatment,
        points: usize,
    ) -> Result<Self> {
        if !(plane.normal.iter().all(|v| v.is_finite())
            && (plane.normal.norm() - 1.0).abs() <= 1e-12)
        {
            return Err(Error::invalid(
                "plane.normal",
                format!("{:?}", plane.normal.as_slice()),
                "must be a unit vector (|n| = 1 within 1e-12)",
            ));
        }
        if !plane.height.is_finite() {
            return Err(Error::invalid(
                "plane.height",
                plane.height,
                "must be finite [m]",
            ));
        }
        if !(law.hamaker > 0.0 && law.r0 > 0.0 && law.hamaker.is_finite() && law.r0.is_finite()) {
            return Err(Error::invalid(
                "law",
                format!("A_H = {}, r0 = {}", law.hamaker, law.r0),
                "Hamaker constant and r0 must be positive and finite",
            ));
        }
        LineLoad3 {
            law,
            plane,
            moment,
            axial_rule: gauss_legendre(1),
            width_rule: gauss_legendre(1),
        }
        .with_points(points)
    }

    /// Gauss points along each element (1..=64).
    pub fn with_points(mut self, points: usize) -> Result<Self> {
        if !(1..=64).contains(&points) {
            return Err(Error::invalid("points", points, "must be 1..=64"));
        }
        self.axial_rule = gauss_legendre(points);
        Ok(self)
    }

    /// Gauss points across the section's width (1..=64; 1 is the planar rule, module docs).
    pub fn with_width_points(mut self, width_points: usize) -> Result<Self> {
        if !(1..=64).contains(&width_points) {
            return Err(Error::invalid(
                "width_points",
                width_points,
                "must be 1..=64",
            ));
        }
        self.width_rule = gauss_legendre(width_points);
        Ok(self)
    }

    /// Gauss points along each element.
    pub fn points(&self) -> usize {
        self.axial_rule.0.len()
    }

    /// Gauss points across the width.
    pub fn width_points(&self) -> usize {
        self.width_rule.0.len()
    }

    /// The substrate.
    pub fn plane(&self) -> &Plane {
        &self.plane
    }

    /// Adhesion energy \[J\] of `element` with sections `section` at node positions `x` and
    /// rotations `q` (element order).
    pub fn energy(
        &self,
        element: &Rod3Element,
        section: &AdhesiveSection,
        x: &[Vector3<f64>],
        q: &[UnitQuaternion<f64>],
    ) -> Result<f64> {
        let (xs, qs) = nodal_f64(element, x, q);
        self.energy_generic(element, section, &xs, &qs)
    }

    /// Force `fe` (overwritten, `6 (p + 1)` entries; module docs for its sign and the moment
    /// treatment) and, if given, the tangent `ke` (overwritten, row-major) of `element` at node
    /// positions `x` and rotations `q`; returns the adhesion energy \[J\]. Fails, naming the element
    /// point, where a section touches or crosses the substrate.
    pub fn element(
        &self,
        element: &Rod3Element,
        section: &AdhesiveSection,
        x: &[Vector3<f64>],
        q: &[UnitQuaternion<f64>],
        fe: &mut [f64],
        ke: Option<&mut [f64]>,
    ) -> Result<f64> {
        match element.nodes().len() {
            2 => self.differentiate::<12>(element, section, x, q, fe, ke),
            3 => self.differentiate::<18>(element, section, x, q, fe, ke),
            _ => self.differentiate::<24>(element, section, x, q, fe, ke),
        }
    }

    fn differentiate<const N: usize>(
        &self,
        element: &Rod3Element,
        section: &AdhesiveSection,
        x: &[Vector3<f64>],
        q: &[UnitQuaternion<f64>],
        fe: &mut [f64],
        ke: Option<&mut [f64]>,
    ) -> Result<f64> {
        let m = element.nodes().len();
        let consistent = self.moment == MomentTreatment::Consistent;
        let is_rotation = |a: usize| a % NODE_DOFS >= 3;
        let force = |g: &[f64; N], fe: &mut [f64]| {
            for a in 0..N {
                fe[a] = if consistent || !is_rotation(a) {
                    g[a]
                } else {
                    0.0
                };
            }
        };
        let Some(k) = ke else {
            // the force only: the same gradient without the Hessian's work (module `jet`)
            let (xs, qs) = element.seeded::<Dual<N>, N>(x, q);
            let e = self.energy_generic(element, section, &xs, &qs)?;
            force(&e.g, fe);
            return Ok(e.v);
        };
        let (xs, qs) = element.seeded::<Jet<N>, N>(x, q);
        let e: Jet<N> = self.energy_generic(element, section, &xs, &qs)?;
        force(&e.g, fe);
        for a in 0..N {
            for b in 0..N {
                k[a * N + b] = if consistent || !is_rotation(a) {
                    e.hessian(a, b)
                } else {
                    0.0
                };
            }
        }
        if consistent {
            multiplicative_correction(&e.g, m, k);
        }
        Ok(e.v)
    }

    fn energy_generic<S: Scalar>(
        &self,
        element: &Rod3Element,
        section: &AdhesiveSection,
        x: &[[S; 3]; MAX_NODES],
        q: &[super::rotation::Quat<S>; MAX_NODES],
    ) -> Result<S> {
        let order = element.order();
        let x_ref = element.reference_positions();
        let nrm = [
            S::cst(self.plane.normal.x),
            S::cst(self.plane.normal.y),
            S::cst(self.plane.normal.z),
        ];
        let zero = S::cst(0.0);
        let one = S::cst(1.0);
        let (mut n, mut dn) = ([0.0; MAX_NODES], [0.0; MAX_NODES]);
        let mut total = zero;
        for (&xi, &wq) in self.axial_rule.0.iter().zip(&self.axial_rule.1) {
            lagrange(order, xi, &mut n, &mut dn);
            let mut dx = Vector3::zeros();
            for (a, xa) in x_ref.iter().enumerate() {
                dx += dn[a] * xa;
            }
            let ds = dx.norm() * wq;
            let t = 0.5 * (1.0 + xi);
            let w = (1.0 - t) * section.width[0] + t * section.width[1];
            let h = (1.0 - t) * section.thickness[0] + t * section.thickness[1];
            let (phi, lam) = element.frame(x, q, &n);
            let r = super::rotation::dot(&nrm, &phi) - S::cst(self.plane.height);
            let c2 = super::rotation::dot(&nrm, &lam.rotate(&[zero, one, zero]));
            let c3 = super::rotation::dot(&nrm, &lam.rotate(&[zero, zero, one]));
            for (&eta, &ww) in self.width_rule.0.iter().zip(&self.width_rule.1) {
                // one point: eta = 0, the planar rule w G_W(r, c2) exactly
                let rk = r + c3.scale(0.5 * w * eta);
                let Some(g) = section_integrals(&self.law, rk.val(), c2.val(), h) else {
                    return Err(Error::NonFinite {
                        what: format!(
                            "3-D adhesion line load: a section penetrates the substrate at xi = \
                             {xi:.4}, width coordinate {eta:.4} (lowest height {:.4e} m <= 0)",
                            lowest_height(rk.val(), c2.val(), h)
                        ),
                        step: 0,
                        time: 0.0,
                        iteration: 0,
                    });
                };
                let ek = S::chain2(&rk, &c2, g.g_w, [-g.g_t, g.h_w], [g.g_b, -g.h_t, g.k_w]);
                total = total + ek.scale(0.5 * w * ww * ds);
            }
        }
        if !total.val().is_finite() {
            return Err(Error::NonFinite {
                what: "3-D adhesion line load: element energy (gap too small)".into(),
                step: 0,
                time: 0.0,
                iteration: 0,
            });
        }
        Ok(total)
    }
}

fn nodal_f64(
    element: &Rod3Element,
    x: &[Vector3<f64>],
    q: &[UnitQuaternion<f64>],
) -> (
    [[f64; 3]; MAX_NODES],
    [super::rotation::Quat<f64>; MAX_NODES],
) {
    let mut xs = [[0.0; 3]; MAX_NODES];
    let mut qs = [super::rotation::Quat {
        w: 1.0,
        v: [0.0; 3],
    }; MAX_NODES];
    for i in 0..element.nodes().len() {
        xs[i] = [x[i].x, x[i].y, x[i].z];
        qs[i] = super::rotation::Quat::from_unit(&q[i]);
    }
    (xs, qs)
}
