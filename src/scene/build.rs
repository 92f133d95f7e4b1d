//! From a validated scene to a [`Model`]: mesh the segments, snap probes and points to nodes,
//! collect constraints, and add exactly the effects the scene asks for.

use super::{
    AdhesionSpec, Analysis, Component, FrictionSpec, Scene, SupportKind, DEFAULT_SNAP_TOLERANCE,
};
use crate::adhesion::{AdhesionLineLoad, FlatSubstrate, LineLoadElement, MomentTreatment};
use crate::geometry::{mesh_segments, RodMesh, Segment};
use crate::model::{
    dof, Constraint, DeadLoad, Effect, EnergyKind, MatrixSink, Model, Motion, State,
};
use crate::potential::HamakerLaw;
use crate::solve::modal_analysis;
use crate::{Error, Result};
use nalgebra::Vector2;
use std::collections::BTreeMap;

/// Where a probe, support, motion or load sits: the node it snapped to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Locator {
    /// The node id.
    pub node: usize,
    /// Distance from the requested point to the node \[m\].
    pub distance: f64,
}

/// A constrained dof whose reaction is recorded: a support's fixed component or a prescribed
/// motion. The reaction is the force (moment) the support or actuator applies to the structure.
#[derive(Debug, Clone, PartialEq)]
pub struct ReactionColumn {
    /// The support's or motion's name.
    pub name: String,
    /// Which component.
    pub component: Component,
    /// The global dof.
    pub dof: usize,
}

impl ReactionColumn {
    /// CSV column name: `<name>.R_x`, `<name>.R_y` \[N\] or `<name>.M` [N m].
    pub fn column(&self) -> String {
        match self.component {
            Component::X => format!("{}.R_x", self.name),
            Component::Y => format!("{}.R_y", self.name),
            Component::Rotation => format!("{}.M", self.name),
        }
    }
}

/// A scene built into a model, with what is needed to run and report it.
#[derive(Debug)]
pub struct BuiltScene {
    /// The scene with defaults filled in ([`Scene::resolved`]).
    pub scene: Scene,
    /// The mesh (nodes, elements, node ids per segment).
    pub mesh: RodMesh,
    /// The model: elastic rod, dead loads, and the optional effects asked for.
    pub model: Model,
    /// Probe name -> node.
    pub probes: BTreeMap<String, usize>,
    /// Probe names in scene order (the CSV column order).
    pub probe_names: Vec<String>,
    /// Reaction columns, supports first, then prescribed motions, in scene order.
    pub reactions: Vec<ReactionColumn>,
    /// Rayleigh coefficients `(c_m [1/s], c_s [s])` if damping was built.
    pub damping: Option<(f64, f64)>,
    /// The angular frequency [rad/s] that set `c_s` from a damping ratio, if one did.
    pub damping_omega: Option<f64>,
    /// Names of the effects in the model, in assembly order.
    pub effect_names: Vec<String>,
}

/// The mesh and every location resolved (the checks that need the mesh).
pub(super) struct Prepared {
    pub mesh: RodMesh,
    pub probes: Vec<Locator>,
    pub constraints: Vec<Constraint>,
    pub reactions: Vec<ReactionColumn>,
    /// The node of each load, in scene order.
    pub loads: Vec<usize>,
}

impl Scene {
    /// The segments as the mesher's [`Segment`]s.
    pub fn mesh_segments(&self) -> Vec<Segment> {
        self.segments
            .iter()
            .map(|s| {
                Segment::polyline(
                    s.points.iter().map(|p| Vector2::new(p[0], p[1])).collect(),
                    s.elements,
                    s.order.unwrap_or(2),
                    s.section.profile(),
                    s.material,
                )
            })
            .collect()
    }

    /// Mesh, snap every location, collect the constraints and check that no dof is constrained
    /// twice. Assumes [`Scene::check_fields`] passed.
    pub(super) fn prepare(&self) -> Result<Prepared> {
        let mesh = mesh_segments(&self.mesh_segments())?;
        let default_tol = DEFAULT_SNAP_TOLERANCE * self.length_scale();
        let snap = |field: &str, p: [f64; 2], tol: f64| -> Result<Locator> {
            let x = Vector2::new(p[0], p[1]);
            let node = mesh.node_near(x);
            let y = mesh.nodes[node];
            let distance = (y - x).norm();
            if distance > tol {
                return Err(Error::invalid(
                    field,
                    format!("[{}, {}]", p[0], p[1]),
                    format!(
                        "must lie within {tol:.3e} m of a node; the nearest, node {node} at \
                         [{}, {}], is {distance:.3e} m away",
                        y.x, y.y
                    ),
                ));
            }
            Ok(Locator { node, distance })
        };
        let mut probes = Vec::with_capacity(self.probes.len());
        let mut by_name = BTreeMap::new();
        for (i, p) in self.probes.iter().enumerate() {
            let loc = snap(
                &format!("probes[{i}].point"),
                p.point,
                p.tolerance.unwrap_or(default_tol),
            )?;
            by_name.insert(p.name.as_str(), loc.node);
            probes.push(loc);
        }
        let locate = |f: &str, at: &Option<String>, point: &Option<[f64; 2]>| -> Result<usize> {
            match (at, point) {
                (Some(a), _) => by_name
                    .get(a.as_str())
                    .copied()
                    .ok_or_else(|| Error::invalid(format!("{f}.at"), a, "must name a probe")),
                (None, Some(p)) => Ok(snap(&format!("{f}.point"), *p, default_tol)?.node),
                (None, None) => Err(Error::invalid(
                    format!("{f}.at"),
                    "(missing)",
                    "give `at` or `point`",
                )),
            }
        };
        let mut owner: BTreeMap<usize, String> = BTreeMap::new();
        let mut constraints = Vec::new();
        let mut reactions = Vec::new();
        let mut claim = |field: String, node: usize, c: Component| -> Result<usize> {
            let d = dof(node, c.offset());
            if let Some(prev) = owner.get(&d) {
                return Err(Error::invalid(
                    field,
                    c.name(),
                    format!(
                        "the {} dof of node {node} is already constrained by `{prev}`",
                        c.name()
                    ),
                ));
            }
            owner.insert(d, field);
            Ok(d)
        };
        for (i, s) in self.supports.iter().enumerate() {
            let f = format!("supports[{i}]");
            let node = locate(&f, &s.at, &s.point)?;
            let comps: Vec<Component> = match (s.kind, &s.fix) {
                (Some(SupportKind::Clamped), _) => {
                    vec![Component::X, Component::Y, Component::Rotation]
                }
                (Some(SupportKind::Pinned), _) => vec![Component::X, Component::Y],
                (Some(SupportKind::Roller), _) => vec![s.normal.unwrap_or(Component::Y)],
                (None, Some(fix)) => fix.clone(),
                (None, None) => Vec::new(),
            };
            let name = s.name.clone().unwrap_or_else(|| format!("support{i}"));
            for c in comps {
                let d = claim(f.clone(), node, c)?;
                constraints.push(Constraint {
                    dof: d,
                    motion: Motion::Fixed,
                });
                reactions.push(ReactionColumn {
                    name: name.clone(),
                    component: c,
                    dof: d,
                });
            }
        }
        for (i, p) in self.prescribed.iter().enumerate() {
            let f = format!("prescribed[{i}]");
            let node = locate(&f, &p.at, &p.point)?;
            let motion = match (p.value, p.velocity) {
                (Some(value), _) => Motion::Value { value },
                (None, Some(velocity)) => Motion::VelocityRamp {
                    velocity,
                    // paper Sec. 5: T_ramp = 10 nm / v, i.e. ramp_distance / |v|
                    ramp_time: p
                        .ramp_time
                        .or(p.ramp_distance.map(|d| d / velocity.abs()))
                        .unwrap_or(0.0),
                },
                (None, None) => Motion::Fixed,
            };
            motion.validate(&f)?;
            let d = claim(f.clone(), node, p.component)?;
            constraints.push(Constraint { dof: d, motion });
            reactions.push(ReactionColumn {
                name: p.name.clone().unwrap_or_else(|| format!("prescribed{i}")),
                component: p.component,
                dof: d,
            });
        }
        let mut loads = Vec::with_capacity(self.loads.len());
        for (i, l) in self.loads.iter().enumerate() {
            loads.push(locate(&format!("loads[{i}]"), &l.at, &l.point)?);
        }
        let prep = Prepared {
            mesh,
            probes,
            constraints,
            reactions,
            loads,
        };
        self.check_rigid_modes(&prep)?;
        Ok(prep)
    }

    /// Validate and build the model with exactly the effects the scene asks for: the elastic rod,
    /// dead loads (if any), inertia and Rayleigh damping (if asked). A damping ratio is turned into
    /// `c_s = 2 zeta / omega_mode`, `c_m = 0` with a modal analysis about the reference state with
    /// the scene's supports (paper Sec. 5).
    pub fn build(&self) -> Result<BuiltScene> {
        self.check_fields()?;
        let prep = self.prepare()?;
        let mut effects: Vec<Box<dyn Effect>> = vec![Box::new(prep.mesh.elastic_rod())];
        if let Some(a) = &self.effects.adhesion {
            effects.push(Box::new(self.adhesion(a, &prep.mesh)?));
            if let Some(fr) = &self.effects.friction {
                effects.push(Box::new(self.friction(fr, a, &prep.mesh)?));
            }
        }
        let mut dead = Vec::new();
        let mut released: BTreeMap<u64, Vec<(usize, f64)>> = BTreeMap::new();
        for (l, &node) in self.loads.iter().zip(&prep.loads) {
            let f = l.force.unwrap_or([0.0, 0.0]);
            let m = l.moment.unwrap_or(0.0);
            let entries = [
                (dof(node, 0), f[0]),
                (dof(node, 1), f[1]),
                (dof(node, 2), m),
            ];
            let entries = entries.into_iter().filter(|&(_, v)| v != 0.0);
            match l.until {
                None => dead.extend(entries),
                Some(t) => released.entry(t.to_bits()).or_default().extend(entries),
            }
        }
        if !dead.is_empty() {
            effects.push(Box::new(DeadLoad { loads: dead }));
        }
        for (t, loads) in released {
            effects.push(Box::new(ReleasedLoad::new(loads, f64::from_bits(t))));
        }
        let structure_constraints = prep.constraints.clone();
        let mut model = Model::new(prep.mesh.nodes.clone(), effects, prep.constraints)?;
        let mut damping = None;
        let mut damping_omega = None;
        if let Analysis::Dynamic(_) = self.analysis {
            let omega = match self.effects.damping {
                Some(d) if d.ratio.is_some() => {
                    let mode = d.mode.unwrap_or(1);
                    let zero = vec![0.0; model.n_dofs()];
                    let modes = if d.without_adhesion == Some(true) {
                        // The structure alone: the elastic rod under the same constraints.
                        let mut structure = Model::new(
                            prep.mesh.nodes.clone(),
                            vec![Box::new(prep.mesh.elastic_rod())],
                            structure_constraints,
                        )?;
                        structure.add_inertia();
                        modal_analysis(&structure, &zero, mode)?
                    } else {
                        modal_analysis(&model, &zero, mode)?
                    };
                    if modes.omega.len() < mode {
                        return Err(Error::invalid(
                            "effects.damping.mode",
                            mode,
                            format!("the model has only {} free modes", modes.omega.len()),
                        ));
                    }
                    let w = modes.omega[mode - 1];
                    if w.is_nan() || w <= 0.0 {
                        return Err(Error::invalid(
                            "effects.damping.mode",
                            mode,
                            format!("mode {mode} has omega = {w:e} rad/s (a rigid-body mode?)"),
                        ));
                    }
                    Some(w)
                }
                _ => None,
            };
            if self.effects.inertia {
                model.add_inertia();
            }
            if let Some(d) = self.effects.damping {
                let (c_m, c_s) = match (d.ratio, omega) {
                    // paper Sec. 5: c_s = 2 zeta / omega_1
                    (Some(z), Some(w)) => {
                        (0.0, crate::protocol::stiffness_damping_coefficient(w, z))
                    }
                    _ => (d.c_m.unwrap_or(0.0), d.c_s.unwrap_or(0.0)),
                };
                model.add_rayleigh_damping(c_m, c_s)?;
                damping = Some((c_m, c_s));
                damping_omega = omega;
            }
        }
        let probes = self
            .probes
            .iter()
            .zip(&prep.probes)
            .map(|(p, l)| (p.name.clone(), l.node))
            .collect();
        let effect_names = model
            .effects()
            .iter()
            .map(|e| e.name().to_string())
            .collect();
        Ok(BuiltScene {
            scene: self.resolved(),
            mesh: prep.mesh,
            model,
            probes,
            probe_names: self.probes.iter().map(|p| p.name.clone()).collect(),
            reactions: prep.reactions,
            damping,
            damping_omega,
            effect_names,
        })
    }
}

impl Scene {
    /// The adhesive friction on the adhesion's elements, against its substrate with its law.
    fn friction(
        &self,
        fr: &FrictionSpec,
        a: &AdhesionSpec,
        mesh: &RodMesh,
    ) -> Result<crate::adhesion::friction::FrictionLineLoad> {
        use crate::adhesion::friction::{FrictionLaw, FrictionLineLoad, DEFAULT_FRICTION_POINTS};
        FrictionLineLoad::with_points(
            self.adhesive_elements(a, mesh)?,
            FrictionLaw {
                threshold: fr.threshold,
                penalty: fr.penalty,
            },
            Self::hamaker_law(a),
            FlatSubstrate {
                height: a.substrate_height,
            },
            fr.points.unwrap_or(DEFAULT_FRICTION_POINTS),
        )
    }

    /// The Hamaker law of an adhesion spec (the paper's by default).
    fn hamaker_law(a: &AdhesionSpec) -> HamakerLaw {
        HamakerLaw {
            hamaker: a.hamaker.unwrap_or(HamakerLaw::PAPER.hamaker),
            r0: a.r0.unwrap_or(HamakerLaw::PAPER.r0),
        }
    }

    /// The adhesion line load on the listed segments' elements (all segments by default).
    pub(super) fn adhesion(&self, a: &AdhesionSpec, mesh: &RodMesh) -> Result<AdhesionLineLoad> {
        let elements = self.adhesive_elements(a, mesh)?;
        let law = Self::hamaker_law(a);
        let mut load = AdhesionLineLoad::new(
            elements,
            law,
            FlatSubstrate {
                height: a.substrate_height,
            },
            a.moment.unwrap_or(MomentTreatment::Neglected),
        )?;
        if let Some(q) = a.quadrature {
            load = load.with_quadrature(q)?;
        }
        if let Some(c) = a.cutoff {
            load = load.with_cutoff(c)?;
        }
        Ok(load)
    }

    /// The line-load elements of the adhesive segments, each checked to start above the substrate.
    fn adhesive_elements(&self, a: &AdhesionSpec, mesh: &RodMesh) -> Result<Vec<LineLoadElement>> {
        let f = "effects.adhesion";
        let mut elements = Vec::new();
        for (si, seg) in self.segments.iter().enumerate() {
            if let Some(list) = &a.segments {
                if !list.contains(&seg.name) {
                    continue;
                }
            }
            for e in &mesh.elements[mesh.segment_elements[si].clone()] {
                let el = LineLoadElement::new(
                    e.nodes().to_vec(),
                    e.reference_positions().to_vec(),
                    e.reference_angles().to_vec(),
                    [e.width_at(-1.0), e.width_at(1.0)],
                    [e.thickness_at(-1.0), e.thickness_at(1.0)],
                )?;
                // The reference configuration must not touch the substrate: the repulsion
                // diverges at zero gap (see crate::adhesion, "Penetration").
                // Lowest material point of each nodal section: y - (h/2) |cos theta0|.
                let lowest = (0..el.nodes.len())
                    .map(|k| {
                        let xi = crate::rod::shape::node_coordinates(e.order())[k];
                        el.x_ref[k].y - 0.5 * e.thickness_at(xi) * el.theta0[k].cos().abs()
                    })
                    .fold(f64::INFINITY, f64::min);
                if lowest <= a.substrate_height {
                    return Err(Error::invalid(
                        format!("{f}.substrate_height"),
                        a.substrate_height,
                        format!(
                            "must lie below every adhesive section; segment {:?} reaches down \
                             to y = {:e} m",
                            seg.name, lowest
                        ),
                    ));
                }
                elements.push(el);
            }
        }
        Ok(elements)
    }
}

/// Dead nodal loads that act up to a time `until` and are removed after it (dynamics); in statics
/// (time 0) they scale with the load factor like [`DeadLoad`]. Removing a dead load at a fixed
/// configuration does no work, so after the release the load potential is frozen at its last
/// committed value `-f . u(t_release)`, which keeps the energy balance continuous.
#[derive(Debug, Clone)]
pub struct ReleasedLoad {
    loads: Vec<(usize, f64)>,
    until: f64,
    frozen_potential: f64,
}

impl ReleasedLoad {
    /// `(global dof, value)` pairs [N or N m] acting while `time <= until` \[s\].
    pub fn new(loads: Vec<(usize, f64)>, until: f64) -> Self {
        ReleasedLoad {
            loads,
            until,
            frozen_potential: 0.0,
        }
    }

    fn factor(&self, s: &State) -> f64 {
        if s.time <= self.until {
            s.load_factor
        } else {
            0.0
        }
    }

    fn potential(&self, s: &State) -> f64 {
        -self.factor(s) * self.loads.iter().map(|&(d, f)| f * s.u[d]).sum::<f64>()
    }
}

impl Effect for ReleasedLoad {
    fn name(&self) -> &str {
        "released_load"
    }
    fn connectivity(&self, _groups: &mut Vec<Vec<usize>>) {}
    fn assemble(&self, s: &State, r: &mut [f64], _k: Option<&mut MatrixSink>) -> Result<()> {
        let lf = self.factor(s);
        if lf != 0.0 {
            for &(d, f) in &self.loads {
                r[d] -= lf * f;
            }
        }
        Ok(())
    }
    fn energy(&self, s: &State) -> Option<(EnergyKind, f64)> {
        let w = if s.time <= self.until {
            self.potential(s)
        } else {
            self.frozen_potential
        };
        Some((EnergyKind::LoadPotential, w))
    }
    fn commit(&mut self, s: &State) {
        if s.time <= self.until {
            self.frozen_potential = self.potential(s);
        }
    }
}
