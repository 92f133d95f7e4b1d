//! Calibration of the spatula's first mode (paper Sec. 5: omega_1 = 1.61e8 rad/s): its first
//! angular frequency under the modal boundary conditions of a pull-off ([`ModalSupport`]: shaft end
//! clamped, the pad free or held by the adhesion at the adhered start), and the shaft thickness
//! that gives a target frequency.

use super::geometry::{SpatulaGeometry, SpatulaMesh};
use super::pulloff::{adhered_equilibrium, AdheredSpatula, ModalSupport, PullOffSettings};
use crate::model::{dof, Constraint, Effect, Model, Motion};
use crate::solve::modal_analysis;
use crate::{Error, Result};
use std::sync::Mutex;

/// First angular frequency of the spatula with its shaft end clamped and no adhesion (the modal
/// boundary conditions of [`crate::spatula::geometry`]).
///
/// The value depends on the geometry alone, and a sweep pulls one geometry at many velocities
/// (`fig3`: seven), so the last [`FREQUENCY_CACHE_LEN`] geometries asked for in this process keep
/// their frequency: a geometry equal in every field (`==` on each `f64`) gets the stored value, which
/// is bit for bit the one a new modal analysis would give (the mesh and the eigensolve are
/// deterministic). The modal analysis costs about 5 % of one spatula pull-off.
pub fn first_frequency(geometry: &SpatulaGeometry) -> Result<f64> {
    let cached = || {
        let cache = FREQUENCY_CACHE
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner());
        cache.iter().find(|(g, _)| g == geometry).map(|&(_, w)| w)
    };
    if let Some(omega) = cached() {
        return Ok(omega);
    }
    let omega = pad_free_frequency(&geometry.build()?)?;
    let mut cache = FREQUENCY_CACHE
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner());
    if !cache.iter().any(|(g, _)| g == geometry) {
        if cache.len() == FREQUENCY_CACHE_LEN {
            cache.remove(0);
        }
        cache.push((*geometry, omega));
    }
    Ok(omega)
}

/// How many geometries [`first_frequency`] remembers (the oldest is dropped first).
pub const FREQUENCY_CACHE_LEN: usize = 16;

/// The geometries [`first_frequency`] remembers, oldest first, with their frequency.
static FREQUENCY_CACHE: Mutex<Vec<(SpatulaGeometry, f64)>> = Mutex::new(Vec::new());

/// [`first_frequency`] of an already meshed spatula, computed.
fn pad_free_frequency(mesh: &SpatulaMesh) -> Result<f64> {
    let constraints = (0..3)
        .map(|c| Constraint {
            dof: dof(mesh.top, c),
            motion: Motion::Fixed,
        })
        .collect();
    let effects: Vec<Box<dyn Effect>> = vec![Box::new(mesh.mesh.elastic_rod())];
    let mut model = Model::new(mesh.mesh.nodes.clone(), effects, constraints)?;
    model.add_inertia();
    let modes = modal_analysis(&model, &vec![0.0; model.n_dofs()], 1)?;
    Ok(modes.omega[0])
}

/// First angular frequency of the spatula under the modal boundary conditions of `settings`
/// ([`ModalSupport`]) [rad/s].
pub fn first_frequency_with(geometry: &SpatulaGeometry, settings: &PullOffSettings) -> Result<f64> {
    match settings.modal_support {
        ModalSupport::PadFree => first_frequency(geometry),
        ModalSupport::Adhered => {
            let mesh = geometry.build()?;
            let AdheredSpatula { mut model, u0, .. } = adhered_equilibrium(&mesh, settings)?;
            model.add_inertia();
            Ok(modal_analysis(&model, &u0, 1)?.omega[0])
        }
    }
}

/// The shaft thickness \[m\] that gives the spatula the first angular frequency `target` [rad/s]
/// (paper Sec. 5: 1.61e8 rad/s) under the modal boundary conditions of `settings`, everything else
/// as in `geometry`: a secant iteration on [`first_frequency_with`], which is close to linear in
/// the thickness. Stops at a relative frequency error of 1e-6.
pub fn calibrate_shaft_thickness_with(
    geometry: &SpatulaGeometry,
    settings: &PullOffSettings,
    target: f64,
) -> Result<f64> {
    crate::error::require_positive("target omega_1", target, "rad/s")?;
    let omega = |h: f64| {
        let mut g = *geometry;
        g.shaft_thickness = h;
        first_frequency_with(&g, settings)
    };
    let (mut h0, mut h1) = (geometry.shaft_thickness, 1.1 * geometry.shaft_thickness);
    let (mut f0, mut f1) = (omega(h0)? - target, omega(h1)? - target);
    for _ in 0..30 {
        if (f1 / target).abs() < 1e-6 {
            return Ok(h1);
        }
        let h2 = (h1 - f1 * (h1 - h0) / (f1 - f0)).max(0.1 * h1);
        h0 = h1;
        f0 = f1;
        h1 = h2;
        f1 = omega(h1)? - target;
    }
    Err(Error::invalid(
        "target omega_1",
        target,
        "the shaft-thickness calibration did not converge in 30 secant steps",
    ))
}

/// [`calibrate_shaft_thickness_with`] under the pad-free modal boundary conditions (shaft end
/// clamped, no adhesion), those of the thick-neck variant.
pub fn calibrate_shaft_thickness(geometry: &SpatulaGeometry, target: f64) -> Result<f64> {
    let settings = PullOffSettings {
        modal_support: ModalSupport::PadFree,
        ..PullOffSettings::default()
    };
    calibrate_shaft_thickness_with(geometry, &settings, target)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A coarse tape-neck spatula (a few elements a part, so that each modal analysis is quick).
    fn coarse(shaft_length: f64) -> SpatulaGeometry {
        SpatulaGeometry {
            pad_elements: 4,
            neck_elements: 2,
            shaft_elements: 2,
            pad_end_elements: 1,
            shaft_length,
            ..SpatulaGeometry::tape_neck()
        }
    }

    /// The remembered frequency is the computed one bit for bit, a geometry that differs in one
    /// field gets its own, and the store stays bounded.
    #[test]
    fn first_frequency_remembers_exactly_what_it_computed() {
        let g = coarse(800e-9);
        let computed = pad_free_frequency(&g.build().unwrap()).unwrap();
        assert_eq!(first_frequency(&g).unwrap().to_bits(), computed.to_bits());
        assert_eq!(first_frequency(&g).unwrap().to_bits(), computed.to_bits());
        let longer = coarse(900e-9);
        let omega_longer = first_frequency(&longer).unwrap();
        assert_eq!(
            omega_longer.to_bits(),
            pad_free_frequency(&longer.build().unwrap())
                .unwrap()
                .to_bits()
        );
        assert!(
            omega_longer < computed,
            "a longer shaft lowers omega_1: {omega_longer} vs {computed}"
        );
        // Other tests of this binary may use the store too; only its bound is asserted, and every
        // value it returns against a fresh eigensolve.
        for k in 0..FREQUENCY_CACHE_LEN + 3 {
            let gk = coarse(800e-9 + k as f64 * 1e-9);
            let omega = first_frequency(&gk).unwrap();
            assert_eq!(
                omega.to_bits(),
                pad_free_frequency(&gk.build().unwrap()).unwrap().to_bits()
            );
        }
        let len = FREQUENCY_CACHE.lock().unwrap().len();
        assert!(len <= FREQUENCY_CACHE_LEN, "{len} entries");
    }
}
