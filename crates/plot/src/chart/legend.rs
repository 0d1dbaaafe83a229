//! The side panel of a chart: one legend entry per labelled series (its
//! line, dashes or marker and the label, "(no data)" appended when nothing
//! of it is finite), then the notes.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::style::FONT;
use super::{err, Chart, DrawResult, Drawn};
use crate::series::Style;

/// Draw the legend and notes of `chart` in `panel` (pixel coordinates).
pub(super) fn draw(
    chart: &Chart,
    drawn: &[Drawn<'_>],
    panel: &DrawingArea<SVGBackend<'_>, Shift>,
) -> DrawResult {
    let text = TextStyle::from((FONT, 13).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
    let mut y = 60;
    let x0 = 8;
    for d in drawn.iter().filter(|d| !d.series.label.is_empty()) {
        let (s, c) = (d.series, d.color);
        match s.style {
            Style::Line => panel
                .draw(&PathElement::new(
                    vec![(x0, y), (x0 + 28, y)],
                    c.stroke_width(2),
                ))
                .map_err(err)?,
            Style::Dashed => {
                for k in 0..3 {
                    let a = x0 + k * 11;
                    panel
                        .draw(&PathElement::new(
                            vec![(a, y), (a + 7, y)],
                            c.stroke_width(2),
                        ))
                        .map_err(err)?;
                }
            }
            Style::Markers => {
                let p = (x0 + 14, y);
                let st = c.stroke_width(1);
                let fill = c.filled();
                match d.shape % 5 {
                    0 => panel.draw(&Circle::new(p, 4, fill)),
                    1 => panel.draw(&TriangleMarker::new(p, 5, fill)),
                    2 => panel.draw(&Rectangle::new(
                        [(p.0 - 4, p.1 - 4), (p.0 + 4, p.1 + 4)],
                        st,
                    )),
                    3 => panel.draw(&Cross::new(p, 4, c.stroke_width(2))),
                    _ => panel.draw(&Circle::new(p, 4, st)),
                }
                .map_err(err)?;
            }
        }
        let label = if s.finite().next().is_none() {
            format!("{} (no data)", s.label)
        } else {
            s.label.clone()
        };
        panel
            .draw(&Text::new(label, (x0 + 36, y), text.clone()))
            .map_err(err)?;
        y += 22;
    }
    if !chart.notes.is_empty() {
        y += 10;
        for n in &chart.notes {
            panel
                .draw(&Text::new(n.clone(), (x0, y), text.clone()))
                .map_err(err)?;
            y += 20;
        }
    }
    Ok(())
}
