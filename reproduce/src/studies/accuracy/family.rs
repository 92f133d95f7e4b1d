//! The study's families: which knob a run refines, with the knob's value.
//!
//! A run belongs to one or more families (the default configuration is also a member of the
//! `tol` family, a ladder level can coincide with a knob's level). `runs.csv` and `seta_runs.csv`
//! hold the memberships as `family=value;family=value`; [`Families`] writes and reads that form.

use std::fmt;
use std::str::FromStr;

/// One knob of the study (its name in `runs.csv` in brackets).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Family {
    /// The figures' configuration (`default`, value 1).
    Default,
    /// Every element count scaled (`mesh`, value: the factor).
    Mesh,
    /// Pad elements only (`pad`, value: the count).
    Pad,
    /// Shaft and neck elements (`shaft`, value: the shaft's count).
    Shaft,
    /// Lagrange order 1 with the mesh scaled (`order1`, value: the factor at equal dofs, see
    /// [`super::cases::mesh_of_order`]).
    Order1,
    /// Lagrange order 2 with the mesh scaled (`order2`, value: the factor at equal dofs).
    Order2,
    /// Lagrange order 3 with the mesh scaled (`order3`, value: the factor at equal dofs).
    Order3,
    /// Plain Gauss-Legendre points per element (`gauss`, value: the points).
    Gauss,
    /// Points per sub-interval of the adaptive rule (`adaptive_points`).
    AdaptivePoints,
    /// Gap ratio of the adaptive rule (`gap_ratio`).
    GapRatio,
    /// Fixed pull per step under Newmark's average acceleration (`newmark_dt`, value \[nm\]).
    NewmarkDt,
    /// Fixed pull per step under generalized-alpha with rho_inf = 0.9 (`ga0.9_dt`, value \[nm\]).
    Ga09Dt,
    /// Fixed pull per step under generalized-alpha with rho_inf = 0.5 (`ga0.5_dt`, value \[nm\]).
    Ga05Dt,
    /// Zienkiewicz-Xie displacement tolerance (`tol`, value \[m\]).
    Tol,
    /// The seta's largest pull per step (`step`, value \[nm\]).
    Step,
    /// Level of the ladder that refines everything together (`together`, value: the level).
    Together,
}

impl Family {
    /// Every family, in the order of [`Family::name`]'s table.
    pub const ALL: [Family; 16] = [
        Family::Default,
        Family::Mesh,
        Family::Pad,
        Family::Shaft,
        Family::Order1,
        Family::Order2,
        Family::Order3,
        Family::Gauss,
        Family::AdaptivePoints,
        Family::GapRatio,
        Family::NewmarkDt,
        Family::Ga09Dt,
        Family::Ga05Dt,
        Family::Tol,
        Family::Step,
        Family::Together,
    ];

    /// The name in `runs.csv` and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Family::Default => "default",
            Family::Mesh => "mesh",
            Family::Pad => "pad",
            Family::Shaft => "shaft",
            Family::Order1 => "order1",
            Family::Order2 => "order2",
            Family::Order3 => "order3",
            Family::Gauss => "gauss",
            Family::AdaptivePoints => "adaptive_points",
            Family::GapRatio => "gap_ratio",
            Family::NewmarkDt => "newmark_dt",
            Family::Ga09Dt => "ga0.9_dt",
            Family::Ga05Dt => "ga0.5_dt",
            Family::Tol => "tol",
            Family::Step => "step",
            Family::Together => "together",
        }
    }
}

impl fmt::Display for Family {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Family {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Family::ALL
            .into_iter()
            .find(|f| f.name() == s)
            .ok_or_else(|| {
                let names: Vec<&str> = Family::ALL.iter().map(|f| f.name()).collect();
                format!(
                    "family `{s}` is not one of the study's: {}",
                    names.join(", ")
                )
            })
    }
}

/// The families of one run with the knob's value in each, in the order they were added.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Families(pub Vec<(Family, f64)>);

impl Families {
    /// The knob's value if the run belongs to `family`.
    pub fn value(&self, family: Family) -> Option<f64> {
        self.0.iter().find(|(f, _)| *f == family).map(|&(_, v)| v)
    }

    /// Whether the run belongs to `family`.
    pub fn contains(&self, family: Family) -> bool {
        self.value(family).is_some()
    }
}

/// One configuration of a study, spatula or seta: the geometry `G` and settings `S` it runs, at a
/// velocity, with the families it belongs to.
#[derive(Debug, Clone)]
pub struct StudyCase<G, S> {
    /// Velocity [m/s].
    pub velocity: f64,
    /// The families (knobs) it belongs to; a configuration can belong to several.
    pub families: Families,
    /// Geometry (mesh).
    pub geometry: G,
    /// Settings.
    pub settings: S,
}

/// A configuration's knob summary, the same at every velocity (equal summaries are the same run).
pub trait Config {
    /// The summary (`runs.csv`'s `config`).
    fn config(&self) -> String;
}

/// Add the case of `geometry` and `settings` at `velocity` to `cases` as a member of `family` at
/// `value`; if a case of the same configuration is already there, the membership goes to that
/// one instead (a configuration is run once, whichever families select it).
pub fn add_member<G, S>(
    cases: &mut Vec<StudyCase<G, S>>,
    velocity: f64,
    (family, value): (Family, f64),
    geometry: G,
    settings: S,
) where
    StudyCase<G, S>: Config,
{
    let case = StudyCase {
        velocity,
        families: Families(vec![(family, value)]),
        geometry,
        settings,
    };
    let key = case.config();
    match cases.iter_mut().find(|o| o.config() == key) {
        Some(o) => o.families.0.push((family, value)),
        None => cases.push(case),
    }
}

impl fmt::Display for Families {
    /// `family=value;...`, small values (the tolerances) in exponent form.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, (family, p)) in self.0.iter().enumerate() {
            if i > 0 {
                f.write_str(";")?;
            }
            if *p != 0.0 && p.abs() < 1e-3 {
                write!(f, "{family}={p:e}")?;
            } else {
                write!(f, "{family}={p}")?;
            }
        }
        Ok(())
    }
}

impl FromStr for Families {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        s.split(';')
            .filter(|m| !m.is_empty())
            .map(|m| {
                let (f, p) = m
                    .split_once('=')
                    .ok_or_else(|| format!("families: `{m}` is not `family=value`"))?;
                let p: f64 = p
                    .parse()
                    .map_err(|e| format!("families: the value of `{m}` is not a number: {e}"))?;
                Ok((f.parse()?, p))
            })
            .collect::<Result<_, String>>()
            .map(Families)
    }
}

impl serde::Serialize for Families {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

impl<'de> serde::Deserialize<'de> for Families {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        s.parse().map_err(serde::de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_back_and_memberships_round_trip() {
        for f in Family::ALL {
            assert_eq!(f.name().parse::<Family>(), Ok(f));
        }
        let text = "default=1;tol=1e-11;ga0.9_dt=0.5;together=2";
        let fams: Families = text.parse().unwrap();
        assert_eq!(fams.to_string(), text);
        assert_eq!(fams.value(Family::Tol), Some(1e-11));
        assert!(fams.contains(Family::Ga09Dt) && !fams.contains(Family::Mesh));
        let e = "mesh=2;meshes=1".parse::<Families>().unwrap_err();
        assert!(e.contains("`meshes`") && e.contains("gap_ratio"), "{e}");
        let e = "mesh".parse::<Families>().unwrap_err();
        assert!(e.contains("not `family=value`"), "{e}");
    }
}
