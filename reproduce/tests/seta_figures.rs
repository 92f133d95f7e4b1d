//! Snapshot tests of the planar tree variant of the paper's Fig. 4 and 5 (the seta pull-off;
//! `figures/fig4/planar`, `figures/fig5/planar`; the figures themselves are the 3-D tree's,
//! `seta3d_figure.rs`) and of the spatula law fitted for both: they recompute the data through the
//! same code path as `cargo run -p reproduce --bin fig5 -- --planar` (and `fig4 -- --planar`),
//! assert the headline numbers, check that the committed `figures/fig5/planar/pmax.csv` is the
//! regenerated one, and hold the data in insta snapshots
//! rounded to significant digits (so round-off does not flap them). The work done (steps, rejected
//! steps, Newton iterations) is not held: it is in the figures' summary.json and the benchmark
//! report, so a faster solver that moves nothing physical leaves the snapshots alone.

use reproduce::output::{figures_dir, sig};
use reproduce::seta;
use std::fmt::Write;

// Goal: Fig. 5 (seta pull-off at the paper's seven velocities), Fig. 4's shapes, and the spatula
// law they use.
// Setup: the Fig. 3 data committed in figures/fig3 (read by reproduce::seta::read_spatula_curves),
// the piecewise law fit (reproduce::seta::fit_law), the reference seta calibrated to omega_1
// (reproduce::seta::calibrated_geometry) and the figure settings (reproduce::seta::settings).
// References: paper Sec. 5: omega_1 = 0.229 MHz taken as 2.29e5 rad/s (the calibration target),
// c_s = 2 zeta / omega_1 = 0.437 us for zeta = 5 % (docs/physics.md Sec. 1, derived), P_max grows with v
// (paper Fig. 5b), P_max below 40 uN (paper Sec. 5, Autumn et al. 2000); the run must release every
// tip before its end (the paper's jump-off; the run is continued past it).
// Tolerances: 1 % on omega_1 and c_s (the reproduction's acceptance band); 5 % of the curve's P_max on
// the law's RMS residual at each data velocity (measured 0.2-1.9 %, see the snapshot; 75-100 % of
// the squared residual lies within 1 nm of u_jump, the ringing of the pad's final snap that the
// smooth law does not follow; without that last nm the residual is 0.1-0.3 %, 1.2 % at 1 m/s,
// reproduce/examples/law_fit_probe.rs) and an overall RMS below 3/4 of the polynomial's (measured
// 1.06 % against 1.86 %, 0.57). The piecewise form's lead is largest on curves that peak at the
// peel onset (the thick-neck spatula's), where the polynomial rings around the peak
// (tip_law/piecewise.rs module docs); on the identified spatula's curves, which rise smoothly to a
// peak just before jump-off, the polynomial follows the rise too and both leave their residual in
// the last nm, so the lead is smaller; the piecewise form is the figures' form because it
// interpolates u_jump exactly and puts its peak knot where fig3's P_max is;
// u_jump interpolated through the data to round-off; 4 significant digits between the committed and
// the regenerated P_max table.
#[test]
fn fig5_seta_pulloff() {
    let fit = seta::FigureLaw::fit(&figures_dir().join("fig3")).unwrap();
    let (report, poly) = (&fit.report, &fit.polynomial_report);
    assert!(
        report.rms_rel < 0.75 * poly.rms_rel,
        "the piecewise law ({}) must fit clearly better than the polynomial ({})",
        report.rms_rel,
        poly.rms_rel
    );
    for c in &report.curves {
        assert!(
            c.rms_rel < 0.05,
            "v = {}: RMS {} of P_max",
            c.velocity,
            c.rms_rel
        );
        assert!(
            (c.u_jump_fit / c.u_jump_data - 1.0).abs() < 1e-12,
            "u_jump is interpolated through the data"
        );
    }
    let calibration = seta::calibrated_geometry().unwrap();
    let results = seta::run_all(
        &calibration.geometry,
        &fit.law,
        &seta::VELOCITIES,
        &|_, _| {},
    )
    .unwrap();
    let s = seta::summarize(&calibration, &fit, &seta::VELOCITIES, &results);

    seta::check_seta_calibration(s.omega1_rad_s, s.c_s_s);
    seta::check_seta_runs(&s.runs, s.tips, 0.0, 32e-6);
    // The committed figure data are the regenerated ones (4 significant digits).
    seta::check_committed_pmax("fig5/planar", &s.runs);

    // Physics only: the work counts are in figures/fig5/planar/summary.json, not in the snapshot.
    let mut table = seta::pmax_snapshot_rows(&s.runs);
    writeln!(
        table,
        "omega1_rad_s={:e} c_s_s={:e} stalk_diameter_m={:e} tips={} spatulae={}",
        sig(s.omega1_rad_s, 4),
        sig(s.c_s_s, 4),
        sig(s.stalk_diameter_m, 4),
        s.tips,
        s.spatulae
    )
    .unwrap();
    insta::assert_snapshot!("fig5_pmax", table);

    // The detachment sequence at 0.1 m/s (tip, pull displacement, 3 significant digits).
    let i01 = seta::VELOCITIES.iter().position(|&v| v == 0.1).unwrap();
    let r01 = &results[i01];
    insta::assert_snapshot!(
        "fig5_detachments_v0.1",
        seta::detachments_snapshot(&r01.curve)
    );

    // Fig. 5a at 0.1 m/s resampled every 0.5 um (3 significant digits).
    let at: Vec<f64> = (0..=64).map(|i| i as f64 * 0.5e-6).collect();
    let p = seta::resample(r01, &at);
    let mut curve = String::from("u_um,p_n\n");
    for (u, p) in at.iter().zip(&p) {
        writeln!(curve, "{},{:e}", u * 1e6, sig(*p, 3)).unwrap();
    }
    insta::assert_snapshot!("fig5_curve_v0.1", curve);

    // The law's residuals per data velocity (3 significant digits), polynomial beside.
    let mut fit =
        String::from("v_m_s,points,rms_rel,max_abs_n,p_max_data_n,p_max_law_n,poly_rms_rel\n");
    for (a, b) in s.fit.law_fit.iter().zip(&s.fit.polynomial_fit) {
        writeln!(
            fit,
            "{},{},{:e},{:e},{:e},{:e},{:e}",
            a.v_m_s,
            a.points,
            sig(a.rms_rel, 3),
            sig(a.max_abs_n, 3),
            sig(a.p_max_data_n, 4),
            sig(a.p_max_law_n, 4),
            sig(b.rms_rel, 3)
        )
        .unwrap();
    }
    insta::assert_snapshot!("fig5_law_fit", fit);

    // Fig. 4: the deformed shapes at 0.1 m/s, the end node of every branch (3 significant digits, um).
    assert_eq!(r01.snapshots.len(), seta::FIG4_DISPLACEMENTS.len());
    let mut shapes = String::from("u_um,segment,x_um,y_um,attached\n");
    for snap in &r01.snapshots {
        let attached = snap.attached.iter().filter(|&&a| a).count();
        for (seg, pts) in snap.segments.iter().enumerate() {
            let p = pts.last().unwrap();
            writeln!(
                shapes,
                "{},{seg},{:e},{:e},{attached}",
                (snap.u * 1e6).round(),
                sig(p[0] * 1e6, 3),
                sig(p[1] * 1e6, 3)
            )
            .unwrap();
        }
    }
    insta::assert_snapshot!("fig4_shapes", shapes);
}
