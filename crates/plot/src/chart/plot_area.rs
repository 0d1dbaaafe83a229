//! The plot area of a chart: caption, axes and grid, the labelled
//! reference lines, the series, and "no data" when nothing is finite.

use std::ops::Range;

use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::axes::{fmt_tick, log_ticks};
use super::style::{caption_size, FONT, GREY};
use super::{err, Chart, DrawResult, Drawn};
use crate::series::{RefLine, Style};

/// Draw the plot area of `chart` over the axis ranges `xr`, `yr`.
pub(super) fn draw(
    chart: &Chart,
    drawn: &[Drawn<'_>],
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    xr: Range<f64>,
    yr: Range<f64>,
) -> DrawResult {
    let log = |r: &Range<f64>| {
        let (bold, light) = log_ticks(r);
        r.clone()
            .log_scale()
            .with_key_points(bold)
            .with_light_points(light)
    };
    match (chart.x_log, chart.y_log) {
        (false, false) => draw_on(chart, drawn, area, xr.clone(), yr.clone(), xr, yr),
        (false, true) => draw_on(chart, drawn, area, xr.clone(), log(&yr), xr, yr),
        (true, false) => draw_on(chart, drawn, area, log(&xr), yr.clone(), xr, yr),
        (true, true) => draw_on(chart, drawn, area, log(&xr), log(&yr), xr, yr),
    }
}

fn draw_on<X, Y>(
    c: &Chart,
    drawn: &[Drawn<'_>],
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    x_spec: X,
    y_spec: Y,
    xr: Range<f64>,
    yr: Range<f64>,
) -> DrawResult
where
    X: AsRangedCoord<Value = f64>,
    Y: AsRangedCoord<Value = f64>,
    X::CoordDescType: ValueFormatter<f64>,
    Y::CoordDescType: ValueFormatter<f64>,
{
    let mut chart = ChartBuilder::on(area)
        .caption(&c.title, (FONT, caption_size(&c.title)))
        .margin(12)
        .x_label_area_size(48)
        .y_label_area_size(78)
        .build_cartesian_2d(x_spec, y_spec)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(c.x_label.as_str())
        .y_desc(c.y_label.as_str())
        .x_label_formatter(&|v: &f64| fmt_tick(*v, &xr))
        .y_label_formatter(&|v: &f64| fmt_tick(*v, &yr))
        .light_line_style(RGBColor(235, 235, 235))
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 15))
        .draw()
        .map_err(err)?;

    let small = TextStyle::from((FONT, 12).into_font()).color(&GREY);
    // Labels at the right end; a label whose line is within ~3 % of the
    // axis of the previous one goes to the left end so they do not overlap.
    let frac = |y: f64| {
        if c.y_log {
            (y / yr.start).ln() / (yr.end / yr.start).ln()
        } else {
            (y - yr.start) / (yr.end - yr.start)
        }
    };
    let mut order: Vec<&RefLine> = c.hlines.iter().collect();
    order.sort_by(|a, b| a.at.total_cmp(&b.at));
    let mut prev: Option<(f64, bool)> = None;
    for RefLine { label, at: y } in order {
        chart
            .draw_series(DashedLineSeries::new(
                vec![(xr.start, *y), (xr.end, *y)],
                4,
                4,
                GREY.mix(0.7).stroke_width(1),
            ))
            .map_err(err)?;
        let f = frac(*y);
        let right = match prev {
            Some((pf, pright)) if (f - pf).abs() < 0.03 => !pright,
            _ => true,
        };
        prev = Some((f, right));
        let (x, h) = if right {
            (xr.end, HPos::Right)
        } else {
            (xr.start, HPos::Left)
        };
        chart
            .draw_series(std::iter::once(Text::new(
                label.clone(),
                (x, *y),
                small.pos(Pos::new(h, VPos::Bottom)),
            )))
            .map_err(err)?;
    }
    for RefLine { label, at: x } in &c.vlines {
        chart
            .draw_series(DashedLineSeries::new(
                vec![(*x, yr.start), (*x, yr.end)],
                6,
                4,
                GREY.stroke_width(2),
            ))
            .map_err(err)?;
        chart
            .draw_series(std::iter::once(Text::new(
                label.clone(),
                (*x, yr.end),
                small.pos(Pos::new(HPos::Left, VPos::Top)),
            )))
            .map_err(err)?;
    }

    for d in drawn {
        let (s, c) = (d.series, d.color);
        match s.style {
            Style::Line | Style::Dashed => {
                for seg in s.segments() {
                    if s.style == Style::Line {
                        chart
                            .draw_series(LineSeries::new(seg, c.stroke_width(2)))
                            .map_err(err)?;
                    } else {
                        chart
                            .draw_series(DashedLineSeries::new(seg, 8, 5, c.stroke_width(2)))
                            .map_err(err)?;
                    }
                }
            }
            Style::Markers => {
                let pts: Vec<(f64, f64)> = s.finite().collect();
                let st = c.stroke_width(1);
                let fill = c.filled();
                match d.shape % 5 {
                    0 => chart.draw_series(
                        pts.iter()
                            .map(|&p| EmptyElement::at(p) + Circle::new((0, 0), 4, fill)),
                    ),
                    1 => chart.draw_series(
                        pts.iter()
                            .map(|&p| EmptyElement::at(p) + TriangleMarker::new((0, 0), 5, fill)),
                    ),
                    2 => chart
                        .draw_series(pts.iter().map(|&p| {
                            EmptyElement::at(p) + Rectangle::new([(-4, -4), (4, 4)], st)
                        })),
                    3 => {
                        chart.draw_series(pts.iter().map(|&p| {
                            EmptyElement::at(p) + Cross::new((0, 0), 4, c.stroke_width(2))
                        }))
                    }
                    _ => chart.draw_series(
                        pts.iter()
                            .map(|&p| EmptyElement::at(p) + Circle::new((0, 0), 4, st)),
                    ),
                }
                .map_err(err)?;
            }
        }
    }

    if !c.has_data() {
        let mid = |r: &Range<f64>, log: bool| {
            if log {
                (r.start * r.end).sqrt()
            } else {
                0.5 * (r.start + r.end)
            }
        };
        let style = TextStyle::from((FONT, 28).into_font())
            .color(&GREY)
            .pos(Pos::new(HPos::Center, VPos::Center));
        chart
            .draw_series(std::iter::once(Text::new(
                "no data",
                (mid(&xr, c.x_log), mid(&yr, c.y_log)),
                style,
            )))
            .map_err(err)?;
    }
    Ok(())
}
