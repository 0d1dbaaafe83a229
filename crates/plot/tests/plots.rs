//! The plot kinds render valid SVG: lines broken at non-finite values,
//! markers, reference lines inside the axis range only, log axes that skip
//! what they cannot show, and "no data" instead of a panic for empty or
//! non-finite inputs.

use plot::{Chart, ProfilePlot, RefLine, Series, Style, TimeSeriesPlot, ZAxis};

/// The SVG parsed (it must be well-formed), its text nodes joined by newlines.
fn text_of(svg: &str) -> String {
    let doc = roxmltree::Document::parse(svg).unwrap_or_else(|e| panic!("invalid SVG: {e}"));
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    let mut out = String::new();
    for t in doc
        .descendants()
        .filter_map(|n| n.is_text().then(|| n.text()).flatten())
    {
        out.push_str(t);
        out.push('\n');
    }
    out
}

/// Polylines drawn in palette colour 1 (#0072B2).
fn blue_polylines(svg: &str) -> usize {
    svg.lines()
        .filter(|l| l.starts_with("<polyline") && l.contains("stroke=\"#0072B2\""))
        .count()
}

#[test]
fn line_breaks_at_nan() {
    let count = |x: Vec<f64>| {
        let mut p = ProfilePlot::new("gap", "x", "z");
        p.series
            .push(Series::line("gappy", x, vec![0.0, 1.0, 2.0, 3.0, 4.0]).with_color(1));
        let svg = p.svg().unwrap();
        text_of(&svg);
        // line segments + 1 legend sample
        blue_polylines(&svg)
    };
    assert_eq!(count(vec![0.0, 1.0, 2.0, 3.0, 4.0]), 2);
    assert_eq!(count(vec![0.0, 1.0, f64::NAN, 3.0, 4.0]), 3);
    // three runs of one point each
    assert_eq!(count(vec![0.0, f64::INFINITY, 2.0, f64::NAN, 4.0]), 4);
}

#[test]
fn mismatched_lengths_are_truncated_and_one_point_plots() {
    let mut p = ProfilePlot::new("one point", "x", "z (m)");
    p.series
        .push(Series::markers("single", vec![1.0], vec![0.01, 0.02, 0.03]));
    p.z_axis = ZAxis::Log { offset: 0.0 };
    let svg = p.svg().unwrap();
    let t = text_of(&svg);
    assert!(t.contains("single") && !t.contains("no data"), "{t}");
    assert!(svg.contains("<circle"));
}

#[test]
fn profile_z_range_and_log_axis_drop_what_they_cannot_show() {
    let mut p = ProfilePlot::new("levels", "u (m/s)", "z (m)");
    p.series.push(Series::line(
        "u",
        vec![0.0, 0.1, 0.2, 0.3],
        vec![-0.01, 0.0, 0.02, 0.05],
    ));
    p.ref_lines = vec![
        RefLine::new("below", -0.005),
        RefLine::new("inside", 0.03),
        RefLine::new("above", 0.2),
        RefLine::new("nowhere", f64::NAN),
    ];
    p.z_range = Some((0.0, 0.1));
    let t = text_of(&p.svg().unwrap());
    assert!(t.contains("inside") && !t.contains("below") && !t.contains("above"));
    assert!(!t.contains("nowhere"));
    // on a log axis of z − 0.01 only the lines above z = 0.01 remain
    p.z_range = None;
    p.z_axis = ZAxis::Log { offset: 0.01 };
    let t = text_of(&p.svg().unwrap());
    assert!(t.contains("inside") && t.contains("above") && !t.contains("below"));
}

#[test]
fn time_series_reference_and_marks() {
    let t: Vec<f64> = (0..50).map(|i| 0.1 * i as f64).collect();
    let q: Vec<f64> = t.iter().map(|t| 1.0 - (-t).exp()).collect();
    let mut p = TimeSeriesPlot {
        title: "q(t)".into(),
        y_label: "q (m²/s)".into(),
        series: vec![Series::markers("run", t, q).with_color(5)],
        reference: Some(RefLine::new("steady q", 1.0)),
        marks: vec![
            RefLine::new("window", 2.5),
            RefLine::new("never", f64::INFINITY),
        ],
    };
    let svg = p.svg().unwrap();
    let text = text_of(&svg);
    for want in ["run", "steady q", "window", "t (s)", "q (m²/s)"] {
        assert!(text.contains(want), "lacks {want:?}:\n{text}");
    }
    assert!(!text.contains("never"));
    // a run is a solid line in palette colour 1, whatever its own style
    assert!(!svg.contains("<circle"));
    assert!(blue_polylines(&svg) >= 2);
    p.reference = Some(RefLine::new("steady q", f64::NAN));
    assert!(text_of(&p.svg().unwrap()).contains("steady q: not finite"));
}

#[test]
fn empty_and_non_finite_inputs_say_no_data() {
    let mut p = ProfilePlot::new("empty", "x", "z");
    assert!(text_of(&p.svg().unwrap()).contains("no data"));
    p.series.push(Series::markers(
        "SPH inf",
        vec![f64::INFINITY, f64::NEG_INFINITY, f64::NAN],
        vec![0.0, 0.01, 0.02],
    ));
    let t = text_of(&p.svg().unwrap());
    assert!(t.contains("SPH inf (no data)") && t.contains("no data"));
    let ts = TimeSeriesPlot {
        title: "none".into(),
        y_label: "q".into(),
        series: Vec::new(),
        reference: None,
        marks: Vec::new(),
    };
    assert!(text_of(&ts.svg().unwrap()).contains("no data"));
    // log–log axes: a series of non-finite points is "no data"; one of
    // non-positive points renders (the axes fall back to a default range)
    let mut chart = Chart {
        x_log: true,
        y_log: true,
        series: vec![Series::new("nan", vec![f64::NAN], vec![1.0], Style::Dashed)],
        ..Chart::new("log", "d (m)", "e (-)")
    };
    let t = text_of(&chart.svg().unwrap());
    assert!(t.contains("nan (no data)") && t.contains("d (m)"), "{t}");
    chart.series = vec![Series::line("neg", vec![-1.0, 0.0], vec![1.0, 2.0])];
    assert!(text_of(&chart.svg().unwrap()).contains("neg"));
}

#[test]
fn marker_series_get_distinct_shapes() {
    let z = vec![0.0, 1.0, 2.0];
    let mut p = ProfilePlot::new("shapes", "x", "z");
    for k in 0..4 {
        p.series.push(Series::markers(
            format!("m{k}"),
            vec![k as f64; 3],
            z.clone(),
        ));
    }
    let svg = p.svg().unwrap();
    text_of(&svg);
    // filled circles, triangles, squares, crosses: each drawn on the plot
    // and in the legend
    assert!(svg.contains("<circle"));
    assert!(svg.contains("<polygon"));
    assert!(svg.contains("<rect"));
    assert_eq!(
        svg.lines().filter(|l| l.starts_with("<circle")).count(),
        3 + 1
    );
}
