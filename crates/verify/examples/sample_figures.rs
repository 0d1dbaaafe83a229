//! Write every report figure and a sample report with synthetic data, to look
//! at the layout: `cargo run -p roughbed-verify --example sample_figures -- DIR`.

use std::path::PathBuf;

use plot::Series;
use verify::figures::*;
use verify::report::{Check, Report};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "out/sample-figures".into()),
    );
    let case = physics::Case::paper();
    let lv = Levels::from_case(&case);
    let closure = case.closure();
    let drag = case.drag();
    let (zb, h) = (lv.bed, lv.surface);
    // A crude synthetic "1-D" profile and SPH bins (d_p = 2 mm).
    let u1 = |z: f64| {
        let zz = (z - case.turbulence.zero_reference).max(0.0);
        (0.052 / 0.41 * (1.0 + zz / 4e-4).ln()).min(0.55) * ((z - zb) / 0.004).min(1.0)
    };
    let zs: Vec<f64> = (0..29)
        .map(|i| zb + 0.001 + 0.002 * i as f64)
        .filter(|z| *z < h)
        .collect();
    let usph: Vec<f64> = zs.iter().map(|&z| 0.96 * u1(z)).collect();
    let ref_u = Series::sample_profile("1-D column", zb, h, 300, &u1);
    let vel = ProfileFigure {
        subtitle: "kazemi2017, d_p = 2 mm".into(),
        reference: vec![ref_u],
        sph: vec![
            Series::markers("SPH mixing length", usph.clone(), zs.clone()),
            Series::markers(
                "SPH SPS",
                zs.iter().map(|&z| 1.3 * u1(z)).collect(),
                zs.clone(),
            ),
        ],
    };
    let mut files = Vec::new();
    let mut put = |name: &str, svg: String| -> Result<(), verify::HarnessError> {
        save_svg(&dir.join(name), &svg)?;
        files.push(name.to_string());
        Ok(())
    };
    put("a_velocity.svg", velocity_svg(&vel, &lv)?)?;
    put("b_velocity_log.svg", velocity_log_svg(&vel, &lv)?)?;
    let tl = |z: f64| case.linear_shear_stress(z);
    let stress = StressFigure {
        subtitle: "kazemi2017".into(),
        linear_law: Some(Series::sample_profile(
            "linear law ρgS0(H − z)",
            lv.drag_top,
            h,
            50,
            &tl,
        )),
        reference: vec![Series::sample_profile("1-D turbulent", zb, h, 200, &|z| {
            if z < lv.drag_top {
                tl(z) * (z - zb) / 0.012
            } else {
                0.97 * tl(z)
            }
        })],
        sph: vec![
            Series::markers(
                "SPH modelled τ_xz",
                zs.iter().map(|&z| 0.8 * tl(z)).collect(),
                zs.clone(),
            ),
            Series::markers(
                "SPH viscous",
                zs.iter().map(|&z| 0.02 * tl(z)).collect(),
                zs.clone(),
            ),
            Series::markers(
                "SPH resolved −ρ⟨u′w′⟩",
                zs.iter().map(|&z| 0.1 * tl(z)).collect(),
                zs.clone(),
            ),
            Series::markers(
                "SPH total",
                zs.iter().map(|&z| 0.95 * tl(z)).collect(),
                zs.clone(),
            ),
        ],
    };
    put("c_stress.svg", stress_svg(&stress, &lv)?)?;
    let dragf = ProfileFigure {
        subtitle: String::new(),
        reference: vec![Series::sample_profile("1-D drag", zb, h, 400, &|z| {
            drag.acceleration(z, u1(z))
        })],
        sph: vec![Series::markers(
            "SPH drag",
            zs.iter()
                .zip(&usph)
                .map(|(&z, &u)| drag.acceleration(z, u))
                .collect(),
            zs.clone(),
        )],
    };
    put("d_drag.svg", drag_svg(&dragf, &lv)?)?;
    let lm = ProfileFigure {
        subtitle: String::new(),
        reference: vec![
            Series::sample_profile("Nezu–Rodi l_m", zb, h, 300, &|z| closure.length(z)),
            Series::line("SPS C_s Δ", vec![3e-4, 3e-4], vec![zb, h]),
        ],
        sph: vec![Series::markers(
            "SPH inferred",
            zs.iter().map(|&z| 1.05 * closure.length(z)).collect(),
            zs.clone(),
        )],
    };
    put("e_mixing_length.svg", mixing_length_svg(&lm, &lv)?)?;
    let t: Vec<f64> = (0..400).map(|i| i as f64 * 0.05).collect();
    let dis = DischargeFigure {
        subtitle: "quick".into(),
        runs: vec![
            Series::line(
                "SPH mixing length",
                t.clone(),
                t.iter()
                    .map(|t| 0.0158 * (1.0 - 0.3 * (-t / 2.0).exp()))
                    .collect(),
            ),
            Series::line(
                "SPH SPS",
                t.clone(),
                t.iter()
                    .map(|t| 0.02 * (1.0 - 0.3 * (-t / 6.0).exp()))
                    .collect(),
            ),
        ],
        reference_q: Some(0.0162),
        average_from: Some(10.0),
    };
    put("f_discharge.svg", discharge_svg(&dis)?)?;
    let comp = |name: &str, f: f64| {
        Series::markers(name, zs.iter().map(|&z| f * tl(z)).collect(), zs.clone())
    };
    let pf = PlaneFluxFigure {
        subtitle: "d_p = 4 mm".into(),
        linear_law: Some(Series::sample_profile("linear law", zb, h, 50, &tl)),
        reference_total: None,
        components: vec![
            comp("pressure pairs (numerical)", 0.3),
            comp("laminar", 0.03),
            comp("turbulent model", 0.55),
            comp("resolved −ρ⟨u′w′⟩", 0.1),
        ],
        total: Some(comp("total", 0.98)),
    };
    put("g_plane_flux.svg", plane_flux_svg(&pf, &lv)?)?;
    let dp = vec![0.004, 0.002, 0.001];
    let conv = ConvergencePlot {
        title: "Convergence under refinement".into(),
        series: vec![
            Series::line("E_u", dp.clone(), vec![0.08, 0.03, 0.012]),
            Series::line("E_τ total", dp.clone(), vec![0.04, 0.02, 0.011]),
        ],
        reference_slopes: vec![1.0, 2.0],
    };
    put("convergence.svg", convergence_svg(&conv)?)?;

    let mut r = Report::new("roughbed verify — kazemi2017 (sample data)");
    r.setting("case", "kazemi2017")
        .setting("d_p", "0.002 m")
        .setting("t_end", "20 s");
    r.check(Check::at_most("E_u (mixing length)", 0.034, 0.05));
    r.check(Check::at_most("E_τ total", 0.061, 0.05));
    r.check(Check::at_most("|q trend|", 0.002, 0.01));
    r.metric("E_u (SPS)", "0.41");
    r.section("Notes", "Synthetic data, for layout only.");
    for f in &files {
        r.image(f.clone(), f.clone());
    }
    r.write(&dir.join("report.md"))?;
    println!(
        "wrote {} figures and report.md to {}",
        files.len(),
        dir.display()
    );
    Ok(())
}
