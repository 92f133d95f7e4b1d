//! Scene format tests: every validation rule, parse errors, what `build` assembles, the resolved
//! scene, and the shipped elastica scene against the docs/physics.md Sec. 4 table.

mod support;

use cgcm::scene::{run, Analysis, Scene};
use cgcm::Error;
use support::{shipped_path, FAILING_ARCH};

/// A small valid static scene exercising every section that a static analysis allows.
const STATIC: &str = concat!(
    "\ntitle = \"base static\"\n",
    support::beam!("elements = 4\norder = 2\n"),
    support::root_and_tip!(),
    r#"
[[probes]]
name = "mid"
point = [0.5, 0.0]

[[supports]]
name = "clamp"
at = "root"
kind = "clamped"

[[prescribed]]
name = "push"
at = "mid"
component = "x"
value = 1e-4
"#,
    support::tip_load_down!(),
    support::static_two_steps!(),
);

/// A small valid dynamic scene: a velocity-driven tip, damping, a released load.
const DYNAMIC: &str = concat!(
    "\ntitle = \"base dynamic\"\n",
    support::beam!("elements = 4\n"),
    support::root_and_tip!(),
    support::clamped_root!(),
    "\n[[prescribed]]\nname = \"pull\"\n",
    support::tip_pull!(),
    r#"
[[loads]]
at = "tip"
force = [1.0, 0.0]
until = 0.0
"#,
    support::dynamic_1ms!(),
    support::end_at_tip_10mm!(),
);

/// A static scene with adhesion of a pad above a substrate.
const ADHESION: &str = r#"
title = "base adhesion"

[[segments]]
name = "shaft"
points = [[0.0, 100e-9], [0.0, 10e-9]]
elements = 4
material = { youngs_modulus = 2e9, poisson_ratio = 0.2, density = 1000.0 }
section.start = { shape = "rectangle", width = 200e-9, thickness = 10e-9 }

[[segments]]
name = "pad"
points = [[0.0, 10e-9], [100e-9, 10e-9]]
elements = 4
material = { youngs_modulus = 2e9, poisson_ratio = 0.2, density = 1000.0 }
section.start = { shape = "rectangle", width = 200e-9, thickness = 5e-9 }

[[probes]]
name = "top"
point = [0.0, 100e-9]

[[supports]]
at = "top"
kind = "clamped"

[effects]
adhesion = { segments = ["pad"], substrate_height = 0.0 }

[analysis]
kind = "static"
steps = 1
"#;

/// A valid modal scene.
const MODAL: &str = concat!(
    "\ntitle = \"base modal\"\n",
    support::beam!("elements = 8\n"),
    support::root_probe!(),
    support::clamped_root!(),
    "\n[analysis]\nkind = \"modal\"\nmodes = 3\n",
);

/// Parse a TOML value written inline (`-1.0`, `"x"`, `[1, 2]`, `{ a = 1 }`, `nan`).
fn value(text: &str) -> toml::Value {
    let t: toml::Table = toml::from_str(&format!("v = {text}")).expect("a TOML value");
    t["v"].clone()
}

/// Walk a dotted path with `[i]` indices to the parent table of its last key.
fn edit(doc: &mut toml::Value, path: &str, new: Option<&str>) {
    let mut cur = doc;
    let parts: Vec<&str> = path.split('.').collect();
    for (k, part) in parts.iter().enumerate() {
        let (key, index) = match part.split_once('[') {
            Some((key, rest)) => (
                key,
                Some(rest.trim_end_matches(']').parse::<usize>().unwrap()),
            ),
            None => (*part, None),
        };
        let last = k + 1 == parts.len();
        let table = cur
            .as_table_mut()
            .unwrap_or_else(|| panic!("{path}: not a table"));
        if last && index.is_none() {
            match new {
                Some(v) => {
                    table.insert(key.to_string(), value(v));
                }
                None => {
                    table.remove(key);
                }
            }
            return;
        }
        if !table.contains_key(key) {
            table.insert(key.to_string(), toml::Value::Table(Default::default()));
        }
        cur = table.get_mut(key).unwrap();
        if let Some(i) = index {
            let arr = cur.as_array_mut().unwrap();
            if last {
                match new {
                    Some(v) if i == arr.len() => arr.push(value(v)),
                    Some(v) => arr[i] = value(v),
                    None => {
                        arr.remove(i);
                    }
                }
                return;
            }
            cur = &mut arr[i];
        }
    }
}

/// A scene text after edits (`None` removes the key).
fn edited(base: &str, edits: &[(&str, Option<&str>)]) -> String {
    let mut doc: toml::Value = toml::from_str(base).expect("base parses");
    for (path, v) in edits {
        edit(&mut doc, path, *v);
    }
    toml::to_string(&doc).expect("serialises")
}

/// One broken rule; the table below lists them positionally, one a line.
struct Case(
    /// What the case breaks.
    &'static str,
    /// The base scene that is edited.
    &'static str,
    /// The edits (`None` removes the key).
    &'static [(&'static str, Option<&'static str>)],
    /// Expected dotted field path (exact).
    &'static str,
    /// Expected text in the reported value.
    &'static str,
    /// Expected text in the rule.
    &'static str,
);

/// Runs every case through `check` (parse, validate and build) and fails with the list of the
/// cases that were accepted or reported another field, value or rule.
fn assert_cases_refused(cases: &[Case], check: impl Fn(&str) -> cgcm::Result<()>) {
    let mut failures = Vec::new();
    for &Case(name, base, edits, want_field, want_value, want_rule) in cases {
        let text = edited(base, edits);
        match check(&text) {
            Err(Error::InvalidInput { field, value, rule }) => {
                if field != want_field || !value.contains(want_value) || !rule.contains(want_rule) {
                    failures.push(format!(
                        "{name}: got `{field}` = {value}: {rule}\n    want `{want_field}` = \
                         ..{want_value}..: ..{want_rule}.."
                    ));
                }
            }
            Err(other) => failures.push(format!("{name}: not InvalidInput: {other}")),
            Ok(()) => failures.push(format!("{name}: accepted")),
        }
    }
    assert!(
        failures.is_empty(),
        "{} case(s) failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[rustfmt::skip]
const CASES: &[Case] = &[
    // --- parsing: unknown keys, wrong types, missing fields, unknown variants
    Case("unknown top-level key", STATIC, &[("colour", Some("\"red\""))], "colour", "colour", "unknown field"),
    Case("unknown nested key", STATIC, &[("segments[0].section.start.widht", Some("0.01"))], "segments[0].section.start.widht", "widht", "unknown field"),
    Case("wrong type", STATIC, &[("segments[0].elements", Some("\"many\""))], "segments[0].elements", "many", "invalid type"),
    Case("missing field", STATIC, &[("segments[0].material.youngs_modulus", None)], "segments[0].material.youngs_modulus", "(missing)", "missing field"),
    Case("missing title", STATIC, &[("title", None)], "title", "(missing)", "missing field"),
    Case("unknown analysis key", STATIC, &[("analysis.bogus", Some("1"))], "analysis.bogus", "", "unknown field `bogus`"),
    Case("wrong type in analysis", STATIC, &[("analysis.steps", Some("\"x\""))], "analysis.steps", "", "invalid type"),
    Case("wrong type in analysis.newton", STATIC, &[("analysis.newton.max_iterations", Some("-1"))], "analysis.newton.max_iterations", "", "expected usize"),
    Case("unknown analysis kind", STATIC, &[("analysis.kind", Some("\"statik\""))], "analysis.kind", "", "unknown variant `statik`"),
    Case("unknown support kind", STATIC, &[("supports[0].kind", Some("\"glued\""))], "supports[0].kind", "glued", "unknown variant"),
    Case("unknown component", STATIC, &[("prescribed[0].component", Some("\"z\""))], "prescribed[0].component", "z", "unknown variant"),
    // --- title and segments
    Case("empty title", STATIC, &[("title", Some("\" \""))], "title", "\"\"", "must not be empty"),
    Case("no segments", STATIC, &[("segments", Some("[]"))], "segments", "[]", "at least one segment"),
    Case("bad segment name", STATIC, &[("segments[0].name", Some("\"a b\""))], "segments[0].name", "\"a b\"", "only letters, digits"),
    Case("one point", STATIC, &[("segments[0].points", Some("[[0.0, 0.0]]"))], "segments[0].points", "1 point(s)", "at least 2 points"),
    Case("non-finite point", STATIC, &[("segments[0].points[1]", Some("[nan, 0.0]"))], "segments[0].points[1]", "NaN", "must be finite [m]"),
    Case("repeated point", STATIC, &[("segments[0].points", Some("[[0.0, 0.0], [1.0, 0.0], [1.0, 0.0]]"))], "segments[0].points[2]", "[1, 0]", "must differ from the previous point"),
    Case("too few elements", STATIC, &[("segments[0].points", Some("[[0.0, 0.0], [0.5, 0.0], [1.0, 0.0]]")), ("segments[0].elements", Some("1"))], "segments[0].elements", "1", "at least one element per straight piece (2)"),
    Case("a million elements", STATIC, &[("segments[0].elements", Some("1000000"))], "segments[0].elements", "1000000", "at most 200000 elements"),
    Case("a billion elements", STATIC, &[("segments[0].elements", Some("1000000000"))], "segments[0].elements", "1000000000", "at most 200000 elements"),
    Case("order 4", STATIC, &[("segments[0].order", Some("4"))], "segments[0].order", "4", "must be 1, 2 or 3"),
    Case("negative E", STATIC, &[("segments[0].material.youngs_modulus", Some("-1.0"))], "segments[0].material.youngs_modulus", "-1", "finite positive number [Pa]"),
    Case("nu = 0.5", STATIC, &[("segments[0].material.poisson_ratio", Some("0.5"))], "segments[0].material.poisson_ratio", "0.5", "(-1, 0.5)"),
    Case("zero density", STATIC, &[("segments[0].material.density", Some("0.0"))], "segments[0].material.density", "0", "[kg/m^3]"),
    Case("negative thickness", STATIC, &[("segments[0].section.start.thickness", Some("-0.01"))], "segments[0].section.start.thickness", "-0.01", "finite positive number [m]"),
    Case("zero end width", STATIC, &[("segments[0].section.end", Some("{ shape = \"rectangle\", width = 0.0, thickness = 0.01 }"))], "segments[0].section.end.width", "0", "[m]"),
    Case("zero diameter", STATIC, &[("segments[0].section.start", Some("{ shape = \"circle\", diameter = 0.0 }"))], "segments[0].section.start.diameter", "0", "[m]"),
    Case("mixed section shapes", STATIC, &[("segments[0].section.end", Some("{ shape = \"circle\", diameter = 0.01 }"))], "segments[0].section.end.shape", "circle", "same shape"),
    // --- probes
    Case("duplicate probe", STATIC, &[("probes[2].name", Some("\"tip\""))], "probes[2].name", "\"tip\"", "already used"),
    Case("non-finite probe", STATIC, &[("probes[2].point", Some("[inf, 0.0]"))], "probes[2].point", "inf", "must be finite"),
    Case("zero tolerance", STATIC, &[("probes[2].tolerance", Some("0.0"))], "probes[2].tolerance", "0", "finite positive number [m]"),
    Case("probe off the mesh", STATIC, &[("probes[2].point", Some("[0.4, 0.05]"))], "probes[2].point", "[0.4, 0.05]", "must lie within"),
    // --- supports
    Case("bad support name", STATIC, &[("supports[0].name", Some("\"a,b\""))], "supports[0].name", "\"a,b\"", "only letters"),
    Case("support at and point", STATIC, &[("supports[0].point", Some("[0.0, 0.0]"))], "supports[0].point", "root", "either `at`"),
    Case("support without location", STATIC, &[("supports[0].at", None)], "supports[0].at", "(missing)", "give `at`"),
    Case("support at unknown probe", STATIC, &[("supports[0].at", Some("\"nowhere\""))], "supports[0].at", "nowhere", "must name a probe"),
    Case("support point off the mesh", STATIC, &[("supports[0].at", None), ("supports[0].point", Some("[0.0, 0.1]"))], "supports[0].point", "[0, 0.1]", "must lie within"),
    Case("support kind and fix", STATIC, &[("supports[0].fix", Some("[\"x\"]"))], "supports[0].fix", "x", "either `kind` or `fix`"),
    Case("support without kind", STATIC, &[("supports[0].kind", None)], "supports[0].kind", "(missing)", "give `kind`"),
    Case("empty fix", STATIC, &[("supports[0].kind", None), ("supports[0].fix", Some("[]"))], "supports[0].fix", "[]", "at least one of x, y, rotation"),
    Case("repeated fix", STATIC, &[("supports[0].kind", None), ("supports[0].fix", Some("[\"x\", \"x\"]"))], "supports[0].fix", "\"x\", \"x\"", "must not repeat"),
    Case("normal without roller", STATIC, &[("supports[0].normal", Some("\"x\""))], "supports[0].normal", "x", "only a `roller`"),
    Case("rotation normal", STATIC, &[("supports[0].kind", Some("\"roller\"")), ("supports[0].normal", Some("\"rotation\""))], "supports[0].normal", "rotation", "must be x or y"),
    Case("no support at all", STATIC, &[("supports", Some("[]")), ("prescribed", None)], "supports", "0 held dof(s)", "translate and rotate freely: nothing holds it"),
    Case("pinned only: free rotation", STATIC, &[("supports[0].kind", Some("\"pinned\"")), ("prescribed", None)], "supports", "2 held dof(s)", "can rotate about"),
    Case("x held twice: free y", STATIC, &[("supports[0].kind", None), ("supports[0].fix", Some("[\"x\", \"rotation\"]"))], "supports", "3 held dof(s)", "can translate along (0.000, 1.000)"),
    Case("dof fixed twice", STATIC, &[("supports[1]", Some("{ at = \"root\", fix = [\"y\"] }"))], "supports[1]", "y", "already constrained by `supports[0]`"),
    // --- prescribed motions
    Case("non-finite value", STATIC, &[("prescribed[0].value", Some("nan"))], "prescribed[0].value", "NaN", "must be finite"),
    Case("value and velocity", STATIC, &[("prescribed[0].velocity", Some("1.0"))], "prescribed[0].velocity", "1", "either `value` or `velocity`"),
    Case("neither value nor velocity", STATIC, &[("prescribed[0].value", None)], "prescribed[0].value", "(missing)", "give `value`"),
    Case("value with a ramp", STATIC, &[("prescribed[0].ramp_time", Some("1.0"))], "prescribed[0].ramp_time", "1", "only a `velocity` motion has a ramp"),
    Case("velocity in statics", STATIC, &[("prescribed[0].value", None), ("prescribed[0].velocity", Some("1.0")), ("prescribed[0].ramp_time", Some("1.0"))], "prescribed[0].velocity", "1", "needs a dynamic analysis"),
    Case("zero velocity", DYNAMIC, &[("prescribed[0].velocity", Some("0.0"))], "prescribed[0].velocity", "0", "finite and non-zero"),
    Case("two ramps", DYNAMIC, &[("prescribed[0].ramp_time", Some("0.1"))], "prescribed[0].ramp_distance", "0.01", "either `ramp_time` or `ramp_distance`"),
    Case("no ramp", DYNAMIC, &[("prescribed[0].ramp_distance", None)], "prescribed[0].ramp_time", "(missing)", "needs `ramp_time`"),
    Case("negative ramp time", DYNAMIC, &[("prescribed[0].ramp_distance", None), ("prescribed[0].ramp_time", Some("-1.0"))], "prescribed[0].ramp_time", "-1", ">= 0 [s]"),
    Case("zero ramp distance", DYNAMIC, &[("prescribed[0].ramp_distance", Some("0.0"))], "prescribed[0].ramp_distance", "0", "finite positive number [m]"),
    Case("motion named like a support", STATIC, &[("prescribed[0].name", Some("\"clamp\""))], "prescribed[0].name", "\"clamp\"", "already used"),
    Case("motion on a clamped dof", STATIC, &[("prescribed[0].at", Some("\"root\""))], "prescribed[0]", "x", "already constrained by `supports[0]`"),
    // --- loads
    Case("load without location", STATIC, &[("loads[0].at", None)], "loads[0].at", "(missing)", "give `at`"),
    Case("non-finite force", STATIC, &[("loads[0].force", Some("[nan, 1.0]"))], "loads[0].force", "NaN", "must be finite [N]"),
    Case("infinite moment", STATIC, &[("loads[0].moment", Some("inf"))], "loads[0].moment", "inf", "must be finite [N m]"),
    Case("zero load", STATIC, &[("loads[0].force", Some("[0.0, 0.0]"))], "loads[0].force", "[0, 0]", "non-zero"),
    Case("release in statics", STATIC, &[("loads[0].until", Some("0.0"))], "loads[0].until", "0", "only a dynamic analysis"),
    Case("negative release time", DYNAMIC, &[("loads[0].until", Some("-1.0"))], "loads[0].until", "-1", ">= 0 [s]"),
    // --- effects
    Case("inertia in statics", STATIC, &[("effects.inertia", Some("true"))], "effects.inertia", "true", "only in a dynamic analysis"),
    Case("dynamics without inertia", DYNAMIC, &[("effects.inertia", Some("false"))], "effects.inertia", "false", "needs `inertia = true`"),
    Case("damping in statics", STATIC, &[("effects.damping", Some("{ c_s = 1.0 }"))], "effects.damping", "(given)", "only in a dynamic analysis"),
    Case("ratio with c_s", DYNAMIC, &[("effects.damping.ratio", Some("0.05"))], "effects.damping.c_s", "1e-4", "either `ratio`"),
    Case("ratio above 1", DYNAMIC, &[("effects.damping", Some("{ ratio = 1.5 }"))], "effects.damping.ratio", "1.5", "(0, 1)"),
    Case("mode 0", DYNAMIC, &[("effects.damping", Some("{ ratio = 0.05, mode = 0 }"))], "effects.damping.mode", "0", "numbered from 1"),
    Case("mode without ratio", DYNAMIC, &[("effects.damping.mode", Some("2"))], "effects.damping.mode", "2", "only with `ratio`"),
    Case("without_adhesion without ratio", DYNAMIC, &[("effects.damping.without_adhesion", Some("true"))], "effects.damping.without_adhesion", "true", "only with `ratio`"),
    Case("empty damping", DYNAMIC, &[("effects.damping", Some("{}"))], "effects.damping", "{}", "give `c_s`"),
    Case("negative c_s", DYNAMIC, &[("effects.damping.c_s", Some("-1.0"))], "effects.damping.c_s", "-1", ">= 0 [s]"),
    Case("negative c_m", DYNAMIC, &[("effects.damping.c_m", Some("-1.0"))], "effects.damping.c_m", "-1", ">= 0 [1/s]"),
    Case("mode beyond the model", DYNAMIC, &[("effects.damping", Some("{ ratio = 0.05, mode = 1000 }"))], "effects.damping.mode", "1000", "free modes"),
    Case("no adhesive segment", ADHESION, &[("effects.adhesion.segments", Some("[]"))], "effects.adhesion.segments", "[]", "at least one segment"),
    Case("unknown adhesive segment", ADHESION, &[("effects.adhesion.segments", Some("[\"toe\"]"))], "effects.adhesion.segments[0]", "toe", "must name a segment"),
    Case("adhesive segment twice", ADHESION, &[("effects.adhesion.segments", Some("[\"pad\", \"pad\"]"))], "effects.adhesion.segments[1]", "pad", "listed twice"),
    Case("non-finite substrate", ADHESION, &[("effects.adhesion.substrate_height", Some("nan"))], "effects.adhesion.substrate_height", "NaN", "must be finite"),
    Case("substrate through the pad", ADHESION, &[("effects.adhesion.substrate_height", Some("8e-9"))], "effects.adhesion.substrate_height", "8e-9", "below every adhesive section"),
    Case("zero Hamaker constant", ADHESION, &[("effects.adhesion.hamaker", Some("0.0"))], "effects.adhesion.hamaker", "0", "[J]"),
    Case("negative r0", ADHESION, &[("effects.adhesion.r0", Some("-1e-9"))], "effects.adhesion.r0", "-1e-9", "[m]"),
    Case("zero cutoff", ADHESION, &[("effects.adhesion.cutoff", Some("0.0"))], "effects.adhesion.cutoff", "0", "must be positive"),
    Case("zero Gauss points", ADHESION, &[("effects.adhesion.quadrature", Some("{ gauss = { points = 0 } }"))], "effects.adhesion.quadrature.gauss.points", "0", "1..=64"),
    Case("zero gap ratio", ADHESION, &[("effects.adhesion.quadrature", Some("{ adaptive = { points = 8, gap_ratio = 0.0, max_subintervals = 4 } }"))], "effects.adhesion.quadrature.adaptive.gap_ratio", "0", "finite positive"),
    Case("zero sub-intervals", ADHESION, &[("effects.adhesion.quadrature", Some("{ adaptive = { points = 8, gap_ratio = 1.0, max_subintervals = 0 } }"))], "effects.adhesion.quadrature.adaptive.max_subintervals", "0", "at least 1"),
    // --- static analysis
    Case("zero steps", STATIC, &[("analysis.steps", Some("0"))], "analysis.steps", "0", "at least 1"),
    Case("min increment above 1", STATIC, &[("analysis.min_increment", Some("2.0"))], "analysis.min_increment", "2", "(0, 1]"),
    Case("zero Newton iterations", STATIC, &[("analysis.newton.max_iterations", Some("0"))], "analysis.newton.max_iterations", "0", "at least 1"),
    Case("zero rel_tol", STATIC, &[("analysis.newton.rel_tol", Some("0.0"))], "analysis.newton.rel_tol", "0", "finite positive"),
    Case("zero force floor", STATIC, &[("analysis.newton.force_floor", Some("0.0"))], "analysis.newton.force_floor", "0", "[N]"),
    Case("negative increment_tol", STATIC, &[("analysis.newton.increment_tol", Some("-1.0"))], "analysis.newton.increment_tol", "-1", ">= 0"),
    Case("zero max_increment", STATIC, &[("analysis.newton.max_increment", Some("0.0"))], "analysis.newton.max_increment", "0", "[m]"),
    // --- modal analysis
    Case("zero modes", MODAL, &[("analysis.modes", Some("0"))], "analysis.modes", "0", "at least 1"),
    Case("modal equilibrium steps", MODAL, &[("analysis.equilibrium", Some("{ steps = 0 }"))], "analysis.equilibrium.steps", "0", "at least 1"),
    // --- dynamic analysis
    Case("beta 0", DYNAMIC, &[("analysis.integrator", Some("{ kind = \"newmark\", beta = 0.0, gamma = 0.5 }"))], "analysis.integrator.beta", "0", "positive"),
    Case("gamma below 1/2", DYNAMIC, &[("analysis.integrator", Some("{ kind = \"newmark\", beta = 0.25, gamma = 0.4 }"))], "analysis.integrator.gamma", "0.4", ">= 1/2"),
    Case("rho_inf above 1", DYNAMIC, &[("analysis.integrator", Some("{ kind = \"generalized_alpha\", rho_inf = 2.0 }"))], "analysis.integrator.rho_inf", "2", "[0, 1]"),
    Case("zero dt", DYNAMIC, &[("analysis.dt", Some("0.0"))], "analysis.dt", "0", "finite positive number [s]"),
    Case("dt_max below dt", DYNAMIC, &[("analysis.dt_max", Some("1e-4"))], "analysis.dt_max", "1e-4", ">= dt"),
    Case("dt_min above dt", DYNAMIC, &[("analysis.dt_min", Some("1.0"))], "analysis.dt_min", "1", "(0, dt"),
    Case("growth below 1", DYNAMIC, &[("analysis.growth", Some("0.5"))], "analysis.growth", "0.5", ">= 1"),
    Case("zero displacement_tol", DYNAMIC, &[("analysis.displacement_tol", Some("0.0"))], "analysis.displacement_tol", "0", "[m]"),
    Case("wall clearance 1", DYNAMIC, &[("analysis.min_wall_clearance", Some("1.0"))], "analysis.min_wall_clearance", "1", "[0, 1)"),
    Case("negative wall clearance", DYNAMIC, &[("analysis.min_wall_clearance", Some("-0.1"))], "analysis.min_wall_clearance", "-0.1", "[0, 1)"),
    Case("zero energy gain", DYNAMIC, &[("analysis.max_energy_gain", Some("0.0"))], "analysis.max_energy_gain", "0", "finite positive"),
    Case("zero max_steps", DYNAMIC, &[("analysis.max_steps", Some("0"))], "analysis.max_steps", "0", ">= 1"),
    Case("end time and displacement", DYNAMIC, &[("analysis.end_time", Some("1.0"))], "analysis.end_displacement", "tip", "either `end_time` or `end_displacement`"),
    Case("no end", DYNAMIC, &[("analysis.end_displacement", None)], "analysis.end_time", "(missing)", "needs `end_time`"),
    Case("zero end time", DYNAMIC, &[("analysis.end_displacement", None), ("analysis.end_time", Some("0.0"))], "analysis.end_time", "0", "[s]"),
    Case("end at unknown probe", DYNAMIC, &[("analysis.end_displacement.probe", Some("\"toe\""))], "analysis.end_displacement.probe", "toe", "must name a probe"),
    Case("end at undriven probe", DYNAMIC, &[("analysis.end_displacement.probe", Some("\"root\""))], "analysis.end_displacement.probe", "root", "exactly one `velocity` motion (found 0)"),
    Case("end against the velocity", DYNAMIC, &[("analysis.end_displacement.value", Some("-0.01"))], "analysis.end_displacement.value", "-0.01", "sign of the velocity"),
    Case("two output settings", DYNAMIC, &[("analysis.output_count", Some("3")), ("analysis.output_interval", Some("0.1"))], "analysis.output_interval", "0.1", "either `output_count` or `output_interval`"),
    Case("zero outputs", DYNAMIC, &[("analysis.output_count", Some("0"))], "analysis.output_count", "0", "at least 1"),
    Case("zero output interval", DYNAMIC, &[("analysis.output_interval", Some("0.0"))], "analysis.output_interval", "0", "[s]"),
    Case("output displacements and count", DYNAMIC, &[("analysis.output_count", Some("3")), ("analysis.output_displacements", Some("[0.005]"))], "analysis.output_displacements", "[0.005]", "either `output_count` or `output_displacements`"),
    Case("output displacements without an end displacement", DYNAMIC, &[("analysis.end_displacement", None), ("analysis.end_time", Some("1.0")), ("analysis.output_displacements", Some("[0.005]"))], "analysis.output_displacements", "[0.005]", "needs `end_displacement`"),
    Case("no output displacements", DYNAMIC, &[("analysis.output_displacements", Some("[]"))], "analysis.output_displacements", "[]", "at least one"),
    Case("output displacement beyond the end", DYNAMIC, &[("analysis.output_displacements", Some("[0.005, 0.02]"))], "analysis.output_displacements[1]", "0.02", "not beyond the end"),
    Case("output displacements not growing", DYNAMIC, &[("analysis.output_displacements", Some("[0.005, 0.004]"))], "analysis.output_displacements[1]", "0.004", "larger in size"),
    Case("output displacement against the velocity", DYNAMIC, &[("analysis.output_displacements", Some("[-0.005]"))], "analysis.output_displacements[0]", "-0.005", "sign of the end value"),
    Case("equilibrium min_increment", DYNAMIC, &[("analysis.equilibrium", Some("{ min_increment = 0.0 }"))], "analysis.equilibrium.min_increment", "0", "(0, 1]"),
    Case("dynamic Newton tolerance", DYNAMIC, &[("analysis.newton", Some("{ rel_tol = -1.0 }"))], "analysis.newton.rel_tol", "-1", "finite positive"),
];

/// Goal: every rule of the scene format reports the field path, its value and the rule.
/// Setup: four small valid base scenes (static, dynamic, adhesion, modal), each case breaking one
/// rule by editing the parsed base and re-serialising it.
/// Reference: the rule texts in `src/scene/validate.rs` and `build.rs`, the parser's messages.
/// Tolerance: exact field path; value and rule by substring.
#[test]
fn every_rule_names_field_value_and_rule() {
    // The bases are valid: every case fails because of its edit alone.
    for base in [STATIC, DYNAMIC, ADHESION, MODAL] {
        let s = Scene::from_toml_str(base).unwrap_or_else(|e| panic!("{e}"));
        s.validate().unwrap_or_else(|e| panic!("{e}"));
    }
    // Validation (and the build, which damping from a mode needs) must refuse the scene.
    assert_cases_refused(CASES, |text| {
        Scene::from_toml_str(text).and_then(|s| s.validate().and_then(|_| s.build().map(|_| ())))
    });
}

/// Goal: the message users see names the field, the value and the rule, with the source line.
/// Setup: a wrong type in the middle of the static base, as written by hand (not re-serialised).
/// Reference: the `Error::InvalidInput` display format. Tolerance: exact substrings.
#[test]
fn parse_error_message_has_field_value_rule_and_line() {
    let text = STATIC.replace("elements = 4", "elements = \"four\"");
    let msg = Scene::from_toml_str(&text).unwrap_err().to_string();
    assert!(msg.contains("`segments[0].elements` = \"four\""), "{msg}");
    assert!(msg.contains("invalid type"), "{msg}");
    let line = STATIC
        .lines()
        .position(|l| l.contains("elements = 4"))
        .unwrap()
        + 1;
    assert!(msg.contains(&format!("(line {line})")), "{msg}");
}

/// Goal: the model holds exactly the effects the scene asks for (the scene decides what is simulated).
/// Setup: the static, dynamic, modal and adhesion bases, built.
/// Reference: the effect names; and the residual of the static model does not depend on the
/// acceleration (no mass is assembled). Tolerance: exact (names; bitwise-equal residuals).
#[test]
fn build_assembles_only_what_was_asked() {
    let names = |text: &str| {
        Scene::from_toml_str(text)
            .unwrap()
            .build()
            .unwrap()
            .effect_names
    };
    assert_eq!(names(STATIC), ["elastic_rod", "dead_load"]);
    assert_eq!(names(MODAL), ["elastic_rod"]);
    assert_eq!(names(ADHESION), ["elastic_rod", "adhesion_line_load"]);
    assert_eq!(
        names(DYNAMIC),
        [
            "elastic_rod",
            "released_load",
            "inertia",
            "rayleigh_damping"
        ]
    );
    let no_damping = edited(DYNAMIC, &[("effects.damping", None)]);
    assert_eq!(
        names(&no_damping),
        ["elastic_rod", "released_load", "inertia"]
    );

    // No mass in a static model: the residual is blind to accelerations and velocities.
    let built = Scene::from_toml_str(STATIC).unwrap().build().unwrap();
    let n = built.model.n_dofs();
    let u: Vec<f64> = (0..n).map(|i| 1e-4 * (i as f64).sin()).collect();
    let big: Vec<f64> = vec![1e6; n];
    let zero = vec![0.0; n];
    let residual = |v: &[f64], a: &[f64]| {
        let s = cgcm::model::State {
            u: &u,
            v,
            a,
            time: 0.0,
            load_factor: 1.0,
            c_v: 0.0,
            c_a: 0.0,
        };
        let mut r = vec![0.0; n];
        built.model.assemble(&s, &mut r, None).unwrap();
        r
    };
    assert_eq!(residual(&zero, &zero), residual(&big, &big));
}

/// Goal: a damping ratio becomes c_s = 2 zeta / omega_1, c_m = 0 (paper Sec. 5).
/// Setup: the dynamic base with `ratio = 0.05`; omega_1 from the modal analysis of the same
/// structure (the modal base has the same beam but 8 elements, so the dynamic base is rebuilt
/// with 8 elements). Reference: the modal scene's omega_1. Tolerance: 1e-12 relative (the same
/// eigenproblem solved twice).
#[test]
fn damping_ratio_sets_c_s_from_the_first_mode() {
    let text = edited(
        DYNAMIC,
        &[
            ("effects.damping", Some("{ ratio = 0.05 }")),
            ("segments[0].elements", Some("8")),
            ("segments[0].order", Some("1")),
        ],
    );
    let built = Scene::from_toml_str(&text).unwrap().build().unwrap();
    let (c_m, c_s) = built.damping.unwrap();
    let omega = built.damping_omega.unwrap();
    assert_eq!(c_m, 0.0);
    assert!((c_s - 2.0 * 0.05 / omega).abs() <= 1e-15 * c_s);
    // The same clamped beam, modal analysis (MODAL has no tip constraint: pin the tip in y too).
    let modal = edited(
        MODAL,
        &[
            ("segments[0].order", Some("1")),
            ("probes[1]", Some("{ name = \"tip\", point = [1.0, 0.0] }")),
            ("supports[1]", Some("{ at = \"tip\", fix = [\"y\"] }")),
        ],
    );
    let mut m = Scene::from_toml_str(&modal).unwrap().build().unwrap();
    let h = run(&mut m).unwrap();
    assert!(
        (h.omega[0] - omega).abs() <= 1e-12 * omega,
        "{} vs {omega}",
        h.omega[0]
    );
}

/// Goal: the resolved scene states every default and reads back to itself.
/// Setup: the dynamic base (most defaults). Reference: the defaults documented on the fields.
/// Tolerance: exact equality after a round trip.
#[test]
fn resolved_scene_fills_defaults_and_round_trips() {
    let s = Scene::from_toml_str(DYNAMIC).unwrap();
    let r = s.resolved();
    assert_eq!(r.segments[0].order, Some(2));
    assert_eq!(r.segments[0].section.end, Some(r.segments[0].section.start));
    assert_eq!(r.supports[0].name.as_deref(), Some("support0"));
    let Analysis::Dynamic(d) = &r.analysis else {
        panic!("dynamic")
    };
    assert_eq!(d.dt_max, Some(1e-3));
    assert_eq!(d.output_count, Some(cgcm::scene::DEFAULT_OUTPUT_COUNT));
    assert!(d.integrator.is_some());
    let text = s.resolved_toml().unwrap();
    let back = Scene::from_toml_str(&text).unwrap_or_else(|e| panic!("{e}\n{text}"));
    assert_eq!(back, r);
    back.validate().unwrap();
}

/// Goal: the shipped elastica scene reproduces the tip-loaded cantilever elastica.
/// Setup: `reproduce/scenes/elastica.toml`: L = 10 m, EI = 1 N m^2, tip load P = 0.05 N down
/// (k = PL^2/EI = 5), L/h = 1000, 40 quadratic elements, 10 load steps.
/// Reference: docs/physics.md Sec. 4 table, k = 5: u/L = 0.38763, w/L = 0.71379, rotation 1.21537.
/// Tolerance: 2e-3 absolute on u/L, w/L and the rotation: the table has 5 digits, and at
/// L/h = 1000 the extensible, shear-flexible rod differs from the inextensible elastica by
/// O(P/EA, P/kGA) ~ 1e-6, and discretisation with 40 quadratic elements is smaller still (total measured <= 2e-6).
#[test]
fn elastica_scene_matches_the_reference_table() {
    let mut built = shipped("elastica.toml").build().unwrap();
    let h = run(&mut built).unwrap();
    let [ux, uy, rot] = h.final_probe("tip").unwrap();
    let l = 10.0;
    let (u, w, r) = (-ux / l, -uy / l, -rot);
    assert!((u - 0.38763).abs() < 2e-3, "u/L = {u}");
    assert!((w - 0.71379).abs() < 2e-3, "w/L = {w}");
    assert!((r - 1.21537).abs() < 2e-3, "rotation = {r}");
    // The clamp carries the load: R_y = +P (force on the structure), M = P (L - u) about the root.
    let last = h.last().unwrap();
    let col = |c: &str| last.reactions[h.reaction_columns.iter().position(|x| x == c).unwrap()];
    assert!((col("clamp.R_y") - 0.05).abs() < 1e-10);
    assert!((col("clamp.M") - 0.05 * (l + ux)).abs() < 1e-8);
    assert_eq!(h.steps[0].load_factor, 0.0);
    assert_eq!(h.last().unwrap().load_factor, 1.0);
}

/// Goal: a failed run returns the structured error and the steps accepted before it.
/// Setup: [`FAILING_ARCH`] (tests/support). Reference: `Error::StepTooSmall` names the failing step (one past
/// the last accepted) and the load factor reached, which is the last recorded one.
/// Tolerance: exact (counts and the recorded load factor).
#[test]
fn failed_run_keeps_the_history() {
    let mut built = Scene::from_toml_str(FAILING_ARCH).unwrap().build().unwrap();
    let f = run(&mut built).unwrap_err();
    match f.error {
        Error::StepTooSmall {
            step, load_factor, ..
        } => {
            assert_eq!(step, f.history.steps.len());
            assert_eq!(load_factor, f.history.last().unwrap().load_factor);
        }
        other => panic!("unexpected error {other}"),
    }
    assert_eq!(f.history.steps[0].step, 0);
    assert!(
        f.history.steps.len() >= 3,
        "accepted steps kept: {}",
        f.history.steps.len()
    );
    let msg = f.to_string();
    assert!(msg.contains("last accepted: step"), "{msg}");
    // Why the last attempt failed, and no time in a static message (it is always 0).
    assert!(
        msg.contains("the last attempt: Newton did not converge"),
        "{msg}"
    );
    assert!(!msg.contains("t = "), "{msg}");
}

fn shipped(name: &str) -> Scene {
    Scene::from_toml_str(&std::fs::read_to_string(shipped_path(name)).unwrap()).unwrap()
}

/// Goal: the shipped roll-up scene closes the cantilever into a circle.
/// Setup: `reproduce/scenes/rollup.toml`: L = 1 m, end moment M = 2 pi EI / L, 32 quadratic
/// elements, 20 load steps. Reference: docs/physics.md Sec. 4: curvature M/EI, so the tip returns to
/// the root (u_x = -L, u_y = 0) with rotation 2 pi. Tolerance: 1e-6 L and 1e-9 rad: the rod
/// element represents a constant-curvature arc with N = Q = 0 to round-off in its reduced
/// integration (measured: u_y ~ 1e-15 m); the axial strain is zero because N = 0.
#[test]
fn rollup_scene_closes_the_circle() {
    let mut built = shipped("rollup.toml").build().unwrap();
    let [ux, uy, rot] = run(&mut built).unwrap().final_probe("tip").unwrap();
    assert!((ux + 1.0).abs() < 1e-6, "u_x = {ux}");
    assert!(uy.abs() < 1e-6, "u_y = {uy}");
    assert!(
        (rot - 2.0 * std::f64::consts::PI).abs() < 1e-9,
        "rotation = {rot}"
    );
}

/// Goal: the shipped pluck scene's damping is set from its first mode as its description says.
/// Setup: `reproduce/scenes/pluck.toml` (L = 1 m, 10 mm square steel section, 16 quadratic
/// elements, `ratio = 0.01` of mode 1). Reference: omega_1 = 3.516015 sqrt(EI/(rho A L^4)) =
/// 3.516015 h sqrt(E/(12 rho)) / L^2 (docs/physics.md Sec. 4). Tolerance: 1e-3 relative: rotary
/// inertia and shear lower omega_1 by O((h/L)^2) = O(1e-4) at L/h = 100.
#[test]
fn pluck_scene_damping_from_mode_one() {
    let built = shipped("pluck.toml").build().unwrap();
    let omega = built.damping_omega.unwrap();
    let expected = 3.516015 * 0.01 * (200e9f64 / (12.0 * 7850.0)).sqrt();
    assert!(
        (omega / expected - 1.0).abs() < 1e-3,
        "{omega} vs {expected}"
    );
    assert_eq!(built.damping, Some((0.0, 2.0 * 0.01 / omega)));
}

/// A small valid continuum scene: a sphere on a rigid flat, every optional key left out but the
/// neighbour and formulation.
const CONTINUUM: &str = r#"
title = "base continuum"

[continuum]
shape = "sphere"
radius = 10e-9
young = 200e9
poisson = 0.2
mesh_size = 0.25e-9
depth = 5e-9
neighbour = "rigid_flat"
formulation = "body_force"

[continuum.path]
push = 0.3e-9
pull = 2e-9
step = 0.1e-9
"#;

/// The same with the equal deformable body as neighbour.
const CONTINUUM_PAIR: &str = r#"
title = "base continuum pair"

[continuum]
shape = "sphere"
radius = 10e-9
young = 200e9
poisson = 0.2
mesh_size = 0.25e-9
depth = 5e-9
neighbour = "equal_body"

[continuum.path]
push = 0.3e-9
pull = 2e-9
step = 0.1e-9
"#;

#[rustfmt::skip]
const CONTINUUM_CASES: &[Case] = &[
    // --- mutual exclusion with the rod sections, parsing
    Case("segments beside continuum", CONTINUUM, &[("segments", Some("[]"))], "segments", "(given)", "mutually exclusive"),
    Case("analysis beside continuum", CONTINUUM, &[("analysis", Some("{ kind = \"static\" }"))], "analysis", "(given)", "mutually exclusive"),
    Case("continuum in a rod scene", STATIC, &[("continuum", Some("{ shape = \"sphere\" }"))], "segments", "(given)", "mutually exclusive"),
    Case("unknown continuum key", CONTINUUM, &[("continuum.colour", Some("\"red\""))], "continuum.colour", "colour", "unknown field"),
    Case("unknown top-level key", CONTINUUM, &[("colour", Some("\"red\""))], "colour", "colour", "unknown field"),
    Case("unknown shape", CONTINUUM, &[("continuum.shape", Some("\"cube\""))], "continuum.shape", "cube", "unknown variant"),
    Case("unknown neighbour", CONTINUUM, &[("continuum.neighbour", Some("\"rigid_sphere\""))], "continuum.neighbour", "rigid_sphere", "unknown variant"),
    Case("unknown formulation", CONTINUUM, &[("continuum.formulation", Some("\"volume\""))], "continuum.formulation", "volume", "unknown variant"),
    Case("unknown density", CONTINUUM, &[("continuum.formulation", Some("\"surface\"")), ("continuum.density", Some("\"half\""))], "continuum.density", "half", "unknown variant"),
    Case("missing radius", CONTINUUM, &[("continuum.radius", None)], "continuum.radius", "(missing)", "missing field"),
    Case("missing path", CONTINUUM, &[("continuum.path", None)], "continuum.path", "(missing)", "missing field"),
    Case("missing step", CONTINUUM, &[("continuum.path.step", None)], "continuum.path.step", "(missing)", "missing field"),
    Case("unknown path key", CONTINUUM, &[("continuum.path.speed", Some("1.0"))], "continuum.path.speed", "speed", "unknown field"),
    // --- values
    Case("empty continuum title", CONTINUUM, &[("title", Some("\"\""))], "title", "\"\"", "must not be empty"),
    Case("zero radius", CONTINUUM, &[("continuum.radius", Some("0.0"))], "continuum.radius", "0", "finite positive number [m]"),
    Case("negative young", CONTINUUM, &[("continuum.young", Some("-1.0"))], "continuum.young", "-1", "finite positive number [Pa]"),
    Case("poisson 0.5", CONTINUUM, &[("continuum.poisson", Some("0.5"))], "continuum.poisson", "0.5", "(-1, 0.5)"),
    Case("order 3", CONTINUUM, &[("continuum.order", Some("3"))], "continuum.order", "3", "1 (Q4) or 2 (Q9)"),
    Case("zero Hamaker constant", CONTINUUM, &[("continuum.hamaker", Some("0.0"))], "continuum.hamaker", "0", "[J]"),
    Case("negative r0", CONTINUUM, &[("continuum.r0", Some("-1e-9"))], "continuum.r0", "-1e-9", "[m]"),
    Case("zero mesh size", CONTINUUM, &[("continuum.mesh_size", Some("0.0"))], "continuum.mesh_size", "0", "finite positive number [m]"),
    Case("psi_max beyond pi/2", CONTINUUM, &[("continuum.psi_max", Some("2.0"))], "continuum.psi_max", "2", "(0, pi/2]"),
    Case("negative fine extent", CONTINUUM, &[("continuum.fine_extent", Some("-1e-9"))], "continuum.fine_extent", "-1e-9", "finite positive number [m]"),
    Case("fine extent below mesh size", CONTINUUM, &[("continuum.fine_extent", Some("0.1e-9"))], "continuum.fine_extent", "1e-10", "at least mesh_size"),
    Case("fine extent beyond the cap", CONTINUUM, &[("continuum.fine_extent", Some("20e-9"))], "continuum.fine_extent", "2e-8", "below the cap's arc"),
    Case("default fine extent beyond the cap", CONTINUUM, &[("continuum.psi_max", Some("0.5"))], "continuum.fine_extent", "6.32455", "psi_max R (5e-9 m) (this is the default"),
    Case("zero depth", CONTINUUM, &[("continuum.depth", Some("0.0"))], "continuum.depth", "0", "finite positive number [m]"),
    Case("depth within four layers", CONTINUUM, &[("continuum.depth", Some("1e-9"))], "continuum.depth", "1e-9", "four fine layers"),
    Case("depth beyond the radius", CONTINUUM, &[("continuum.depth", Some("10e-9"))], "continuum.depth", "1e-8", "below the radius"),
    Case("mesh too fine", CONTINUUM, &[("continuum.mesh_size", Some("1e-15")), ("continuum.fine_extent", Some("2e-9")), ("continuum.depth", Some("5e-9"))], "continuum.mesh_size", "1e-15", "at most 2e5 ("),
    Case("uniform mesh too fine", CONTINUUM, &[("continuum.radius", Some("1e-3")), ("continuum.depth", Some("1e-4")), ("continuum.growth", Some("1.0"))], "continuum.mesh_size", "2.5e-10", "at most 2e5 ("),
    Case("too many path steps", CONTINUUM, &[("continuum.path.step", Some("1e-20"))], "continuum.path.step", "1e-20", "at most 1e5"),
    Case("growth below 1", CONTINUUM, &[("continuum.growth", Some("0.5"))], "continuum.growth", "0.5", "[1, 3]"),
    Case("density with body force", CONTINUUM, &[("continuum.density", Some("\"full\""))], "continuum.density", "full", "only the `surface` formulation"),
    Case("surface against an equal body", CONTINUUM_PAIR, &[("continuum.formulation", Some("\"surface\""))], "continuum.formulation", "surface", "`body_force` only"),
    Case("zero cutoff", CONTINUUM, &[("continuum.cutoff", Some("0.0"))], "continuum.cutoff", "0", "finite positive number [m]"),
    Case("cutoff inside g0", CONTINUUM, &[("continuum.cutoff", Some("0.1e-9"))], "continuum.cutoff", "1e-10", "zero-traction gap"),
    Case("zero Gauss points", CONTINUUM, &[("continuum.gauss", Some("0"))], "continuum.gauss", "0", "1..=64"),
    Case("65 Gauss points", CONTINUUM, &[("continuum.gauss", Some("65"))], "continuum.gauss", "65", "1..=64"),
    Case("pairing radius on a flat", CONTINUUM, &[("continuum.pairing_radius", Some("6e-9"))], "continuum.pairing_radius", "6e-9", "only the `equal_body`"),
    Case("pairing radius below cutoff", CONTINUUM_PAIR, &[("continuum.pairing_radius", Some("1e-9"))], "continuum.pairing_radius", "1e-9", "at least the cutoff"),
    Case("zero continuation fraction", CONTINUUM, &[("continuum.continuation", Some("[0.0, 1.0]"))], "continuum.continuation[0]", "0", "finite positive"),
    Case("descending continuation", CONTINUUM, &[("continuum.continuation", Some("[0.5, 0.2, 1.0]"))], "continuum.continuation", "[0.5, 0.2, 1.0]", "ascend and end at 1"),
    Case("continuation short of 1", CONTINUUM, &[("continuum.continuation", Some("[0.5, 0.9]"))], "continuum.continuation", "[0.5, 0.9]", "ascend and end at 1"),
    Case("negative push", CONTINUUM, &[("continuum.path.push", Some("-1e-9"))], "continuum.path.push", "-1e-9", ">= 0 [m]"),
    Case("zero pull", CONTINUUM, &[("continuum.path.pull", Some("0.0"))], "continuum.path.pull", "0", "finite positive number [m]"),
    Case("zero step", CONTINUUM, &[("continuum.path.step", Some("0.0"))], "continuum.path.step", "0", "finite positive number [m]"),
    Case("step beyond the path", CONTINUUM, &[("continuum.path.step", Some("3e-9"))], "continuum.path.step", "3e-9", "at most push + pull"),
];

/// Goal: every rule of the continuum scene format reports the field path, its value and the rule,
/// and a `[continuum]` table is refused beside the rod sections.
/// Setup: two small valid bases (a sphere on a flat and an equal pair), each case breaking one
/// rule; parsed with `SceneDocument::from_toml_str`, then validated and built.
/// Reference: the rule texts in `src/scene/continuum.rs`. Tolerance: exact field path; value and
/// rule by substring.
#[test]
fn every_continuum_rule_names_field_value_and_rule() {
    use cgcm::scene::SceneDocument;
    let check = |text: &str| -> cgcm::Result<()> {
        match SceneDocument::from_toml_str(text)? {
            SceneDocument::Continuum(c) => c.validate().and_then(|_| c.build().map(|_| ())),
            SceneDocument::Rod(s) => s.validate().and_then(|_| s.build().map(|_| ())),
            SceneDocument::Rod3d(r) => r.validate(),
        }
    };
    for base in [CONTINUUM, CONTINUUM_PAIR] {
        check(base).unwrap_or_else(|e| panic!("{e}"));
        assert!(matches!(
            SceneDocument::from_toml_str(base).unwrap(),
            SceneDocument::Continuum(_)
        ));
    }
    assert_cases_refused(CONTINUUM_CASES, check);
}

/// Goal: the continuum scene maps onto the library's `SphereOnFlat` field by field, with the
/// documented defaults, and its resolved form round-trips.
/// Setup: the continuum base with every optional key left out but neighbour and formulation.
/// Reference: the defaults documented on `ContinuumSpec` (order 1, psi_max 1, growth 1.2, the
/// paper's law, cutoff 12.5 r0 = 5 nm, 8 Gauss points; fine extent max(1.5 a0, sqrt(4 R nm)) with
/// the JKR zero-load radius a0 = (9 pi w R^2 / (2 E*))^(1/3)). Tolerance: exact (1e-12 relative
/// on the computed fine extent).
#[test]
fn continuum_scene_maps_onto_sphere_on_flat() {
    use cgcm::continuum::scenario::Formulation;
    use cgcm::continuum::solid::Analysis as Kin;
    use cgcm::scene::SceneDocument;
    let SceneDocument::Continuum(c) = SceneDocument::from_toml_str(CONTINUUM).unwrap() else {
        panic!("a continuum scene")
    };
    let s = c.sphere_on_flat().unwrap();
    let law = cgcm::potential::HamakerLaw::PAPER;
    assert_eq!(s.radius, 10e-9);
    assert_eq!(
        s.material,
        cgcm::continuum::NeoHookean::from_young_poisson(200e9, 0.2)
    );
    assert_eq!(s.law, law);
    assert_eq!(s.analysis, Kin::Axisymmetric);
    assert_eq!(s.formulation, Formulation::BodyForce);
    assert_eq!((s.order, s.gauss), (1, 8));
    assert_eq!((s.fine_size, s.depth), (0.25e-9, 5e-9));
    assert_eq!((s.psi_max, s.growth), (1.0, 1.2));
    assert!((s.cutoff - 5e-9).abs() < 1e-20);
    let es = 200e9 / (1.0 - 0.04);
    let w = law.work_of_adhesion();
    let a0 = (9.0 * std::f64::consts::PI * w * 1e-16 / (2.0 * es)).cbrt();
    let fe = (1.5 * a0).max((4e-9f64 * 10e-9).sqrt());
    assert!((s.fine_extent / fe - 1.0).abs() < 1e-12);
    // the element estimate of the mesh-size rule against the built mesh (the rule's guard is
    // meant to be within a factor 2)
    for (h, g) in [(0.25e-9, 1.2), (0.1e-9, 1.05), (0.5e-9, 1.0)] {
        let mut m = c.clone();
        m.continuum.mesh_size = h;
        m.continuum.fine_extent = Some(2e-9);
        m.continuum.growth = Some(g);
        let built = m.build().unwrap().mesh.elements.len() as f64;
        let est = cgcm::scene::continuum::estimated_elements(2e-9 / h, 10e-9 / h, 5e-9 / h, g);
        assert!(
            est / built > 0.5 && est / built < 2.0,
            "h {h:e} growth {g}: estimate {est} vs {built} elements"
        );
    }
    let text = c.resolved_toml().unwrap();
    let SceneDocument::Continuum(back) = SceneDocument::from_toml_str(&text).unwrap() else {
        panic!("resolved continuum scene")
    };
    assert_eq!(back, c.resolved());
    assert_eq!(back.sphere_on_flat().unwrap(), s);
    // a cylinder in the surface formulation with the full density
    let cyl = edited(
        CONTINUUM,
        &[
            ("continuum.shape", Some("\"cylinder\"")),
            ("continuum.formulation", Some("\"surface\"")),
            ("continuum.density", Some("\"full\"")),
        ],
    );
    let SceneDocument::Continuum(c) = SceneDocument::from_toml_str(&cyl).unwrap() else {
        panic!("a continuum scene")
    };
    let s = c.sphere_on_flat().unwrap();
    assert_eq!(s.analysis, Kin::PlaneStrain { thickness: 1.0 });
    assert_eq!(
        s.formulation,
        Formulation::Surface(cgcm::continuum::SurfaceDensity::Full)
    );
}

/// Goal: a scene with the `equal_body` neighbour builds the deformable pair (two bodies) and runs
/// the push-pull path, comparing with theory as one body of R/2 and E*/2 on a flat.
/// Setup: the pair base coarsened to 0.5 nm elements, pull to 1 nm. Reference: the pair model has
/// twice the flat model's dofs (the mirror body); the summary's effective radius and modulus are
/// R/2 and E*/2 (`cgcm::scene::continuum` module docs); the path reaches every target or a limit
/// point after the pull-off. Tolerance: exact counts, 1e-12 relative on R/2 and E*/2. The
/// pull-off itself is not compared with theory here: at this radius the pair and its small-strain
/// equivalent (R = 5 nm on a flat) differ by 7-10 % in the CGCM (measured with the CLI, cutoff 2
/// and 5 nm), which this test does not explain.
#[test]
fn equal_body_scene_builds_the_pair_and_runs() {
    use cgcm::scene::SceneDocument;
    let coarse = [
        ("continuum.mesh_size", Some("0.5e-9")),
        ("continuum.path.pull", Some("1e-9")),
    ];
    let parse = |text: &str| match SceneDocument::from_toml_str(text).unwrap() {
        SceneDocument::Continuum(c) => c,
        SceneDocument::Rod(_) | SceneDocument::Rod3d(_) => panic!("a continuum scene"),
    };
    let pair = parse(&edited(CONTINUUM_PAIR, &coarse));
    let flat = parse(&edited(CONTINUUM, &coarse));
    let (np, nf) = (
        pair.build().unwrap().model.n_dofs(),
        flat.build().unwrap().model.n_dofs(),
    );
    assert_eq!(np, 2 * nf);
    let run = pair.run().unwrap();
    assert_eq!(run.dofs, np);
    assert!(run.pulloff > 0.0, "pull-off {:e}", run.pulloff);
    let t = &run.theory;
    assert!((t.effective_radius / 5e-9 - 1.0).abs() < 1e-12);
    assert!((t.effective_modulus / (0.5 * 200e9 / 0.96) - 1.0).abs() < 1e-12);
    assert_eq!(run.points.first().map(|p| p.delta), Some(0.0));
    if !run.limit_point {
        assert_eq!(run.points.len(), pair.targets().len());
    }
}

/// Goal: a rod structure of the largest allowed size is meshed, joints included, and one element
/// more is refused with the rule (the coincident-node search is a hash grid: with the former scan
/// of all nodes 1e5 elements took 84 s and 1e6 did not finish).
/// Setup: two straight order-1 segments of `MAX_ROD_ELEMENTS / 2` elements joined at (1, 0).
/// Reference: node count `MAX_ROD_ELEMENTS + 1` (one shared joint). Tolerance: exact.
#[test]
fn largest_rod_structure_meshes_and_one_more_element_is_refused() {
    use cgcm::geometry::{mesh_segments, Segment, MAX_ROD_ELEMENTS};
    use cgcm::rod::{Material, SectionProfile, SectionShape};
    use nalgebra::Vector2;
    let seg = |a: [f64; 2], b: [f64; 2], elements: usize| {
        Segment::polyline(
            vec![Vector2::new(a[0], a[1]), Vector2::new(b[0], b[1])],
            elements,
            1,
            SectionProfile::uniform(SectionShape::Rectangle {
                width: 1e-3,
                thickness: 1e-4,
            }),
            Material::PAPER,
        )
    };
    let half = MAX_ROD_ELEMENTS / 2;
    let mesh = mesh_segments(&[
        seg([0.0, 0.0], [1.0, 0.0], half),
        seg([1.0, 0.0], [1.0, 1.0], half),
    ])
    .unwrap();
    assert_eq!(mesh.elements.len(), MAX_ROD_ELEMENTS);
    assert_eq!(mesh.nodes.len(), MAX_ROD_ELEMENTS + 1);
    assert_eq!(mesh.segment_nodes[1][0], half);
    let err = mesh_segments(&[
        seg([0.0, 0.0], [1.0, 0.0], half),
        seg([1.0, 0.0], [1.0, 1.0], half + 1),
    ])
    .unwrap_err();
    match err {
        Error::InvalidInput { field, value, rule } => {
            assert_eq!(field, "segments[1].elements");
            assert_eq!(value, (half + 1).to_string());
            assert!(
                rule.contains(&format!("at most {MAX_ROD_ELEMENTS}")),
                "{rule}"
            );
        }
        other => panic!("not InvalidInput: {other}"),
    }
}

/// Goal: a segment that touches nothing else and has no support is refused before any solve,
/// naming it and the number of parts; the same segment with its own clamp is accepted (two
/// independent parts, each held).
/// Setup: the static base beam and a second beam 0.5 m above it, loaded, first without, then with
/// a clamp. Reference: the rigid-body rule of `src/scene/rigid.rs`. Tolerance: exact substrings.
#[test]
fn a_disconnected_unsupported_segment_is_refused_naming_it() {
    let loose = concat!(
        "\n[[segments]]\nname = \"loose\"\npoints = [[0.0, 0.5], [1.0, 0.5]]\nelements = 2\n",
        support::beam_material!(),
    );
    let text = format!("{STATIC}{loose}");
    let err = Scene::from_toml_str(&text).unwrap().validate().unwrap_err();
    match err {
        Error::InvalidInput { field, value, rule } => {
            assert_eq!(field, "supports");
            assert_eq!(value, "0 held dof(s) on that part");
            assert!(
                rule.contains("2 unconnected parts; the part of segment(s) `loose`")
                    && rule.contains("nothing holds it"),
                "{rule}"
            );
        }
        other => panic!("not InvalidInput: {other}"),
    }
    let held = format!(
        "{text}\n[[probes]]\nname = \"loose_end\"\npoint = [0.0, 0.5]\n\n[[supports]]\n\
         at = \"loose_end\"\nkind = \"clamped\"\n"
    );
    Scene::from_toml_str(&held)
        .unwrap()
        .validate()
        .unwrap_or_else(|e| panic!("{e}"));
}

/// Goal: pull-off scenes whose pad starts inclined to the substrate or curved away from it reach
/// their initial equilibrium (the pad zipped flat) without a dynamic snap. Setup: the shipped
/// spatula scene pulled by 2 nm only, its pad's tip raised by 5 nm, (a) inclined: the straight
/// pad tilted (about 2.6 deg), (b) curved: the pad a polyline of 8 chords on y = y_flat(x) +
/// 5 nm (x/L)^2; the tip probe moved with the tip. Newton's load steps stall at the start
/// (measured for (a): StepTooSmall at load factor 0, residual 3.7e-9 N; the pad zips onto the
/// substrate from its heel), so the equilibrium must come from the pseudo-transient fallback.
/// Reference: the flat pad's position, reached when the pad has zipped down: the tip's downward
/// displacement equals the raise (measured 5.0001 nm in both) and its rotation undoes the angle
/// between the last chord and the flat pad's centreline. Tolerance: 0.05 nm (the tip section's
/// lower surface sits at the equilibrium gap, 0.255 nm, give or take the slope of its 5 nm
/// section) and 1 % of the angle; the runs complete.
#[test]
fn inclined_and_curved_pad_scenes_start_by_pseudo_transient_continuation() {
    let shipped = std::fs::read_to_string(shipped_path("spatula.toml")).unwrap();
    // Without the pad's rounded end (its segment starts where the pad ends, which this test moves):
    // the tip probe then sits on the pad's last node.
    let end = shipped
        .find("[[segments]]\nname = \"end\"")
        .expect("the shipped scene's rounded pad end");
    let after = end + shipped[end..].find("\n\n").unwrap() + 2;
    let text = format!("{}{}", &shipped[..end], &shipped[after..]);
    // The pad segment's points line (the only one starting at the heel, x = 0) and the tip probe.
    let pad = text
        .lines()
        .find(|l| l.starts_with("points = [[0.0,"))
        .expect("the shipped scene's pad segment");
    let numbers: Vec<f64> = pad
        .trim_start_matches("points = ")
        .split(['[', ']', ','])
        .filter_map(|x| x.trim().parse().ok())
        .collect();
    let [_, y_heel, l, y_tip] = numbers[..] else {
        panic!("the pad is not one straight chord: {pad}")
    };
    let tip = text
        .lines()
        .skip_while(|line| *line != "name = \"tip\"")
        .nth(1)
        .expect("the shipped scene's tip probe");
    assert!(tip.starts_with("point = ["), "{tip}");
    let raise = 5e-9;
    let flat = |t: f64| y_heel + (y_tip - y_heel) * t;
    for (name, chords, curve) in [
        ("inclined", 1, (|t: f64| t) as fn(f64) -> f64),
        ("curved", 8, |t: f64| t * t),
    ] {
        let points: Vec<String> = (0..=chords)
            .map(|k| {
                let t = k as f64 / chords as f64;
                format!("[{:?}, {:?}]", l * t, flat(t) + raise * curve(t))
            })
            .collect();
        let edited = text
            .replace(pad, &format!("points = [{}]", points.join(", ")))
            .replace(tip, &format!("point = [{l:?}, {:?}]", y_tip + raise))
            .replace("value = 250e-9", "value = 2e-9")
            .replace(
                "output_displacements = [75e-9, 152e-9, 191e-9, 195e-9, 250e-9]",
                "output_count = 2",
            );
        let mut built = Scene::from_toml_str(&edited).unwrap().build().unwrap();
        let history = run(&mut built).unwrap_or_else(|f| panic!("{name}: {f}"));
        let iterations = history.equilibrium_pseudo_transient.unwrap_or_else(|| {
            panic!("{name}: Newton's load steps converged: the start is no longer a hard one")
        });
        assert!(iterations > 0, "{name}");
        let i = history.probe_names.iter().position(|p| p == "tip").unwrap();
        let [_, uy, rot] = history.steps[0].probes[i];
        assert!((uy + raise).abs() < 0.05e-9, "{name}: tip u_y = {uy:e}");
        let t0 = 1.0 - 1.0 / chords as f64;
        let chord =
            ((flat(1.0) + raise - flat(t0) - raise * curve(t0)) / (l / chords as f64)).atan();
        let angle = chord - ((y_tip - y_heel) / l).atan();
        assert!(
            (rot + angle).abs() < 0.01 * angle,
            "{name}: tip rotation {rot} against the angle {angle}"
        );
    }
}
