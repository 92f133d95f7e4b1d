//! The rules of the scene format, checked field by field. Every failure is an
//! [`Error::InvalidInput`] naming the dotted field path, the value and the rule. The rules that
//! need the mesh (probe snapping, doubly constrained dofs) are checked in [`super::build`].

use super::{Analysis, Component, DampingSpec, DynamicSpec, Scene, SupportKind};
use crate::adhesion::LineLoadQuadrature;
use crate::error::{require_non_negative, require_positive};
use crate::solve::{NewtonSettings, StaticSettings};
use crate::{Error, Result};
use std::collections::BTreeSet;

impl Scene {
    /// Check every rule of the format (see the field docs of [`Scene`] and its parts), including
    /// those that need the mesh: probes and points within their snapping tolerance of a node, no
    /// dof constrained twice. Runs no analysis. The first broken rule is returned.
    pub fn validate(&self) -> Result<()> {
        self.check_fields()?;
        let prep = self.prepare()?;
        if let Some(a) = &self.effects.adhesion {
            self.adhesion(a, &prep.mesh)?;
        }
        Ok(())
    }

    /// The rules that do not need the mesh.
    pub(super) fn check_fields(&self) -> Result<()> {
        if self.title.trim().is_empty() {
            return Err(Error::invalid("title", "\"\"", "must not be empty"));
        }
        self.check_segments()?;
        let probes = self.check_probes()?;
        self.check_supports(&probes)?;
        self.check_prescribed(&probes)?;
        self.check_loads(&probes)?;
        self.check_effects()?;
        self.check_analysis(&probes)
    }

    fn check_segments(&self) -> Result<()> {
        if self.segments.is_empty() {
            return Err(Error::invalid(
                "segments",
                "[]",
                "a scene needs at least one segment",
            ));
        }
        let mut names = BTreeSet::new();
        for (i, s) in self.segments.iter().enumerate() {
            let f = format!("segments[{i}]");
            check_name(&format!("{f}.name"), &s.name, &mut names)?;
            if s.points.len() < 2 {
                return Err(Error::invalid(
                    format!("{f}.points"),
                    format!("{} point(s)", s.points.len()),
                    "a segment needs at least 2 points",
                ));
            }
            for (k, p) in s.points.iter().enumerate() {
                check_point(&format!("{f}.points[{k}]"), *p)?;
            }
            let scale = self.length_scale();
            for (k, w) in s.points.windows(2).enumerate() {
                let d = ((w[1][0] - w[0][0]).powi(2) + (w[1][1] - w[0][1]).powi(2)).sqrt();
                if d <= 1e-12 * scale {
                    return Err(Error::invalid(
                        format!("{f}.points[{}]", k + 1),
                        format!("[{}, {}]", w[1][0], w[1][1]),
                        "must differ from the previous point",
                    ));
                }
            }
            let pieces = s.points.len() - 1;
            if s.elements < pieces {
                return Err(Error::invalid(
                    format!("{f}.elements"),
                    s.elements,
                    format!("needs at least one element per straight piece ({pieces})"),
                ));
            }
            if let Some(order) = s.order {
                if !(1..=crate::rod::shape::MAX_ORDER).contains(&order) {
                    return Err(Error::invalid(
                        format!("{f}.order"),
                        order,
                        "element order must be 1, 2 or 3",
                    ));
                }
            }
            s.material.validate(&format!("{f}.material"))?;
            s.section.profile().validate(&format!("{f}.section"))?;
        }
        Ok(())
    }

    fn check_probes(&self) -> Result<BTreeSet<String>> {
        let mut names = BTreeSet::new();
        for (i, p) in self.probes.iter().enumerate() {
            let f = format!("probes[{i}]");
            check_name(&format!("{f}.name"), &p.name, &mut names)?;
            check_point(&format!("{f}.point"), p.point)?;
            if let Some(t) = p.tolerance {
                require_positive(&format!("{f}.tolerance"), t, "m")?;
            }
        }
        Ok(names)
    }

    fn check_supports(&self, probes: &BTreeSet<String>) -> Result<()> {
        let mut names = BTreeSet::new();
        for (i, s) in self.supports.iter().enumerate() {
            let f = format!("supports[{i}]");
            if let Some(n) = &s.name {
                check_name(&format!("{f}.name"), n, &mut names)?;
            }
            check_location(&f, &s.at, &s.point, probes)?;
            match (&s.kind, &s.fix) {
                (Some(_), Some(fix)) => {
                    return Err(not_both(&f, "kind", "fix", format_components(fix)))
                }
                (None, None) => {
                    return Err(missing(
                        &f,
                        "kind",
                        "give `kind` (clamped, pinned, roller) or `fix` (a list of x, y, rotation)",
                    ))
                }
                (None, Some(fix)) => {
                    if fix.is_empty() {
                        return Err(Error::invalid(
                            format!("{f}.fix"),
                            "[]",
                            "must name at least one of x, y, rotation",
                        ));
                    }
                    let set: BTreeSet<Component> = fix.iter().copied().collect();
                    if set.len() != fix.len() {
                        return Err(Error::invalid(
                            format!("{f}.fix"),
                            format_components(fix),
                            "must not repeat a component",
                        ));
                    }
                }
                (Some(_), None) => {}
            }
            if let Some(n) = s.normal {
                if s.kind != Some(SupportKind::Roller) {
                    return Err(Error::invalid(
                        format!("{f}.normal"),
                        n.name(),
                        "only a `roller` support has a normal",
                    ));
                }
                if n == Component::Rotation {
                    return Err(Error::invalid(
                        format!("{f}.normal"),
                        n.name(),
                        "must be x or y",
                    ));
                }
            }
        }
        Ok(())
    }

    fn check_prescribed(&self, probes: &BTreeSet<String>) -> Result<()> {
        let mut names: BTreeSet<String> = self
            .supports
            .iter()
            .filter_map(|s| s.name.clone())
            .collect();
        let dynamic = matches!(self.analysis, Analysis::Dynamic(_));
        for (i, p) in self.prescribed.iter().enumerate() {
            let f = format!("prescribed[{i}]");
            if let Some(n) = &p.name {
                check_name(&format!("{f}.name"), n, &mut names)?;
            }
            check_location(&f, &p.at, &p.point, probes)?;
            match (p.value, p.velocity) {
                (Some(_), Some(v)) => return Err(not_both(&f, "value", "velocity", v)),
                (None, None) => {
                    return Err(missing(
                        &f,
                        "value",
                        "give `value` (a static value) or `velocity` (the pull-off ramp)",
                    ))
                }
                (Some(v), None) => {
                    if !v.is_finite() {
                        return Err(Error::invalid(
                            format!("{f}.value"),
                            v,
                            "must be finite [m or rad]",
                        ));
                    }
                    for (key, x) in [
                        ("ramp_time", p.ramp_time),
                        ("ramp_distance", p.ramp_distance),
                    ] {
                        if let Some(x) = x {
                            return Err(Error::invalid(
                                format!("{f}.{key}"),
                                x,
                                "only a `velocity` motion has a ramp",
                            ));
                        }
                    }
                }
                (None, Some(v)) => {
                    if !(v.is_finite() && v != 0.0) {
                        return Err(Error::invalid(
                            format!("{f}.velocity"),
                            v,
                            "must be finite and non-zero [m/s or rad/s]",
                        ));
                    }
                    if !dynamic {
                        return Err(Error::invalid(
                            format!("{f}.velocity"),
                            v,
                            "a velocity ramp needs a dynamic analysis",
                        ));
                    }
                    match (p.ramp_time, p.ramp_distance) {
                        (Some(_), Some(d)) => {
                            return Err(not_both(&f, "ramp_time", "ramp_distance", d))
                        }
                        (None, None) => {
                            return Err(missing(
                                &f,
                                "ramp_time",
                                "a velocity motion needs `ramp_time` [s] or `ramp_distance` [m]",
                            ))
                        }
                        (Some(t), None) => require_non_negative(&format!("{f}.ramp_time"), t, "s")?,
                        (None, Some(d)) => require_positive(&format!("{f}.ramp_distance"), d, "m")?,
                    }
                }
            }
        }
        Ok(())
    }

    fn check_loads(&self, probes: &BTreeSet<String>) -> Result<()> {
        let dynamic = matches!(self.analysis, Analysis::Dynamic(_));
        for (i, l) in self.loads.iter().enumerate() {
            let f = format!("loads[{i}]");
            check_location(&f, &l.at, &l.point, probes)?;
            let force = l.force.unwrap_or([0.0, 0.0]);
            if !(force[0].is_finite() && force[1].is_finite()) {
                return Err(Error::invalid(
                    format!("{f}.force"),
                    format!("[{}, {}]", force[0], force[1]),
                    "must be finite [N]",
                ));
            }
            let moment = l.moment.unwrap_or(0.0);
            if !moment.is_finite() {
                return Err(Error::invalid(
                    format!("{f}.moment"),
                    moment,
                    "must be finite [N m]",
                ));
            }
            if force == [0.0, 0.0] && moment == 0.0 {
                return Err(Error::invalid(
                    format!("{f}.force"),
                    format!("[{}, {}]", force[0], force[1]),
                    "a load needs a non-zero `force` [N] or `moment` [N m]",
                ));
            }
            if let Some(t) = l.until {
                if !dynamic {
                    return Err(Error::invalid(
                        format!("{f}.until"),
                        t,
                        "only a dynamic analysis removes loads in time",
                    ));
                }
                require_non_negative(&format!("{f}.until"), t, "s")?;
            }
        }
        Ok(())
    }

    fn check_effects(&self) -> Result<()> {
        let e = &self.effects;
        let dynamic = matches!(self.analysis, Analysis::Dynamic(_));
        if e.inertia && !dynamic {
            return Err(Error::invalid(
                "effects.inertia",
                true,
                "inertia acts only in a dynamic analysis (a modal analysis uses the rod's mass \
                 without it)",
            ));
        }
        if dynamic && !e.inertia {
            return Err(Error::invalid(
                "effects.inertia",
                false,
                "a dynamic analysis needs `inertia = true`",
            ));
        }
        if let Some(d) = &e.damping {
            if !dynamic {
                return Err(Error::invalid(
                    "effects.damping",
                    "(given)",
                    "damping acts only in a dynamic analysis",
                ));
            }
            check_damping(d)?;
        }
        if let Some(a) = &e.adhesion {
            let f = "effects.adhesion";
            if let Some(list) = &a.segments {
                if list.is_empty() {
                    return Err(Error::invalid(
                        format!("{f}.segments"),
                        "[]",
                        "must name at least one segment (omit it for all)",
                    ));
                }
                let mut seen = BTreeSet::new();
                for (i, name) in list.iter().enumerate() {
                    if !self.segments.iter().any(|s| &s.name == name) {
                        return Err(Error::invalid(
                            format!("{f}.segments[{i}]"),
                            format!("{name:?}"),
                            "must name a segment",
                        ));
                    }
                    if !seen.insert(name) {
                        return Err(Error::invalid(
                            format!("{f}.segments[{i}]"),
                            format!("{name:?}"),
                            "is listed twice",
                        ));
                    }
                }
            }
            if !a.substrate_height.is_finite() {
                return Err(Error::invalid(
                    format!("{f}.substrate_height"),
                    a.substrate_height,
                    "must be finite [m]",
                ));
            }
            if let Some(x) = a.hamaker {
                require_positive(&format!("{f}.hamaker"), x, "J")?;
            }
            if let Some(x) = a.r0 {
                require_positive(&format!("{f}.r0"), x, "m")?;
            }
            if let Some(q) = a.quadrature {
                use crate::adhesion::line_load::MAX_GAUSS_POINTS;
                let (variant, points) = match q {
                    LineLoadQuadrature::Gauss { points } => ("gauss", points),
                    LineLoadQuadrature::Adaptive { points, .. } => ("adaptive", points),
                };
                let qf = format!("{f}.quadrature.{variant}");
                if !(1..=MAX_GAUSS_POINTS).contains(&points) {
                    return Err(Error::invalid(
                        format!("{qf}.points"),
                        points,
                        format!("must be in 1..={MAX_GAUSS_POINTS}"),
                    ));
                }
                if let LineLoadQuadrature::Adaptive {
                    gap_ratio,
                    max_subintervals,
                    ..
                } = q
                {
                    require_positive(&format!("{qf}.gap_ratio"), gap_ratio, "-")?;
                    if max_subintervals == 0 {
                        return Err(Error::invalid(
                            format!("{qf}.max_subintervals"),
                            0,
                            "must be at least 1",
                        ));
                    }
                }
            }
            if let Some(x) = a.cutoff {
                if x.is_nan() || x <= 0.0 {
                    return Err(Error::invalid(
                        format!("{f}.cutoff"),
                        x,
                        "must be positive [m]",
                    ));
                }
            }
        }
        if let Some(fr) = &e.friction {
            let f = "effects.friction";
            if e.adhesion.is_none() {
                return Err(Error::invalid(
                    f,
                    "(given)",
                    "needs `effects.adhesion`: friction acts on its segments, against its \
                     substrate and with its law",
                ));
            }
            fr.threshold.validate(&format!("{f}.threshold"))?;
            crate::error::require_positive(&format!("{f}.penalty"), fr.penalty, "Pa/m")?;
            if let Some(n) = fr.points {
                use crate::adhesion::friction::MAX_FRICTION_POINTS;
                if !(1..=MAX_FRICTION_POINTS).contains(&n) {
                    return Err(Error::invalid(
                        format!("{f}.points"),
                        n,
                        format!("must be in 1..={MAX_FRICTION_POINTS}"),
                    ));
                }
            }
        }
        Ok(())
    }

    fn check_analysis(&self, probes: &BTreeSet<String>) -> Result<()> {
        match &self.analysis {
            Analysis::Static(s) => check_static("analysis", s),
            Analysis::Modal(m) => {
                if m.modes == Some(0) {
                    return Err(Error::invalid("analysis.modes", 0, "must be at least 1"));
                }
                match &m.equilibrium {
                    Some(s) => check_static("analysis.equilibrium", s),
                    None => Ok(()),
                }
            }
            Analysis::Dynamic(d) => self.check_dynamic(d, probes),
        }
    }

    fn check_dynamic(&self, d: &DynamicSpec, probes: &BTreeSet<String>) -> Result<()> {
        let f = "analysis";
        if let Some(i) = &d.integrator {
            i.coefficients().map_err(|e| match e {
                Error::InvalidInput { field, value, rule } => Error::invalid(
                    field.replacen("integrator", "analysis.integrator", 1),
                    value,
                    rule,
                ),
                other => other,
            })?;
        }
        require_positive(&format!("{f}.dt"), d.dt, "s")?;
        if let Some(m) = d.dt_max {
            if !(m.is_finite() && m >= d.dt) {
                return Err(Error::invalid(
                    format!("{f}.dt_max"),
                    m,
                    format!("must be finite and >= dt = {} [s]", d.dt),
                ));
            }
        }
        if let Some(m) = d.dt_min {
            if !(m.is_finite() && m > 0.0 && m <= d.dt) {
                return Err(Error::invalid(
                    format!("{f}.dt_min"),
                    m,
                    format!("must lie in (0, dt = {}] [s]", d.dt),
                ));
            }
        }
        if let Some(g) = d.growth {
            if !(g.is_finite() && g >= 1.0) {
                return Err(Error::invalid(
                    format!("{f}.growth"),
                    g,
                    "must be finite and >= 1",
                ));
            }
        }
        if let Some(t) = d.displacement_tol {
            require_positive(&format!("{f}.displacement_tol"), t, "m")?;
        }
        if let Some(c) = d.min_wall_clearance {
            if !(c.is_finite() && (0.0..1.0).contains(&c)) {
                return Err(Error::invalid(
                    format!("{f}.min_wall_clearance"),
                    c,
                    "must lie in [0, 1) (a fraction of the zero-traction gap g0)",
                ));
            }
        }
        if let Some(g) = d.max_energy_gain {
            require_positive(&format!("{f}.max_energy_gain"), g, "-")?;
        }
        if d.max_steps == Some(0) {
            return Err(Error::invalid(
                format!("{f}.max_steps"),
                0,
                "must be >= 1 (a budget of accepted steps)",
            ));
        }
        match (&d.end_time, &d.end_displacement) {
            (Some(_), Some(e)) => {
                return Err(not_both(f, "end_time", "end_displacement", &e.probe))
            }
            (None, None) => {
                return Err(missing(
                    f,
                    "end_time",
                    "a dynamic analysis needs `end_time` [s] or `end_displacement`",
                ))
            }
            (Some(t), None) => require_positive(&format!("{f}.end_time"), *t, "s")?,
            (None, Some(e)) => {
                if !probes.contains(&e.probe) {
                    return Err(Error::invalid(
                        format!("{f}.end_displacement.probe"),
                        &e.probe,
                        "must name a probe",
                    ));
                }
                let driven: Vec<_> = self
                    .prescribed
                    .iter()
                    .filter(|p| p.at.as_deref() == Some(e.probe.as_str()) && p.velocity.is_some())
                    .collect();
                if driven.len() != 1 {
                    return Err(Error::invalid(
                        format!("{f}.end_displacement.probe"),
                        &e.probe,
                        format!(
                            "must be the `at` of exactly one `velocity` motion (found {})",
                            driven.len()
                        ),
                    ));
                }
                let v = driven[0].velocity.unwrap_or(0.0);
                if !(e.value.is_finite() && e.value != 0.0 && e.value * v > 0.0) {
                    return Err(Error::invalid(
                        format!("{f}.end_displacement.value"),
                        e.value,
                        format!("must be finite, non-zero and of the sign of the velocity {v} [m]"),
                    ));
                }
            }
        }
        match (d.output_count, d.output_interval) {
            (Some(_), Some(dt)) => return Err(not_both(f, "output_count", "output_interval", dt)),
            (Some(0), None) => {
                return Err(Error::invalid(
                    format!("{f}.output_count"),
                    0,
                    "must be at least 1",
                ))
            }
            (None, Some(dt)) => require_positive(&format!("{f}.output_interval"), dt, "s")?,
            _ => {}
        }
        if let Some(us) = &d.output_displacements {
            check_output_displacements(f, d, us)?;
        }
        if let Some(s) = &d.equilibrium {
            check_static(&format!("{f}.equilibrium"), s)?;
        }
        check_newton(&format!("{f}.newton"), &d.newton)
    }
}

/// `output_displacements`: frames at displacements of the `end_displacement` probe, so it needs
/// that end and excludes the other two output settings.
fn check_output_displacements(f: &str, d: &DynamicSpec, us: &[f64]) -> Result<()> {
    let g = format!("{f}.output_displacements");
    let shown = || format!("{us:?}");
    if d.output_count.is_some() {
        return Err(not_both(f, "output_count", "output_displacements", shown()));
    }
    if d.output_interval.is_some() {
        return Err(not_both(
            f,
            "output_interval",
            "output_displacements",
            shown(),
        ));
    }
    let Some(end) = &d.end_displacement else {
        return Err(Error::invalid(
            g,
            shown(),
            "needs `end_displacement` (the frames are displacements of its probe)",
        ));
    };
    if us.is_empty() {
        return Err(Error::invalid(
            g,
            shown(),
            "must list at least one displacement",
        ));
    }
    let mut last = 0.0;
    for (k, &u) in us.iter().enumerate() {
        let size = u.abs();
        if !(u.is_finite() && u * end.value > 0.0 && size > last && size <= end.value.abs()) {
            return Err(Error::invalid(
                format!("{g}[{k}]"),
                u,
                format!(
                    "must be finite, of the sign of the end value {:e} [m], larger in size than the \
                     displacement before it and not beyond the end",
                    end.value
                ),
            ));
        }
        last = size;
    }
    Ok(())
}

fn check_damping(d: &DampingSpec) -> Result<()> {
    let f = "effects.damping";
    match d.ratio {
        Some(z) => {
            for (key, x) in [("c_s", d.c_s), ("c_m", d.c_m)] {
                if let Some(x) = x {
                    return Err(Error::invalid(
                        format!("{f}.{key}"),
                        x,
                        "give either `ratio` (+ `mode`) or `c_s`/`c_m`, not both",
                    ));
                }
            }
            if !(z.is_finite() && z > 0.0 && z < 1.0) {
                return Err(Error::invalid(
                    format!("{f}.ratio"),
                    z,
                    "must lie in (0, 1) (a fraction of critical damping)",
                ));
            }
            if d.mode == Some(0) {
                return Err(Error::invalid(
                    format!("{f}.mode"),
                    0,
                    "modes are numbered from 1 (the lowest)",
                ));
            }
        }
        None => {
            if let Some(m) = d.mode {
                return Err(Error::invalid(format!("{f}.mode"), m, "only with `ratio`"));
            }
            if let Some(w) = d.without_adhesion {
                return Err(Error::invalid(
                    format!("{f}.without_adhesion"),
                    w,
                    "only with `ratio`",
                ));
            }
            if d.c_s.is_none() && d.c_m.is_none() {
                return Err(Error::invalid(
                    f,
                    "{}",
                    "give `c_s` [s] and/or `c_m` [1/s], or `ratio` and `mode`",
                ));
            }
            if let Some(c) = d.c_s {
                require_non_negative(&format!("{f}.c_s"), c, "s")?;
            }
            if let Some(c) = d.c_m {
                require_non_negative(&format!("{f}.c_m"), c, "1/s")?;
            }
        }
    }
    Ok(())
}

fn check_static(f: &str, s: &StaticSettings) -> Result<()> {
    if s.steps == 0 {
        return Err(Error::invalid(
            format!("{f}.steps"),
            0,
            "must be at least 1",
        ));
    }
    let m = s.min_increment;
    if !(m.is_finite() && m > 0.0 && m <= 1.0) {
        return Err(Error::invalid(
            format!("{f}.min_increment"),
            m,
            "must lie in (0, 1] (a load-factor increment)",
        ));
    }
    check_newton(&format!("{f}.newton"), &s.newton)
}

fn check_newton(f: &str, n: &NewtonSettings) -> Result<()> {
    if n.max_iterations == 0 {
        return Err(Error::invalid(
            format!("{f}.max_iterations"),
            0,
            "must be at least 1",
        ));
    }
    require_positive(&format!("{f}.rel_tol"), n.rel_tol, "-")?;
    require_positive(&format!("{f}.force_floor"), n.force_floor, "N")?;
    require_non_negative(&format!("{f}.increment_tol"), n.increment_tol, "-")?;
    if let Some(m) = n.max_increment {
        require_positive(&format!("{f}.max_increment"), m, "m")?;
    }
    Ok(())
}

/// A name: non-empty, letters/digits/`_`/`-`, not among `seen` (then added to it).
pub(super) fn check_name(field: &str, name: &str, seen: &mut BTreeSet<String>) -> Result<()> {
    if name.is_empty()
        || !name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
    {
        return Err(Error::invalid(
            field,
            format!("{name:?}"),
            "must be non-empty and use only letters, digits, `_` and `-`",
        ));
    }
    if !seen.insert(name.to_string()) {
        return Err(Error::invalid(
            field,
            format!("{name:?}"),
            "is already used by another entry of this kind",
        ));
    }
    Ok(())
}

fn check_point(field: &str, p: [f64; 2]) -> Result<()> {
    if p[0].is_finite() && p[1].is_finite() {
        Ok(())
    } else {
        Err(Error::invalid(
            field,
            format!("[{}, {}]", p[0], p[1]),
            "must be finite [m]",
        ))
    }
}

fn check_location(
    f: &str,
    at: &Option<String>,
    point: &Option<[f64; 2]>,
    probes: &BTreeSet<String>,
) -> Result<()> {
    match (at, point) {
        (Some(a), Some(_)) => Err(Error::invalid(
            format!("{f}.point"),
            format!("(with at = {a:?})"),
            "give either `at` (a probe name) or `point`, not both",
        )),
        (None, None) => Err(missing(f, "at", "give `at` (a probe name) or `point` [m]")),
        (Some(a), None) => {
            if probes.contains(a) {
                Ok(())
            } else {
                Err(Error::invalid(
                    format!("{f}.at"),
                    format!("{a:?}"),
                    "must name a probe",
                ))
            }
        }
        (None, Some(p)) => check_point(&format!("{f}.point"), *p),
    }
}

/// `a` and `b` of table `f` were both given where at most one may be: reported at `b`, with its
/// value.
fn not_both(f: &str, a: &str, b: &str, b_value: impl std::fmt::Display) -> Error {
    Error::invalid(
        format!("{f}.{b}"),
        b_value,
        format!("give either `{a}` or `{b}`, not both"),
    )
}

/// The key `key` of table `f` (or an alternative to it that `rule` names) is missing.
fn missing(f: &str, key: &str, rule: &str) -> Error {
    Error::invalid(format!("{f}.{key}"), "(missing)", rule)
}

fn format_components(c: &[Component]) -> String {
    let names: Vec<_> = c.iter().map(|c| format!("{:?}", c.name())).collect();
    format!("[{}]", names.join(", "))
}
