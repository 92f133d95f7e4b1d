//! The three-dimensional fractal seta: the tree of [`super::geometry`] branching in 3-D, so that
//! its tips stand on a two-dimensional patch of the substrate (paper Sec. 4: "a three-dimensional
//! multiscale procedure"), meshed with the geometrically exact 3-D rod of [`crate::rod3d`].
//!
//! # Construction
//! Coordinates as in the planar tree: the substrate is the plane `y = 0` with outward normal
//! `n = +e_y`, the stalk top is at `(0, H, 0)` and the stalk descends towards `+x` at the
//! inclination `phi` to the substrate; `z` is the lateral direction. Every input of the planar
//! tree keeps its meaning (lengths `L_k = L_0 lambda^k`, diameters `d_k = d_0 delta^k`,
//! branching factors, fan half-angles `alpha_k`, group size, mesh), and one input is added: the
//! **plane of each level's fan** ([`Fan`]). For a parent branch of unit direction `d`:
//!
//! - [`Fan::InPlane`]: the children turn about `p = d x n / |d x n|` (the normal of the vertical
//!   plane through `d`) by the offsets `alpha_k (2 i / (b - 1) - 1)`, so they stay in that plane
//!   and only their descent changes: the planar tree's rule, which this reproduces exactly when
//!   every level fans in plane ([`Seta3Geometry::planar`], checked in `tests/seta3d.rs`);
//! - [`Fan::Lateral`]: the children turn by the same offsets about `m = p x d` (in the vertical
//!   plane, normal to `d`), so they spread sideways (along `p`) and descend at `cos(offset)` times
//!   the parent's rate.
//!
//! The **equal level heights** rule of the planar tree holds unchanged: a level-k branch of
//! direction `d` has length `l = L_k sin(phi) / (-d . n)`, so every branch point of a level lies at
//! one height and the tips exactly on `y = 0`; [`SetaGeometry::build`]'s bound (every length within
//! `[0.5, 2]` of nominal) is checked for every branch.
//!
//! **Sections.** Circular, of the level's diameter (uniform along a branch); the section frame of
//! a branch is `a1 = d`, `a2 = e_z x d / |e_z x d|`, `a3 = a1 x a2` (for an in-plane tree, the frame
//! of [`crate::rod3d::Rod3Model::from_planar_mesh`]). A joint node carries the frame of the branch
//! that ends there; the children's elements see it through a constant offset
//! ([`crate::rod3d::Rod3Model::new`]), which makes the joint rigid.
//!
//! # Provenance of the 3-D reference ([`Seta3Geometry::reference`])
//!
//! | quantity | value | provenance |
//! |---|---|---|
//! | every input of the planar tree | as [`SetaGeometry::reference`] | its provenance table |
//! | fan planes | in plane, lateral, in plane, lateral | chosen: the simplest binary fractal that spreads 16 tips over a 2-D patch (4 rows of 4); alternating planes are the usual idealisation of a hierarchically branching seta (no measurement of the branching planes exists in the sources of `docs/physics.md` Sec. 6) |
//! | stalk diameter d_0 | calibrated to omega_1 = 2.29e5 rad/s | paper Sec. 5; the modal conditions of the planar tree (stalk top clamped, tips free), [`calibrate_stalk_diameter3`] |
//! | stalk inclination (in the 3-D figure) | identified: u_jump(0.1 m/s) = 28.5 um | paper Fig. 4 (attached at 27 um, off at 30 um); `reproduce::seta3d::identify_inclination`, searched in 30-45 deg (literature 30-60 deg); the reference keeps the planar tree's chosen 60 deg |
//!
//! Units: SI (m, rad).

use super::geometry::{SetaGeometry, TipSupport};
use crate::rod::{SectionProfile, SectionShape};
use crate::rod3d::element::{SectionSource, NODE_DOFS};
use crate::rod3d::{Rod3Element, Rod3Model, Rod3State};
use crate::{Error, Result};
use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};

/// The plane in which a level's children fan out about their parent (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Fan {
    /// In the vertical plane through the parent (the planar tree's fan).
    InPlane,
    /// Sideways, normal to that plane.
    Lateral,
}

/// Inputs of the 3-D seta: the planar tree's inputs and the fan plane of each level.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Seta3Geometry {
    /// Lengths, diameters, branching, fan half-angles, group size, mesh and material.
    pub tree: SetaGeometry,
    /// The fan plane of each level (one per level).
    pub fans: Vec<Fan>,
}

/// One branch of the 3-D tree.
#[derive(Debug, Clone, PartialEq)]
pub struct Branch3 {
    /// Level (0 = stalk).
    pub level: usize,
    /// Parent branch (None for the stalk).
    pub parent: Option<usize>,
    /// Start point \[m\].
    pub start: Vector3<f64>,
    /// End point \[m\] (on `y = 0` for a terminal branch).
    pub end: Vector3<f64>,
    /// Length \[m\].
    pub length: f64,
    /// Diameter \[m\].
    pub diameter: f64,
    /// Unit direction.
    pub direction: Vector3<f64>,
}

/// A built 3-D seta.
#[derive(Debug, Clone)]
pub struct Seta3 {
    /// The rod model (no supports, no loads).
    pub model: Rod3Model,
    /// The stalk-top node (pulled in a pull-off) at `(0, H, 0)`.
    pub top_node: usize,
    /// The tip nodes on `y = 0`, in branch order.
    pub tip_nodes: Vec<usize>,
    /// Every branch, stalk first, level by level.
    pub branches: Vec<Branch3>,
    /// The nodes of each branch along it, start to end (for drawing).
    pub branch_nodes: Vec<Vec<usize>>,
    /// Height H of the stalk top \[m\].
    pub height: f64,
    /// Spatulae per tip N.
    pub group_size: f64,
}

impl Seta3Geometry {
    /// The 3-D reference tree (module docs): the planar reference inputs with the fans alternating
    /// in plane and lateral, the nominal stalk diameter (before calibration).
    pub fn reference() -> Self {
        let tree = SetaGeometry::reference();
        let fans = (0..tree.levels())
            .map(|k| {
                if k % 2 == 0 {
                    Fan::InPlane
                } else {
                    Fan::Lateral
                }
            })
            .collect();
        Seta3Geometry { tree, fans }
    }

    /// The planar tree `tree` built in 3-D (every fan in plane): the same geometry as
    /// [`SetaGeometry::build`].
    pub fn planar(tree: SetaGeometry) -> Self {
        let fans = vec![Fan::InPlane; tree.levels()];
        Seta3Geometry { tree, fans }
    }

    /// Check every input; errors name the field, its value and the rule.
    pub fn validate(&self) -> Result<()> {
        self.tree.validate()?;
        if self.fans.len() != self.tree.levels() {
            return Err(Error::invalid(
                "seta3.fans",
                format!("{} values", self.fans.len()),
                format!(
                    "needs one fan plane per level ({} levels)",
                    self.tree.levels()
                ),
            ));
        }
        Ok(())
    }

    /// Lay out the branches and mesh them.
    pub fn build(&self) -> Result<Seta3> {
        self.validate()?;
        let g = &self.tree;
        let n = g.levels();
        let normal = Vector3::y();
        let sin_phi = g.inclination.sin();
        let height: f64 = (0..=n).map(|k| g.nominal_length(k) * sin_phi).sum();
        let top = Vector3::new(0.0, height, 0.0);
        let mut branches: Vec<Branch3> = Vec::new();
        let mut level_start = 0;
        for k in 0..=n {
            let dirs: Vec<(Option<usize>, Vector3<f64>)> = if k == 0 {
                vec![(
                    None,
                    Vector3::new(g.inclination.cos(), -g.inclination.sin(), 0.0),
                )]
            } else {
                let (b, alpha, fan) = (g.branching[k - 1], g.half_angles[k - 1], self.fans[k - 1]);
                let parents = level_start..branches.len();
                level_start = branches.len();
                parents
                    .flat_map(|p| {
                        let d = branches[p].direction;
                        let pn = d.cross(&normal);
                        let p_axis = if pn.norm() > 1e-12 {
                            pn.normalize()
                        } else {
                            Vector3::z()
                        };
                        let axis = match fan {
                            Fan::InPlane => p_axis,
                            Fan::Lateral => p_axis.cross(&d).normalize(),
                        };
                        (0..b).map(move |i| {
                            let off = if b == 1 {
                                0.0
                            } else {
                                alpha * (2.0 * i as f64 / (b - 1) as f64 - 1.0)
                            };
                            let r = Rotation3::from_axis_angle(
                                &nalgebra::Unit::new_unchecked(axis),
                                off,
                            );
                            (Some(p), (r * d).normalize())
                        })
                    })
                    .collect()
            };
            for (parent, d) in dirs {
                let idx = branches.len();
                let sigma = -d.dot(&normal);
                let factor = sin_phi / sigma;
                if !(sigma > 0.0 && (0.5..=2.0).contains(&factor)) {
                    return Err(Error::invalid(
                        "seta3.tree.half_angles",
                        format!("{:?}", g.half_angles),
                        format!(
                            "branch {idx} (level {k}) would need {factor:.3} x its nominal \
                             length to keep its level's height, outside [0.5, 2]: reduce the \
                             half-angles or raise the inclination"
                        ),
                    ));
                }
                let start = match parent {
                    None => top,
                    Some(p) => branches[p].end,
                };
                let length = g.nominal_length(k) * factor;
                let mut end = start + length * d;
                if k == n {
                    end.y = 0.0; // exactly on the substrate (removes round-off)
                }
                branches.push(Branch3 {
                    level: k,
                    parent,
                    start,
                    end,
                    length,
                    diameter: g.diameter(k),
                    direction: d,
                });
            }
        }
        let terminal: Vec<usize> = (level_start..branches.len()).collect();
        let (model, branch_nodes) = mesh_tree(g, &branches)?;
        let top_node = branch_nodes[0][0];
        let tip_nodes = terminal
            .iter()
            .map(|&t| *branch_nodes[t].last().expect("branch has nodes"))
            .collect();
        Ok(Seta3 {
            model,
            top_node,
            tip_nodes,
            branches,
            branch_nodes,
            height,
            group_size: g.group_size,
        })
    }
}

/// The section frame of a branch of direction `d` (module docs).
fn branch_frame(d: &Vector3<f64>) -> UnitQuaternion<f64> {
    let a1 = d.normalize();
    let a2 = Vector3::z().cross(&a1).normalize();
    let a3 = a1.cross(&a2);
    let m = Matrix3::from_columns(&[a1, a2, a3]);
    UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(m))
}

/// Mesh every branch with `branch_elements` (`stalk_elements` for the stalk) elements of the
/// tree's order, sharing the joint nodes; returns the model and each branch's nodes in order.
fn mesh_tree(g: &SetaGeometry, branches: &[Branch3]) -> Result<(Rod3Model, Vec<Vec<usize>>)> {
    let p = g.order;
    let mut x: Vec<Vector3<f64>> = Vec::new();
    let mut q: Vec<UnitQuaternion<f64>> = Vec::new();
    let mut elements = Vec::new();
    let mut branch_nodes: Vec<Vec<usize>> = Vec::with_capacity(branches.len());
    for b in branches {
        let frame = branch_frame(&b.direction);
        let ne = if b.level == 0 {
            g.stalk_elements
        } else {
            g.branch_elements
        };
        let first = match b.parent {
            None => {
                x.push(b.start);
                q.push(frame);
                x.len() - 1
            }
            Some(par) => *branch_nodes[par].last().expect("parent has nodes"),
        };
        let mut along = vec![first];
        for j in 1..=ne * p {
            let t = j as f64 / (ne * p) as f64;
            x.push(if j == ne * p {
                b.end
            } else {
                b.start + t * (b.end - b.start)
            });
            q.push(frame);
            along.push(x.len() - 1);
        }
        let profile = SectionProfile::uniform(SectionShape::Circle {
            diameter: b.diameter,
        });
        for e in 0..ne {
            let local = &along[e * p..=(e + 1) * p];
            // element node order: end, end, interior
            let mut nodes = vec![local[0], local[p]];
            nodes.extend_from_slice(&local[1..p]);
            let xr = nodes.iter().map(|&i| x[i]).collect();
            elements.push(Rod3Element::new(
                nodes.clone(),
                xr,
                vec![frame; nodes.len()],
                SectionSource::Profile {
                    profile,
                    material: g.material,
                    t_range: [e as f64 / ne as f64, (e + 1) as f64 / ne as f64],
                },
            )?);
        }
        branch_nodes.push(along);
    }
    let model = Rod3Model::new(Rod3State { x, q }, elements)?;
    Ok((model, branch_nodes))
}

impl Seta3 {
    /// Spatulae the seta stands for.
    pub fn spatula_count(&self) -> f64 {
        self.group_size * self.tip_nodes.len() as f64
    }

    /// The tips' global dofs normal to the substrate (`u_y`).
    pub fn tip_normal_dofs(&self) -> Vec<usize> {
        self.tip_nodes.iter().map(|&n| NODE_DOFS * n + 1).collect()
    }

    /// The model with the stalk top clamped (all six dofs) and the tips held as `support` says
    /// (normal: `u_y`; pinned: all three translations).
    pub fn supported(&self, support: TipSupport) -> Rod3Model {
        let mut m = self.model.clone();
        m.clamp(self.top_node);
        for &t in &self.tip_nodes {
            let comps: &[usize] = match support {
                TipSupport::Free => &[],
                TipSupport::Normal => &[1],
                TipSupport::Pinned => &[0, 1, 2],
            };
            for &c in comps {
                m.fixed[NODE_DOFS * t + c] = true;
            }
        }
        m
    }

    /// The lowest angular frequencies [rad/s] (`count` of them) of the undeformed seta, stalk top
    /// clamped, tips held as `support` says.
    pub fn frequencies(&self, support: TipSupport, count: usize) -> Result<Vec<f64>> {
        let m = self.supported(support);
        Ok(crate::rod3d::dynamics::modes(&m, &m.reference, 0.0, count)?.omega)
    }
}

/// Result of [`calibrate_stalk_diameter3`].
pub type Calibration3 = super::geometry::Calibration<Seta3Geometry>;

/// The stalk diameter for which the 3-D seta's first angular frequency (stalk top clamped, tips
/// held as `support` says) equals `target` within `rel_tol`: the secant iteration of
/// [`super::geometry::calibrate_stalk_diameter`] on the 3-D model.
pub fn calibrate_stalk_diameter3(
    geometry: &Seta3Geometry,
    target: f64,
    support: TipSupport,
    rel_tol: f64,
) -> Result<Calibration3> {
    super::geometry::calibrate_diameter(
        geometry,
        |g| &mut g.tree.stalk_diameter,
        |g| Ok(g.build()?.frequencies(support, 1)?[0]),
        target,
        rel_tol,
    )
}
