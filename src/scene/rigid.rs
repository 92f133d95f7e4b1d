//! Can the structure stand? Rigid-body modes of each connected part, checked before a static solve.
//!
//! The mesh's elements split the nodes into connected parts (segments joined at shared nodes). A
//! planar part has three rigid-body modes, translations along x and y and a rotation; a static
//! solve (a static analysis, or the static equilibrium a modal or dynamic analysis starts from)
//! needs every part held against all three, or its tangent is singular and Newton fails with no
//! cause named. What holds a part: its supports and prescribed motions (each removes the modes that
//! move its dof), and an adhesive segment's attraction to the substrate, which acts on `u_y` of its
//! nodes (a distributed spring in y: it holds y and rotation, not x).
//!
//! With the rigid-body displacements of a part about its centroid `c`, normalised by its size `L`
//! (`x`: (1, 0, 0), `y`: (0, 1, 0), rotation: (-(Y - Y_c)/L, (X - X_c)/L, 1/L) at a node (X, Y)),
//! each held dof is a row of a `k x 3` matrix; its rows are normalised and the null space of
//! `A^T A` (eigenvalues below `1e-10` of the largest, or all if nothing holds the part) is the
//! set of free modes, reported as a translation direction or a centre of rotation.
//!
//! Dynamic analyses without a static equilibrium are not checked: the mass regularises the step
//! and a free body under a load is a legitimate motion.

use super::build::Prepared;
use super::{Analysis, Scene};
use crate::{Error, Result};
use nalgebra::{Matrix3, SymmetricEigen, Vector3};

/// Relative size below which an eigenvalue of `A^T A` counts as zero.
const RANK_TOL: f64 = 1e-10;

impl Scene {
    /// Refuse a static solve of a part that can move as a rigid body (module docs).
    pub(super) fn check_rigid_modes(&self, prep: &Prepared) -> Result<()> {
        let static_solve = match &self.analysis {
            Analysis::Static(_) => true,
            Analysis::Modal(m) => m.equilibrium.is_some(),
            Analysis::Dynamic(d) => d.equilibrium.is_some(),
        };
        if !static_solve {
            return Ok(());
        }
        let mesh = &prep.mesh;
        let n = mesh.nodes.len();
        let mut parent: Vec<usize> = (0..n).collect();
        fn find(parent: &mut [usize], mut i: usize) -> usize {
            while parent[i] != i {
                parent[i] = parent[parent[i]];
                i = parent[i];
            }
            i
        }
        for e in &mesh.elements {
            let nodes = e.nodes();
            let a = find(&mut parent, nodes[0]);
            for &b in &nodes[1..] {
                let b = find(&mut parent, b);
                if a != b {
                    parent[b] = a;
                }
            }
        }
        let root: Vec<usize> = (0..n).map(|i| find(&mut parent, i)).collect();
        // Parts in the order of their first segment.
        let mut parts: Vec<usize> = Vec::new();
        for ids in &mesh.segment_nodes {
            let r = root[ids[0]];
            if !parts.contains(&r) {
                parts.push(r);
            }
        }
        // Held dofs: constraints, and u_y of adhesive segments' nodes.
        let mut held: Vec<usize> = prep.constraints.iter().map(|c| c.dof).collect();
        if let Some(a) = &self.effects.adhesion {
            for (s, ids) in self.segments.iter().zip(&mesh.segment_nodes) {
                let adhesive = a
                    .segments
                    .as_ref()
                    .is_none_or(|names| names.contains(&s.name));
                if adhesive {
                    held.extend(ids.iter().map(|&i| 3 * i + 1));
                }
            }
        }
        for &part in &parts {
            let members: Vec<usize> = (0..n).filter(|&i| root[i] == part).collect();
            let count = members.len() as f64;
            let centroid = members
                .iter()
                .fold(nalgebra::Vector2::zeros(), |s, &i| s + mesh.nodes[i])
                / count;
            let size = members
                .iter()
                .map(|&i| (mesh.nodes[i] - centroid).norm())
                .fold(0.0, f64::max)
                .max(f64::MIN_POSITIVE);
            let mut ata = Matrix3::<f64>::zeros();
            let mut rows = 0;
            for &d in held.iter().filter(|&&d| root[d / 3] == part) {
                let r = (mesh.nodes[d / 3] - centroid) / size;
                let row = match d % 3 {
                    0 => Vector3::new(1.0, 0.0, -r.y),
                    1 => Vector3::new(0.0, 1.0, r.x),
                    _ => Vector3::new(0.0, 0.0, 1.0),
                };
                let row = row / row.norm();
                ata += row * row.transpose();
                rows += 1;
            }
            let eig = SymmetricEigen::new(ata);
            let largest = eig.eigenvalues.max();
            let free: Vec<Vector3<f64>> = (0..3)
                .filter(|&k| rows == 0 || eig.eigenvalues[k] <= RANK_TOL * largest)
                .map(|k| eig.eigenvectors.column(k).into_owned())
                .collect();
            if free.is_empty() {
                continue;
            }
            let names: Vec<String> = self
                .segments
                .iter()
                .zip(&mesh.segment_nodes)
                .filter(|(_, ids)| root[ids[0]] == part)
                .map(|(s, _)| format!("`{}`", s.name))
                .collect();
            let what = if free.len() == 3 {
                "translate and rotate freely: nothing holds it".to_string()
            } else {
                free.iter()
                    .map(|v| describe(v, centroid, size))
                    .collect::<Vec<_>>()
                    .join(" and ")
            };
            let kind = if parts.len() > 1 {
                format!(
                    "the structure falls into {} unconnected parts; the part of segment(s) {}",
                    parts.len(),
                    names.join(", ")
                )
            } else {
                format!("the structure (segment(s) {})", names.join(", "))
            };
            return Err(Error::invalid(
                "supports",
                format!("{rows} held dof(s) on that part"),
                format!(
                    "{kind} can {what}: a static solve needs supports or prescribed motions that \
                     hold every part against both translations and the rotation"
                ),
            ));
        }
        Ok(())
    }
}

/// A free rigid-body mode in words: a translation direction or a centre of rotation [m].
fn describe(v: &Vector3<f64>, centroid: nalgebra::Vector2<f64>, size: f64) -> String {
    let (a, b, w) = (v.x, v.y, v.z);
    if w.abs() <= 1e-6 * a.hypot(b) {
        // the direction with its larger component positive, and no "-0.000"
        let t = a.hypot(b)
            * if a.abs() >= b.abs() {
                a.signum()
            } else {
                b.signum()
            };
        let clean = |x: f64| if x.abs() < 5e-4 { 0.0 } else { x };
        format!("translate along ({:.3}, {:.3})", clean(a / t), clean(b / t))
    } else {
        // displacement (a - w (Y - Yc)/L, b + w (X - Xc)/L) vanishes at the centre
        let x = centroid.x - b * size / w;
        let y = centroid.y + a * size / w;
        format!("rotate about ({x:.4e}, {y:.4e}) m")
    }
}
