//! The closure benchmark table of `roughbed sweep` (docs/usage.md §1.5,
//! docs/validation.md "Closure benchmark"), 1-D only: the rows are the
//! closures asked for, the departures are those of the column model's own
//! outputs from the mixing-length row (computed here again from
//! `column::solve_steady`), every closure (k-ε too) is an SPH run with
//! `--sph`, and the report holds the table and the figure.

use physics::{Case, TurbulenceModel};
use verify::studies::sweep::{self, Parameters};

fn out_dir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("roughbed-sweep-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn parameters() -> Parameters {
    Parameters {
        zero_references: vec![-0.0055, -0.0015],
        smagorinsky: vec![0.1, 0.2],
    }
}

/// The paper case's sweep without SPH, collected into `dir`.
fn paper_sweep(dir: &std::path::Path) -> sweep::SweepOutcome {
    let case = Case::paper();
    let (plan, reference) = sweep::plan(&case, &parameters(), false, 0.85).unwrap();
    assert!(plan.runs.is_empty());
    let verify::plan::Study::Sweep { closures, .. } = &plan.study else {
        panic!("not a sweep plan")
    };
    sweep::collect(&case, closures, false, dir, &reference, &[]).unwrap()
}

#[test]
fn departures_are_the_column_outputs_against_the_mixing_length_row() {
    let dir = out_dir("departures");
    let o = paper_sweep(&dir);
    let labels: Vec<&str> = o.rows.iter().map(|r| r.closure.as_str()).collect();
    assert_eq!(
        labels,
        [
            "mixing length z_m = -0.0035 m",
            "mixing length z_m = -0.0055 m",
            "mixing length z_m = -0.0015 m",
            "SPS C_s = 0.1",
            "SPS C_s = 0.2",
            "laminar",
            "k-ε",
        ]
    );
    // the reference row departs by exactly zero
    let d0 = o.rows[0].departure;
    for d in [d0.q, d0.u_mean, d0.f, d0.manning, d0.u_surface] {
        assert_eq!(d, 0.0, "{d0:?}");
    }
    assert_eq!(o.rows[0].e_u_1d, 0.0);
    // every row against an independent solve of its closure
    let paper = Case::paper();
    let overrides: [Vec<String>; 7] = [
        vec!["turbulence.model=mixing-length".into()],
        vec![
            "turbulence.model=mixing-length".into(),
            "turbulence.zero_reference=-0.0055".into(),
        ],
        vec![
            "turbulence.model=mixing-length".into(),
            "turbulence.zero_reference=-0.0015".into(),
        ],
        vec![
            "turbulence.model=sps".into(),
            "turbulence.smagorinsky=0.1".into(),
        ],
        vec![
            "turbulence.model=sps".into(),
            "turbulence.smagorinsky=0.2".into(),
        ],
        vec!["turbulence.model=laminar".into()],
        vec!["turbulence.model=k-epsilon".into()],
    ];
    let solve = |o: &[String]| {
        let o: Vec<&str> = o.iter().map(String::as_str).collect();
        column::solve_steady(&paper.with_overrides(&o).unwrap())
            .unwrap()
            .summary
    };
    let ml = solve(&overrides[0]);
    let rel = |a: f64, b: f64| a / b - 1.0;
    for (row, o) in o.rows.iter().zip(&overrides) {
        let s = solve(o);
        let d = &row.departure;
        for (name, got, want) in [
            ("q", row.q, s.q),
            ("U", row.u_mean, s.u_mean),
            ("f", row.f, s.f),
            ("n", row.manning, s.manning),
            ("u(H)", row.u_surface, s.u_surface),
            ("Δq", d.q, rel(s.q, ml.q)),
            ("ΔU", d.u_mean, rel(s.u_mean, ml.u_mean)),
            ("Δf", d.f, rel(s.f, ml.f)),
            ("Δn", d.manning, rel(s.manning, ml.manning)),
            ("Δu(H)", d.u_surface, rel(s.u_surface, ml.u_surface)),
        ] {
            assert!(
                (got - want).abs() <= 1e-12 * want.abs().max(1e-12),
                "{}: {name} = {got}, independent {want}",
                row.closure
            );
        }
    }
    // the closures differ: a table of zeros would pass the above
    let ke = o.rows.last().unwrap();
    assert_eq!(ke.model, TurbulenceModel::KEpsilon);
    assert!(ke.departure.q < -0.1 && ke.departure.q > -0.3, "{ke:?}");
    assert!(o.rows[1].departure.q < 0.0 && o.rows[2].departure.q > 0.0);
    assert_eq!(o.rows[1].parameter, Some(-0.0055));
    assert_eq!(o.rows[3].parameter, Some(0.1));
    assert_eq!(ke.parameter, None);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn every_closure_is_an_sph_run_and_rows_not_run_read_dashes() {
    let case = Case::paper();
    let (plan, _) = sweep::plan(&case, &parameters(), true, 0.85).unwrap();
    let verify::plan::Study::Sweep { closures, .. } = &plan.study else {
        panic!("not a sweep plan")
    };
    let planned: Vec<&str> = plan.runs.iter().map(|r| r.label.as_str()).collect();
    let sph: Vec<&str> = closures.iter().map(|(l, _)| l.as_str()).collect();
    assert_eq!(planned, sph);
    assert!(closures
        .iter()
        .any(|(_, c)| c.turbulence.model == TurbulenceModel::KEpsilon));
    assert!(plan.runs.iter().all(|r| r.case.check_sph().is_ok()));
    // the plan file round-trips with the k-ε closure in it
    let text = plan.to_json().unwrap();
    verify::plan::StudyPlan::from_json(&text, std::path::Path::new("plan.json")).unwrap();

    // the SPH columns of the table: "-" for a row not run
    let dir = out_dir("dashes");
    let o = paper_sweep(&dir);
    let h = sweep::headers(true);
    let one_d = sweep::headers(false).len();
    assert!(h.len() > one_d);
    for col in [
        "E_u SPH vs own 1-D",
        "E_u SPH vs ML 1-D",
        "SPH wall s / phys s",
        "ν_num/ν_t mid",
    ] {
        assert!(h[one_d..].contains(&col), "{h:?}");
    }
    let ke = sweep::cells(o.rows.last().unwrap(), true);
    assert_eq!(ke.len(), h.len());
    assert!(ke[one_d..].iter().all(|c| c == "-"), "{ke:?}");
    let ml = sweep::cells(&o.rows[0], true);
    assert!(ml[one_d..].iter().all(|c| c == "-"), "{ml:?}");
    // an SPH sweep without its runs is refused, not reported with holes
    let (plan, reference) = sweep::plan(&case, &parameters(), true, 0.85).unwrap();
    let verify::plan::Study::Sweep { closures, .. } = &plan.study else {
        panic!("not a sweep plan")
    };
    assert!(sweep::collect(&case, closures, true, &dir, &reference, &[]).is_err());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn report_summary_and_figure() {
    let dir = out_dir("report");
    let o = paper_sweep(&dir);
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(md.contains("## Closure benchmark"), "{md}");
    assert!(md.contains(&o.table_markdown().lines().next().unwrap().to_string()));
    assert!(md.contains(&format!("]({})", sweep::FIGURE)), "{md}");
    let svg = std::fs::read_to_string(dir.join(sweep::FIGURE)).unwrap();
    roxmltree::Document::parse(&svg).expect("valid SVG");
    for r in &o.rows {
        assert!(svg.contains(&r.closure), "figure lacks {}", r.closure);
    }
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let rows = s["rows"].as_array().unwrap();
    assert_eq!(rows.len(), o.rows.len());
    assert_eq!(rows[0]["departure"]["q"], 0.0);
    assert_eq!(rows[6]["model"], "k-epsilon");
    assert!(rows[6]["sph"].is_null());
    assert!(rows[0]["manning"].as_f64().unwrap() > 0.0);
    assert_eq!(s["units"]["manning"], "s/m^(1/3)");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn default_zero_references_are_the_valid_shifts() {
    let paper = Case::paper();
    assert_eq!(
        sweep::default_zero_references(&paper),
        vec![-0.0055, -0.0015]
    );
    // z_m 1 mm below the drag-zone top: z_m + 2 mm is not a valid z_m
    let high = paper
        .with_overrides(&["turbulence.zero_reference=0.003"])
        .unwrap();
    assert_eq!(sweep::default_zero_references(&high), vec![0.001]);
    // no drag zone: z_m must be the bed level, no variants
    let laminar = Case::bundled("laminar", &[]).unwrap().unwrap();
    assert!(sweep::default_zero_references(&laminar).is_empty());
}
