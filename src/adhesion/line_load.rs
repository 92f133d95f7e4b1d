//! The rod adhesion line load against a rigid flat substrate (paper eq. 10-13) as an [`Effect`].
//!
//! See the [module docs of `adhesion`](super) for the derivation. Per quadrature point, with the
//! section integrals `G_W, G_T, G_B, H_W, H_T, K_W` of [`super::section`] (`c = cos theta`,
//! `s = sin theta`, width `w`), the energy per reference length `e(r_M, theta) = w G_W` has
//!
//! ```text
//! e_r  = -w G_T                 e_theta = -s w H_W
//! e_rr =  w G_B                 e_rtheta = s w H_T
//! e_thetatheta = -c w H_W + s^2 w K_W
//! ```
//!
//! and the element residual (the effect adds `f_c`, paper eq. 9-10) and tangent are
//!
//! ```text
//! R_{a,y}     = int N_a e_r dS                       (both variants: paper eq. 10)
//! R_{a,theta} = int N_a e_theta dS                   (Consistent only)
//! K_{ay,by} = int N_a N_b e_rr dS,  K_{ay,b theta} = int N_a N_b e_rtheta dS   (both)
//! K_{a theta,by} = int N_a N_b e_rtheta dS, K_{a theta,b theta} = int N_a N_b e_thetatheta dS (Consistent)
//! ```
//!
//! `dS = |dX/dxi| dxi` from the reference nodes. The `x` dofs get nothing (flat substrate). The
//! `Neglected` tangent is the exact derivative of its residual and is non-symmetric
//! (`K_{ay,b theta} != 0 = K_{a theta,by}`).

use super::section::{lowest_height, section_integrals};
use crate::model::{dof, BlockPositions, Effect, EnergyKind, MatrixSink, State};
use crate::potential::HamakerLaw;
use crate::rod::shape::{gauss_legendre, lagrange, MAX_ORDER};
use crate::{Error, Result};
use nalgebra::Vector2;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Largest number of nodes of an element.
const MAX_NODES: usize = MAX_ORDER + 1;
/// Largest number of local dofs (3 per node).
const MAX_DOFS: usize = 3 * MAX_NODES;

/// Default cutoff in units of `r0`: 40 r0 (16 nm for the paper's r0 = 0.4 nm). There
/// `|T| = 0.671 (r0/g)^3 |T_min| = 1.05e-5 |T_min|` and `|W| = 3.4e-4 Delta gamma` per area (see
/// the module docs of `adhesion`).
pub const DEFAULT_CUTOFF_R0: f64 = 40.0;

/// Default quadrature: [`LineLoadQuadrature::Adaptive`] with 8 points per sub-interval, gap ratio
/// 1 and at most 64 sub-intervals. Measured (tests/adhesion.rs, `quadrature_convergence`) on
/// quadratic pad elements 2-10 nm long, inclined 2-60 deg, lowest gap 0.3 nm: element force error
/// <= 2.1e-9 relative, rate 2 ln(3 + sqrt 8) per point as the Bernstein-ellipse bound predicts. Plain
/// Gauss with 12 points reaches 3e-16 on flat elements but only 2e-2 on a 10 nm element at 60 deg;
/// flat elements cost 8 evaluations either way.
pub const DEFAULT_QUADRATURE: LineLoadQuadrature = LineLoadQuadrature::Adaptive {
    points: 8,
    gap_ratio: 1.0,
    max_subintervals: 64,
};

/// Largest number of Gauss points per element or sub-interval accepted.
pub const MAX_GAUSS_POINTS: usize = 64;

/// A rigid flat substrate: the plane `y = height` with outward normal `n_s = +e_y`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FlatSubstrate {
    /// Height `y_s` of the substrate surface \[m\].
    pub height: f64,
}

/// Whether the line load exerts a moment on the rod's rotation dofs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MomentTreatment {
    /// The paper's choice (Sec. 4): force on the translations only; tangent = exact derivative of
    /// that force w.r.t. all dofs (non-symmetric). Not conservative.
    Neglected,
    /// The exact gradient of the energy, including the moment `dPi/dtheta`; symmetric tangent;
    /// conservative.
    Consistent,
}

/// Quadrature of the line load along each element.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LineLoadQuadrature {
    /// Gauss-Legendre with `points` points per element.
    Gauss {
        /// Points per element (1..=64).
        points: usize,
    },
    /// Composite Gauss: the element is split into `m` equal sub-intervals, each with `points`
    /// points, where `m = ceil((1 + 2 lambda) Delta g / (gap_ratio g_min))` is chosen from the
    /// current lowest nodal gaps (`Delta g` their spread, `g_min = max(min gap, r0/2)`, `lambda` the
    /// interpolation overshoot bound of the element order), clamped to `1..=max_subintervals`. A
    /// sub-interval then spans a gap change of at most `gap_ratio g_min`, so the law's nearest pole
    /// (at gap 0) is at least `1/gap_ratio` sub-interval lengths away. `m` changes with the state,
    /// so the residual jumps (at the quadrature-error level) when it does.
    Adaptive {
        /// Points per sub-interval (1..=64).
        points: usize,
        /// Largest gap change per sub-interval relative to the smallest gap (> 0).
        gap_ratio: f64,
        /// Upper bound of sub-intervals per element (>= 1).
        max_subintervals: usize,
    },
}

impl Default for LineLoadQuadrature {
    fn default() -> Self {
        DEFAULT_QUADRATURE
    }
}

impl LineLoadQuadrature {
    fn points(&self) -> usize {
        match *self {
            LineLoadQuadrature::Gauss { points } | LineLoadQuadrature::Adaptive { points, .. } => {
                points
            }
        }
    }
}

/// One adhesive rod element: its nodes, reference geometry, width and thickness.
#[derive(Debug, Clone, PartialEq)]
pub struct LineLoadElement {
    /// The `order + 1` global node ids, ordered end, end, interior (as [`crate::rod::shape`]).
    pub nodes: Vec<usize>,
    /// Reference positions of those nodes \[m\].
    pub x_ref: Vec<Vector2<f64>>,
    /// Reference director angle `theta_0` at those nodes \[rad\]; the current angle is
    /// `theta_0 + u_theta`.
    pub theta0: Vec<f64>,
    /// Lagrange order of the interpolation (1..=3).
    pub order: usize,
    /// Out-of-plane width `w` at the two element ends (parent `xi = -1, +1`), linear between \[m\].
    pub width: [f64; 2],
    /// Thickness `h` at the two element ends, linear between \[m\].
    pub thickness: [f64; 2],
}

impl LineLoadElement {
    /// An element of order `nodes.len() - 1`, validated.
    pub fn new(
        nodes: Vec<usize>,
        x_ref: Vec<Vector2<f64>>,
        theta0: Vec<f64>,
        width: [f64; 2],
        thickness: [f64; 2],
    ) -> Result<Self> {
        let e = LineLoadElement {
            order: nodes.len().saturating_sub(1),
            nodes,
            x_ref,
            theta0,
            width,
            thickness,
        };
        e.validate("element")?;
        Ok(e)
    }

    /// The convenience constructor for mesh builders: take the reference positions and director
    /// angles of `nodes` from the model-wide arrays `positions` and `theta0_of_node` (indexed by
    /// global node id).
    pub fn from_mesh(
        nodes: &[usize],
        positions: &[Vector2<f64>],
        theta0_of_node: &[f64],
        width: [f64; 2],
        thickness: [f64; 2],
    ) -> Result<Self> {
        for &n in nodes {
            if n >= positions.len() || n >= theta0_of_node.len() {
                return Err(Error::invalid(
                    "element.nodes",
                    n,
                    format!(
                        "must be below the number of nodes {}",
                        positions.len().min(theta0_of_node.len())
                    ),
                ));
            }
        }
        Self::new(
            nodes.to_vec(),
            nodes.iter().map(|&n| positions[n]).collect(),
            nodes.iter().map(|&n| theta0_of_node[n]).collect(),
            width,
            thickness,
        )
    }

    /// Check the element's data; `field` prefixes the names in errors.
    pub fn validate(&self, field: &str) -> Result<()> {
        if !(1..=MAX_ORDER).contains(&self.order) {
            return Err(Error::invalid(
                format!("{field}.order"),
                self.order,
                format!("must be in 1..={MAX_ORDER}"),
            ));
        }
        let m = self.order + 1;
        for (name, len) in [
            ("nodes", self.nodes.len()),
            ("x_ref", self.x_ref.len()),
            ("theta0", self.theta0.len()),
        ] {
            if len != m {
                return Err(Error::invalid(
                    format!("{field}.{name}"),
                    format!("{len} entries"),
                    format!("must have order + 1 = {m} entries"),
                ));
            }
        }
        for i in 0..2 {
            crate::error::require_positive(&format!("{field}.width[{i}]"), self.width[i], "m")?;
            crate::error::require_positive(
                &format!("{field}.thickness[{i}]"),
                self.thickness[i],
                "m",
            )?;
        }
        let len = (self.x_ref[1] - self.x_ref[0]).norm();
        crate::error::require_positive(&format!("{field}.length"), len, "m")?;
        Ok(())
    }

    /// Largest thickness of the element [m].
    fn max_thickness(&self) -> f64 {
        self.thickness[0].max(self.thickness[1])
    }
}

/// The Gauss-Legendre rule of `points` points (1..=[`MAX_GAUSS_POINTS`]), computed once per process
/// for every size and shared: the rule is the same for every element and every assembly.
fn gauss_rule(points: usize) -> (&'static [f64], &'static [f64]) {
    static RULES: std::sync::OnceLock<Vec<(Vec<f64>, Vec<f64>)>> = std::sync::OnceLock::new();
    let rules = RULES.get_or_init(|| (1..=MAX_GAUSS_POINTS).map(gauss_legendre).collect());
    let (x, w) = &rules[points - 1];
    (x, w)
}

/// Bound on `max_xi sum_i max(-N_i(xi), 0)`: how far the interpolant can undershoot the smallest
/// nodal value, per unit nodal spread (order 2: 1/8 exactly; order 3: 0.3156 sampled, rounded up).
fn undershoot_bound(order: usize) -> f64 {
    match order {
        1 => 0.0,
        2 => 0.125,
        _ => 0.32,
    }
}

/// The rod adhesion line load of paper eq. (10-13) against a rigid flat substrate.
#[derive(Debug)]
pub struct AdhesionLineLoad {
    /// The adhesive elements.
    pub elements: Vec<LineLoadElement>,
    /// The half-space law (paper eq. 12).
    pub law: HamakerLaw,
    /// The substrate.
    pub substrate: FlatSubstrate,
    /// Moment treatment (paper: [`MomentTreatment::Neglected`]).
    pub moment: MomentTreatment,
    /// Quadrature along the elements.
    pub quadrature: LineLoadQuadrature,
    /// Elements whose lowest point is farther than this from the substrate are skipped \[m\].
    pub cutoff: f64,
    active: AtomicUsize,
    points: AtomicUsize,
    /// Where each element's (y, theta) tangent block goes in the model's tangent values.
    positions: BlockPositions,
}

impl Clone for AdhesionLineLoad {
    fn clone(&self) -> Self {
        AdhesionLineLoad {
            elements: self.elements.clone(),
            law: self.law,
            substrate: self.substrate,
            moment: self.moment,
            quadrature: self.quadrature,
            cutoff: self.cutoff,
            active: AtomicUsize::new(self.active.load(Ordering::Relaxed)),
            points: AtomicUsize::new(self.points.load(Ordering::Relaxed)),
            positions: BlockPositions::default(),
        }
    }
}

/// Local element vectors, on the stack (no heap allocation per element).
struct Local {
    r: [f64; MAX_DOFS],
    k: [[f64; MAX_DOFS]; MAX_DOFS],
    energy: f64,
}

impl AdhesionLineLoad {
    /// A line load with the default quadrature ([`DEFAULT_QUADRATURE`]) and cutoff
    /// ([`DEFAULT_CUTOFF_R0`] `r0`). Validates the elements and the law.
    pub fn new(
        elements: Vec<LineLoadElement>,
        law: HamakerLaw,
        substrate: FlatSubstrate,
        moment: MomentTreatment,
    ) -> Result<Self> {
        let s = AdhesionLineLoad {
            cutoff: DEFAULT_CUTOFF_R0 * law.r0,
            elements,
            law,
            substrate,
            moment,
            quadrature: LineLoadQuadrature::default(),
            active: AtomicUsize::new(0),
            points: AtomicUsize::new(0),
            positions: BlockPositions::default(),
        };
        s.validate()?;
        Ok(s)
    }

    /// The paper's setting: [`HamakerLaw::PAPER`], [`MomentTreatment::Neglected`], defaults.
    pub fn paper(elements: Vec<LineLoadElement>, substrate: FlatSubstrate) -> Result<Self> {
        Self::new(
            elements,
            HamakerLaw::PAPER,
            substrate,
            MomentTreatment::Neglected,
        )
    }

    /// Replace the quadrature (validated).
    pub fn with_quadrature(mut self, quadrature: LineLoadQuadrature) -> Result<Self> {
        self.quadrature = quadrature;
        self.validate()?;
        Ok(self)
    }

    /// Replace the cutoff \[m\] (validated; `f64::INFINITY` disables it).
    pub fn with_cutoff(mut self, cutoff: f64) -> Result<Self> {
        self.cutoff = cutoff;
        self.validate()?;
        Ok(self)
    }

    /// Check every field; errors name the field.
    pub fn validate(&self) -> Result<()> {
        crate::error::require_positive("adhesion.law.hamaker", self.law.hamaker, "J")?;
        crate::error::require_positive("adhesion.law.r0", self.law.r0, "m")?;
        if self.cutoff.is_nan() || self.cutoff <= 0.0 {
            return Err(Error::invalid(
                "adhesion.cutoff",
                self.cutoff,
                "must be positive [m] (infinity disables it)",
            ));
        }
        if !self.substrate.height.is_finite() {
            return Err(Error::invalid(
                "adhesion.substrate.height",
                self.substrate.height,
                "must be finite [m]",
            ));
        }
        let p = self.quadrature.points();
        if !(1..=MAX_GAUSS_POINTS).contains(&p) {
            return Err(Error::invalid(
                "adhesion.quadrature.points",
                p,
                format!("must be in 1..={MAX_GAUSS_POINTS}"),
            ));
        }
        if let LineLoadQuadrature::Adaptive {
            gap_ratio,
            max_subintervals,
            ..
        } = self.quadrature
        {
            crate::error::require_positive("adhesion.quadrature.gap_ratio", gap_ratio, "-")?;
            if max_subintervals == 0 {
                return Err(Error::invalid(
                    "adhesion.quadrature.max_subintervals",
                    max_subintervals,
                    "must be >= 1",
                ));
            }
        }
        for (i, e) in self.elements.iter().enumerate() {
            e.validate(&format!("adhesion.elements[{i}]"))?;
        }
        Ok(())
    }

    /// Number of law evaluations (quadrature points) in the last `assemble`.
    pub fn last_point_count(&self) -> usize {
        self.points.load(Ordering::Relaxed)
    }

    /// Lower bound of the distance of element `e`'s material from the substrate at displacement
    /// `u`: lowest nodal centreline height minus the interpolation undershoot bound minus half the
    /// largest thickness \[m\]. The cutoff test uses it.
    pub fn element_gap_bound(&self, e: usize, u: &[f64]) -> f64 {
        let el = &self.elements[e];
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for (a, &n) in el.nodes.iter().enumerate() {
            let y = el.x_ref[a].y + u[dof(n, 1)];
            lo = lo.min(y);
            hi = hi.max(y);
        }
        lo - undershoot_bound(el.order) * (hi - lo)
            - self.substrate.height
            - 0.5 * el.max_thickness()
    }

    /// Number of sub-intervals of element `e` at `u` for the quadrature in use.
    fn subintervals(&self, el: &LineLoadElement, u: &[f64]) -> usize {
        match self.quadrature {
            LineLoadQuadrature::Gauss { .. } => 1,
            LineLoadQuadrature::Adaptive {
                gap_ratio,
                max_subintervals,
                ..
            } => {
                let xi_nodes = crate::rod::shape::node_coordinates(el.order);
                let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
                for (a, &n) in el.nodes.iter().enumerate() {
                    let t = 0.5 * (1.0 + xi_nodes[a]);
                    let h = (1.0 - t) * el.thickness[0] + t * el.thickness[1];
                    let r = el.x_ref[a].y + u[dof(n, 1)] - self.substrate.height;
                    let g = lowest_height(r, (el.theta0[a] + u[dof(n, 2)]).cos(), h);
                    lo = lo.min(g);
                    hi = hi.max(g);
                }
                let g_min = lo.max(0.5 * self.law.r0);
                let spread = (1.0 + 2.0 * undershoot_bound(el.order)) * (hi - lo);
                let m = (spread / (gap_ratio * g_min)).ceil();
                if m.is_finite() {
                    (m as usize).clamp(1, max_subintervals)
                } else {
                    max_subintervals
                }
            }
        }
    }

    /// The element kernel: residual, tangent (if `want_k`) and energy of element `e` at `u`, on the
    /// stack. Returns the number of quadrature points evaluated.
    fn element(
        &self,
        e: usize,
        rule: (&[f64], &[f64]),
        u: &[f64],
        time: f64,
        want_k: bool,
        out: &mut Local,
    ) -> Result<usize> {
        let el = &self.elements[e];
        let m = el.order + 1;
        let nsub = self.subintervals(el, u);
        let consistent = self.moment == MomentTreatment::Consistent;
        let (mut y, mut th) = ([0.0; MAX_NODES], [0.0; MAX_NODES]);
        for (a, &n) in el.nodes.iter().enumerate() {
            y[a] = el.x_ref[a].y + u[dof(n, 1)] - self.substrate.height;
            th[a] = el.theta0[a] + u[dof(n, 2)];
        }
        let (mut nf, mut dn) = ([0.0; MAX_NODES], [0.0; MAX_NODES]);
        let mut count = 0;
        for j in 0..nsub {
            for (&xg, &wg) in rule.0.iter().zip(rule.1) {
                let xi = -1.0 + (2.0 * j as f64 + 1.0 + xg) / nsub as f64;
                let wq = wg / nsub as f64;
                lagrange(el.order, xi, &mut nf, &mut dn);
                let (mut r_m, mut theta, mut dx) = (0.0, 0.0, Vector2::zeros());
                for a in 0..m {
                    r_m += nf[a] * y[a];
                    theta += nf[a] * th[a];
                    dx += dn[a] * el.x_ref[a];
                }
                let t = 0.5 * (1.0 + xi);
                let w = (1.0 - t) * el.width[0] + t * el.width[1];
                let h = (1.0 - t) * el.thickness[0] + t * el.thickness[1];
                let ds = dx.norm() * wq;
                let (s, c) = theta.sin_cos();
                let Some(q) = section_integrals(&self.law, r_m, c, h) else {
                    return Err(Error::NonFinite {
                        what: format!(
                            "adhesion line load: element {e} penetrates the substrate at xi = \
                             {xi:.4} (lowest height {:.4e} m <= 0); step and iteration unknown here (0)",
                            lowest_height(r_m, c, h)
                        ),
                        step: 0,
                        time,
                        iteration: 0,
                    });
                };
                count += 1;
                let e_val = w * q.g_w;
                let e_r = -w * q.g_t;
                let e_th = -s * w * q.h_w;
                out.energy += e_val * ds;
                for (a, &na) in nf.iter().enumerate().take(m) {
                    out.r[3 * a + 1] += na * e_r * ds;
                    if consistent {
                        out.r[3 * a + 2] += na * e_th * ds;
                    }
                }
                if want_k {
                    let e_rr = w * q.g_b;
                    let e_rth = s * w * q.h_t;
                    let e_thth = -c * w * q.h_w + s * s * w * q.k_w;
                    for a in 0..m {
                        for b in 0..m {
                            let nn = nf[a] * nf[b] * ds;
                            out.k[3 * a + 1][3 * b + 1] += nn * e_rr;
                            out.k[3 * a + 1][3 * b + 2] += nn * e_rth;
                            if consistent {
                                out.k[3 * a + 2][3 * b + 1] += nn * e_rth;
                                out.k[3 * a + 2][3 * b + 2] += nn * e_thth;
                            }
                        }
                    }
                }
            }
        }
        if !out.energy.is_finite() || out.r.iter().any(|v| !v.is_finite()) {
            return Err(Error::NonFinite {
                what: format!("adhesion line load: element {e} residual (gap too small)"),
                step: 0,
                time,
                iteration: 0,
            });
        }
        Ok(count)
    }

    /// Loop over the elements within the cutoff, calling `sink` with each element's local data.
    fn for_active(
        &self,
        u: &[f64],
        time: f64,
        want_k: bool,
        sink: impl FnMut(usize, &LineLoadElement, &Local),
    ) -> Result<(usize, usize)> {
        self.for_active_where(u, time, want_k, |_| true, sink)
    }

    /// [`Self::for_active`] over the elements that `keep` accepts.
    fn for_active_where(
        &self,
        u: &[f64],
        time: f64,
        want_k: bool,
        keep: impl Fn(&LineLoadElement) -> bool,
        mut sink: impl FnMut(usize, &LineLoadElement, &Local),
    ) -> Result<(usize, usize)> {
        let (x, w) = gauss_rule(self.quadrature.points());
        let (mut active, mut points) = (0, 0);
        for e in 0..self.elements.len() {
            if !keep(&self.elements[e]) || self.element_gap_bound(e, u) > self.cutoff {
                continue;
            }
            let mut loc = Local {
                r: [0.0; MAX_DOFS],
                k: [[0.0; MAX_DOFS]; MAX_DOFS],
                energy: 0.0,
            };
            points += self.element(e, (x, w), u, time, want_k, &mut loc)?;
            active += 1;
            sink(e, &self.elements[e], &loc);
        }
        Ok((active, points))
    }

    /// Total force on the rod along `+n_s` (sum of `-R_y` over all nodes) at `u` \[N\]; negative =
    /// attraction. Convenience for tests and reports; applies the cutoff.
    pub fn total_normal_force(&self, u: &[f64]) -> Result<f64> {
        let mut f = 0.0;
        self.for_active(u, 0.0, false, |_, el, loc| {
            for a in 0..el.nodes.len() {
                f -= loc.r[3 * a + 1];
            }
        })?;
        Ok(f)
    }

    /// Lowest height of the pad's material above the substrate at the quadrature points (the same
    /// sub-intervals and Gauss points as `assemble`) of the elements within the cutoff, at `u` \[m\];
    /// `+infinity` if no element is within the cutoff, negative if a section penetrates.
    pub fn lowest_gap(&self, u: &[f64]) -> f64 {
        let (xg, _) = gauss_rule(self.quadrature.points());
        let (mut nf, mut dn) = ([0.0; MAX_NODES], [0.0; MAX_NODES]);
        let mut lowest = f64::INFINITY;
        for (e, el) in self.elements.iter().enumerate() {
            if self.element_gap_bound(e, u) > self.cutoff.min(lowest) {
                continue;
            }
            let nsub = self.subintervals(el, u);
            for j in 0..nsub {
                for &x in xg {
                    let xi = -1.0 + (2.0 * j as f64 + 1.0 + x) / nsub as f64;
                    lagrange(el.order, xi, &mut nf, &mut dn);
                    let (mut r_m, mut theta) = (0.0, 0.0);
                    for (a, &n) in el.nodes.iter().enumerate() {
                        r_m += nf[a] * (el.x_ref[a].y + u[dof(n, 1)] - self.substrate.height);
                        theta += nf[a] * (el.theta0[a] + u[dof(n, 2)]);
                    }
                    let t = 0.5 * (1.0 + xi);
                    let h = (1.0 - t) * el.thickness[0] + t * el.thickness[1];
                    lowest = lowest.min(lowest_height(r_m, theta.cos(), h));
                }
            }
        }
        lowest
    }

    /// The dofs an element's load acts on: `(y, theta)` of each node, node by node.
    fn block_dofs(el: &LineLoadElement) -> Vec<usize> {
        el.nodes
            .iter()
            .flat_map(|&n| [dof(n, 1), dof(n, 2)])
            .collect()
    }

    /// The law's zero-traction gap `g0 = 15^(-1/6) r0` \[m\] (module docs of `crate::potential`).
    pub fn zero_traction_gap(&self) -> f64 {
        15f64.powf(-1.0 / 6.0) * self.law.r0
    }

    /// Adhesion energy at `u` \[J\] (same cutoff as the forces); `Err` if a section penetrates.
    pub fn energy_at(&self, u: &[f64]) -> Result<f64> {
        let mut w = 0.0;
        self.for_active(u, 0.0, false, |_, _, loc| w += loc.energy)?;
        Ok(w)
    }
}

impl Effect for AdhesionLineLoad {
    fn name(&self) -> &str {
        "adhesion_line_load"
    }

    fn connectivity(&self, groups: &mut Vec<Vec<usize>>) {
        groups.extend(self.elements.iter().map(Self::block_dofs));
    }

    fn assemble(&self, s: &State, r: &mut [f64], k: Option<&mut MatrixSink>) -> Result<()> {
        let want_k = k.is_some();
        let mut k = k;
        let positions = k.as_deref().and_then(|sink| {
            self.positions
                .get(sink, || self.elements.iter().map(Self::block_dofs))
        });
        let (active, points) = self.for_active(s.u, s.time, want_k, |e, el, loc| {
            for (a, &na) in el.nodes.iter().enumerate() {
                for c in 1..3 {
                    r[dof(na, c)] += loc.r[3 * a + c];
                }
            }
            if let Some(k) = k.as_deref_mut() {
                // The (y, theta) block of the element, scattered at its cached positions.
                let m = el.nodes.len();
                let nb = 2 * m;
                let mut dofs = [0usize; 2 * MAX_NODES];
                let mut ke = [0.0; 4 * MAX_NODES * MAX_NODES];
                for (a, &na) in el.nodes.iter().enumerate() {
                    for ca in 1..3 {
                        dofs[2 * a + ca - 1] = dof(na, ca);
                    }
                }
                for a in 0..m {
                    for ca in 1..3 {
                        for b in 0..m {
                            for cb in 1..3 {
                                ke[(2 * a + ca - 1) * nb + 2 * b + cb - 1] =
                                    loc.k[3 * a + ca][3 * b + cb];
                            }
                        }
                    }
                }
                match positions.and_then(|p| p.positions(e, &dofs[..nb])) {
                    Some(p) => k.add_block_at(p, &ke[..nb * nb]),
                    None => k.add_block(&dofs[..nb], &ke[..nb * nb]),
                }
            }
        })?;
        self.active.store(active, Ordering::Relaxed);
        self.points.store(points, Ordering::Relaxed);
        Ok(())
    }

    /// The elements with a wanted row, within the cutoff, as `assemble` adds them (the statistics
    /// of `status` stay those of the last `assemble`).
    fn assemble_rows(&self, s: &State, rows: &[bool], r: &mut [f64]) -> Result<()> {
        let wanted =
            |el: &LineLoadElement| el.nodes.iter().any(|&n| rows[dof(n, 1)] || rows[dof(n, 2)]);
        self.for_active_where(s.u, s.time, false, wanted, |_, el, loc| {
            for (a, &na) in el.nodes.iter().enumerate() {
                for c in 1..3 {
                    r[dof(na, c)] += loc.r[3 * a + c];
                }
            }
        })?;
        Ok(())
    }

    /// The adhesion energy `sum_e int w [W(r1) - W(r2)] / cos theta dS` \[J\] over the elements within
    /// the cutoff. A penetrating section (where `assemble` returns `Err`) gives `+infinity`: the
    /// repulsion diverges there.
    fn energy(&self, s: &State) -> Option<(EnergyKind, f64)> {
        let w = self.energy_at(s.u).unwrap_or(f64::INFINITY);
        Some((EnergyKind::Adhesion, w))
    }

    fn status(&self) -> Option<String> {
        Some(format!(
            "{} of {} adhesive elements within the cutoff, {} law evaluations",
            self.active.load(Ordering::Relaxed),
            self.elements.len(),
            self.points.load(Ordering::Relaxed)
        ))
    }

    fn active_count(&self) -> Option<usize> {
        Some(self.active.load(Ordering::Relaxed))
    }

    /// [`AdhesionLineLoad::lowest_gap`] over [`AdhesionLineLoad::zero_traction_gap`].
    fn wall_clearance(&self, u: &[f64]) -> Option<f64> {
        Some(self.lowest_gap(u) / self.zero_traction_gap())
    }
}
