//! Modal reference cases (docs/PHYSICS.md Sec. 4), through `solve::modal_analysis`.

use crate::common::{cantilever, rectangle};
use cgcm::rod::{Material, SectionProfile};
use cgcm::solve::modal_analysis;

/// Goal: the cantilever bending frequency constants with the consistent mass.
/// Setup: straight cantilever L = 1 m, rectangle 0.01 x 1e-3 m (L/h = 1000), E = 2 GPa, nu = 0.2,
/// rho = 1000 kg/m^3; 20 order-2 elements and 12 order-3 elements; clamped at x = 0, free tip;
/// modes about the undeformed state.
/// Reference: Euler-Bernoulli omega_n = (beta_n L)^2 sqrt(EI/(rho A L^4)), (beta_n L)^2 = 3.516015,
/// 22.034492, 61.697214 (docs/PHYSICS.md Sec. 4; roots of cos(bL) cosh(bL) = -1). The axial modes
/// (omega ~ (pi/2) sqrt(E/rho)/L) are 1500 times above mode 1 and do not interleave.
/// Tolerance: the rod adds rotary inertia and shear (Timoshenko), which lower omega_n by about
/// delta_n = (1/2)(beta_n r)^2 (1 + E/(kappa G)) with r^2 = h^2/12 (the first-order correction of
/// the simply supported beam with beta_n for n pi/L; Timoshenko 1921; Han, Benaroya and Wei 1999,
/// J. Sound Vib. 225:935): 5.7e-7, 3.6e-6, 1.0e-5 for modes 1-3. The test asserts the measured
/// deviation is -delta_n within 50 % of delta_n plus 2e-7 (the discretisation error, measured
/// below 3e-7 for mode 1). Measured: -5.8e-7, -5.3e-6, -1.2e-5 (order 3). The table's 7 digits
/// (1e-8 relative) do not limit this.
#[test]
fn cantilever_frequency_constants() {
    let (l, w, h): (f64, f64, f64) = (1.0, 0.01, 1e-3);
    let mat = Material::PAPER;
    let ei = mat.youngs_modulus * w * h.powi(3) / 12.0;
    let rho_a = mat.density * w * h;
    let scale = (ei / (rho_a * l.powi(4))).sqrt();
    let beta_l_sq = [3.516015, 22.034492, 61.697214];
    let r2 = h * h / 12.0;
    let shear_factor = 1.0 + mat.youngs_modulus / (5.0 / 6.0 * mat.shear_modulus());
    for (order, elements) in [(2, 40), (3, 16)] {
        let c = cantilever(
            l,
            elements,
            order,
            SectionProfile::uniform(rectangle(w, h)),
            mat,
            [0.0; 3],
        );
        let n = c.model.n_dofs();
        let modes = modal_analysis(&c.model, &vec![0.0; n], 3).expect("modes");
        for (m, &b2) in beta_l_sq.iter().enumerate() {
            let got = modes.omega[m] / scale;
            let rel = got / b2 - 1.0;
            let timo = 0.5 * b2 * r2 / (l * l) * shear_factor;
            eprintln!(
                "order {order}: mode {}: (beta L)^2 = {got:.6} ({rel:+.2e}; Timoshenko estimate -{timo:.1e})",
                m + 1
            );
            assert!(
                (rel + timo).abs() <= 0.5 * timo + 2e-7,
                "order {order} mode {}: {got} vs {b2}",
                m + 1
            );
        }
    }
}
