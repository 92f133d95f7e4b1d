//! Calibration of the spatula's first mode (paper Sec. 5: omega_1 = 1.61e8 rad/s): its first
//! angular frequency under the modal boundary conditions of a pull-off ([`ModalSupport`]: shaft end
//! clamped, the pad free or held by the adhesion at the adhered start), and the shaft thickness
//! that gives a target frequency.

use super::geometry::{SpatulaGeometry, SpatulaMesh};
use super::pulloff::{adhered_equilibrium, AdheredSpatula, ModalSupport, PullOffSettings};
use crate::model::{dof, Constraint, Effect, Model, Motion};
use crate::solve::modal_analysis;
use crate::{Error, Result};

/// First angular frequency of the spatula with its shaft end clamped and no adhesion (the modal
/// boundary conditions of [`crate::spatula::geometry`]).
pub fn first_frequency(geometry: &SpatulaGeometry) -> Result<f64> {
    pad_free_frequency(&geometry.build()?)
}

/// [`first_frequency`] of an already meshed spatula.
pub(crate) fn pad_free_frequency(mesh: &SpatulaMesh) -> Result<f64> {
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
