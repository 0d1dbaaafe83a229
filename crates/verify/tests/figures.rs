//! The verification figures render: valid SVG with the labels, levels and
//! legend entries they should have, markers and lines where expected, and
//! "no data" instead of a panic for NaN or empty inputs (docs/usage.md §3).
//! The plot kinds under them are tested in `crates/plot/tests/plots.rs`.

use plot::{Series, Style};
use verify::figures::*;

/// Parse the SVG and return all text content.
fn texts(svg: &str) -> String {
    let doc = roxmltree::Document::parse(svg).unwrap_or_else(|e| panic!("invalid SVG: {e}\n{svg}"));
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    doc.descendants()
        .filter(|n| n.is_text())
        .filter_map(|n| n.text())
        .collect::<Vec<_>>()
        .join("\n")
}

fn assert_has(svg: &str, needles: &[&str]) {
    let t = texts(svg);
    for n in needles {
        assert!(t.contains(n), "SVG text lacks {n:?}:\n{t}");
    }
}

fn levels() -> Levels {
    Levels::from_case(&physics::Case::paper())
}

fn zs() -> Vec<f64> {
    (0..29)
        .map(|i| -0.007 + 0.002 * i as f64)
        .take_while(|z| *z < 0.05)
        .collect()
}

fn log_u(z: f64) -> f64 {
    0.1 * ((z + 0.0035).max(1e-4) / 1e-3).ln().max(0.0)
}

fn velocity_fig() -> ProfileFigure {
    let zr: Vec<f64> = (0..200)
        .map(|i| -0.008 + 0.058 * i as f64 / 199.0)
        .collect();
    let ur = zr.iter().map(|&z| log_u(z)).collect();
    let z = zs();
    let u = z.iter().map(|&z| 0.95 * log_u(z)).collect();
    ProfileFigure {
        subtitle: "test case".into(),
        reference: vec![Series::line("1-D column", ur, zr)],
        sph: vec![
            Series::markers("SPH mixing length", u, z.clone()),
            Series::markers("SPH SPS", vec![0.3; 28], z),
        ],
    }
}

#[test]
fn deviation_figure_has_bins_bands_and_levels() {
    let l = levels();
    let fig = ProfileFigure {
        subtitle: "test case".into(),
        reference: vec![
            Series::line("target +5 %", vec![5.0, 5.0], vec![0.0, l.surface]),
            Series::line("target −5 %", vec![-5.0, -5.0], vec![0.0, l.surface]),
        ],
        sph: vec![Series::markers(
            "SPH default scheme",
            vec![1.0, -2.0, -9.8],
            vec![0.01, 0.03, 0.048],
        )],
    };
    let svg = deviation_svg(&fig, &l).unwrap();
    assert_has(
        &svg,
        &[
            "(h) Velocity deviation",
            "target +5 %",
            "SPH default scheme",
            "(u_sph − u_1d)/u_1d (%)",
            "H − 2h",
            "surface H",
        ],
    );
    assert!(svg.contains("<circle"));
    // the roughness layer below the datum is not part of the column
    assert!(!texts(&svg).contains("bed z_b"));
}

#[test]
fn velocity_figures_are_valid_svg_with_labels() {
    let fig = velocity_fig();
    let l = levels();
    for svg in [
        velocity_svg(&fig, &l).unwrap(),
        velocity_log_svg(&fig, &l).unwrap(),
    ] {
        assert_has(
            &svg,
            &[
                "1-D column",
                "SPH mixing length",
                "SPH SPS",
                "u (m/s)",
                "test case",
            ],
        );
        assert!(!texts(&svg).contains("no data"));
    }
    let svg = velocity_svg(&fig, &l).unwrap();
    assert_has(
        &svg,
        &[
            "bed z_b = -0.008 m",
            "drag-zone top = 0.004 m",
            "datum z = 0",
            "H − 2h",
        ],
    );
    // 1-D line drawn as a polyline, SPH markers as circles
    assert!(svg.contains("<polyline"));
    assert!(svg.contains("<circle"));
    // the log plot drops the bed line (below z_m) but keeps the datum
    let svg = velocity_log_svg(&fig, &l).unwrap();
    let t = texts(&svg);
    assert!(!t.contains("bed z_b"), "{t}");
    assert!(t.contains("datum z = 0"));
    assert!(t.contains("z − z_m (m)"));
}

#[test]
fn stress_and_plane_flux_figures() {
    let l = levels();
    let lin = Series::sample_profile("linear law ρgS0(H − z)", l.bed, l.surface, 50, &|z| {
        39.24 * (0.05 - z)
    });
    let z = zs();
    let turb = z.iter().map(|z| 30.0 * (0.05 - z)).collect::<Vec<_>>();
    let fig = StressFigure {
        subtitle: String::new(),
        linear_law: Some(lin.clone()),
        reference: vec![Series::line("1-D τ_turb", turb.clone(), z.clone())],
        sph: vec![
            Series::markers("SPH τ_model", turb.clone(), z.clone()),
            Series::markers("SPH −ρ⟨u′w′⟩ <resolved>", vec![0.1; z.len()], z.clone()),
        ],
    };
    let svg = stress_svg(&fig, &l).unwrap();
    assert_has(
        &svg,
        &[
            "linear law ρgS0(H − z)",
            "1-D τ_turb",
            "SPH τ_model",
            "SPH −ρ⟨u′w′⟩ <resolved>",
            "τ (Pa)",
        ],
    );

    let comp = |name: &str, f: f64| {
        Series::markers(
            name,
            z.iter().map(|z| f * 39.24 * (0.05 - z)).collect(),
            z.clone(),
        )
    };
    let fig = PlaneFluxFigure {
        subtitle: "d_p = 4 mm".into(),
        linear_law: Some(lin),
        reference_total: None,
        components: vec![
            comp("pressure pairs", 0.3),
            comp("laminar", 0.05),
            comp("turbulent model", 0.55),
            comp("resolved", 0.1),
        ],
        total: Some(comp("total", 1.0)),
    };
    let svg = plane_flux_svg(&fig, &l).unwrap();
    assert_has(
        &svg,
        &[
            "pressure pairs",
            "laminar",
            "turbulent model",
            "resolved",
            "total",
            "(g) Plane-flux",
        ],
    );
}

#[test]
fn drag_and_mixing_length_figures() {
    let case = physics::Case::paper();
    let l = Levels::from_case(&case);
    let drag = case.drag();
    let d1 = Series::sample_profile("1-D drag", l.bed, l.surface, 100, &|z| {
        drag.acceleration(z, 0.1)
    });
    let fig = ProfileFigure {
        subtitle: String::new(),
        reference: vec![d1],
        sph: vec![Series::markers(
            "SPH drag",
            zs().iter().map(|&z| drag.acceleration(z, 0.09)).collect(),
            zs(),
        )],
    };
    let svg = drag_svg(&fig, &l).unwrap();
    assert_has(
        &svg,
        &["1-D drag", "SPH drag", "τ_d/ρ (m/s²)", "drag-zone top"],
    );
    assert!(!texts(&svg).contains("surface H"));

    let closure = case.closure();
    let fig = ProfileFigure {
        subtitle: String::new(),
        reference: vec![
            Series::sample_profile("Nezu–Rodi l_m", l.bed, l.surface, 100, &|z| {
                closure.length(z)
            }),
            Series::line("SPS C_sΔ", vec![3e-4, 3e-4], vec![l.bed, l.surface]),
        ],
        sph: vec![],
    };
    let svg = mixing_length_svg(&fig, &l).unwrap();
    assert_has(
        &svg,
        &["Nezu–Rodi l_m", "SPS C_sΔ", "l_m (m)", "z_m = -0.0035 m"],
    );
}

#[test]
fn discharge_and_time_series() {
    let t: Vec<f64> = (0..100).map(|i| i as f64 * 0.1).collect();
    let q1 = t.iter().map(|t| 0.01 * (1.0 - (-t).exp())).collect();
    let q2 = t.iter().map(|t| 0.011 * (1.0 - (-t).exp())).collect();
    let fig = DischargeFigure {
        subtitle: "quick".into(),
        runs: vec![
            Series::line("SPH mixing length", t.clone(), q1),
            Series::line("SPH SPS", t, q2),
        ],
        reference_q: Some(0.0105),
        average_from: Some(5.0),
    };
    let svg = discharge_svg(&fig).unwrap();
    assert_has(
        &svg,
        &[
            "SPH mixing length",
            "SPH SPS",
            "1-D q = 0.0105 m²/s",
            "averaging from t = 5 s",
            "q (m²/s)",
            "t (s)",
        ],
    );
}

#[test]
fn convergence_plot_reports_order() {
    let dp = vec![0.004, 0.002, 0.001];
    let plot = ConvergencePlot {
        title: "Convergence".into(),
        series: vec![
            Series::line("E_u", dp.clone(), dp.iter().map(|d| 5.0 * d * d).collect()),
            Series::line("E_τ", dp.clone(), dp.iter().map(|d| 20.0 * d).collect()),
            Series::line("broken", vec![0.004], vec![f64::NAN]),
        ],
        reference_slopes: vec![1.0, 2.0],
    };
    let svg = convergence_svg(&plot).unwrap();
    assert_has(
        &svg,
        &[
            "E_u (p = 2.00)",
            "E_τ (p = 1.00)",
            "broken (order n/a)",
            "reference slope 1",
            "reference slope 2",
            "d_p (m)",
        ],
    );
}

#[test]
fn nan_and_empty_inputs_do_not_panic() {
    let l = levels();
    let nan = ProfileFigure {
        subtitle: String::new(),
        reference: vec![Series::line(
            "1-D nan",
            vec![0.1, f64::NAN],
            vec![f64::NAN, 0.01],
        )],
        sph: vec![Series::markers(
            "SPH inf",
            vec![f64::INFINITY, f64::NEG_INFINITY, f64::NAN],
            vec![0.0, 0.01, 0.02],
        )],
    };
    let empty = ProfileFigure::default();
    for fig in [&nan, &empty] {
        for svg in [
            velocity_svg(fig, &l).unwrap(),
            velocity_log_svg(fig, &l).unwrap(),
            drag_svg(fig, &l).unwrap(),
            mixing_length_svg(fig, &l).unwrap(),
        ] {
            assert_has(&svg, &["no data"]);
        }
    }
    assert_has(
        &velocity_svg(&nan, &l).unwrap(),
        &["1-D nan (no data)", "SPH inf (no data)"],
    );
    assert_has(
        &stress_svg(&StressFigure::default(), &l).unwrap(),
        &["no data"],
    );
    assert_has(
        &plane_flux_svg(&PlaneFluxFigure::default(), &l).unwrap(),
        &["no data"],
    );
    assert_has(
        &discharge_svg(&DischargeFigure::default()).unwrap(),
        &["no data"],
    );
    let fig = DischargeFigure {
        subtitle: String::new(),
        runs: vec![Series::line(
            "run",
            vec![0.0, f64::NAN, 2.0],
            vec![f64::NAN, 1.0, 2.0],
        )],
        reference_q: Some(f64::NAN),
        average_from: Some(f64::INFINITY),
    };
    assert_has(&discharge_svg(&fig).unwrap(), &["run", "not finite"]);
    let conv = ConvergencePlot {
        title: "c".into(),
        series: vec![],
        reference_slopes: vec![2.0],
    };
    assert_has(&convergence_svg(&conv).unwrap(), &["no data"]);
}

#[test]
fn save_is_atomic_and_readable() {
    let dir = std::env::temp_dir().join(format!("roughbed-verify-plots-{}", std::process::id()));
    let path = dir.join("a.svg");
    let svg = velocity_svg(&velocity_fig(), &levels()).unwrap();
    save_svg(&path, &svg).unwrap();
    assert_eq!(std::fs::read_to_string(&path).unwrap(), svg);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The closure figure of `roughbed sweep`: one line per closure in the
/// style given (the variants dashed), u/U on the x axis, no SPH markers.
#[test]
fn closure_velocity_ratio_figure() {
    let z: Vec<f64> = (0..50).map(|i| -0.008 + 0.058 * i as f64 / 49.0).collect();
    let ramp = |k: f64| {
        z.iter()
            .map(|&z| k * (z + 0.008) / 0.058)
            .collect::<Vec<_>>()
    };
    let fig = ProfileFigure {
        subtitle: "test case".into(),
        reference: vec![
            Series::line("mixing length (U = 0.34 m/s)", ramp(1.25), z.clone()),
            Series::line("mixing length variant", ramp(1.2), z.clone()).with_style(Style::Dashed),
            Series::line("k-ε (U = 0.26 m/s)", ramp(1.3), z.clone()),
        ],
        sph: Vec::new(),
    };
    let l = Levels {
        surface_layer: None,
        ..levels()
    };
    let svg = velocity_ratio_svg(&fig, &l).unwrap();
    assert_has(
        &svg,
        &[
            "Closures: velocity profiles u(z)/U — test case",
            "u/U (-)",
            "mixing length (U = 0.34 m/s)",
            "mixing length variant",
            "k-ε (U = 0.26 m/s)",
            "drag-zone top",
        ],
    );
    assert!(!texts(&svg).contains("H − 2h"));
    assert!(!svg.contains("<circle"));
    // the dashed variant differs from an all-solid drawing
    let mut solid = fig.clone();
    solid.reference[1].style = Style::Line;
    assert_ne!(svg, velocity_ratio_svg(&solid, &l).unwrap());
}
