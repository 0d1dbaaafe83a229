//! The fixed look of every chart: canvas and panel size, font, the
//! Okabe–Ito palette, and the five marker shapes.

use plotters::prelude::*;

/// Canvas width (px).
pub(super) const WIDTH: u32 = 960;
/// Canvas height (px).
pub(super) const HEIGHT: u32 = 640;
/// Width of the side panel with the legend and notes (px).
pub(super) const PANEL: u32 = 290;

pub(super) const FONT: &str = "sans-serif";

/// Okabe–Ito colour-blind-safe palette (black first), then a grey.
const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 0, 0),
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(128, 128, 128),
];

/// Palette colour `i` (cycling).
pub(super) fn color(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// The grey of reference lines, their labels and "no data".
pub(super) const GREY: RGBColor = RGBColor(110, 110, 110);

/// Caption font size: 20 px, smaller for long titles so they fit the
/// plot area (≈ 64 characters at 20 px).
pub(super) fn caption_size(title: &str) -> u32 {
    let n = title.chars().count() as u32;
    if n <= 64 {
        20
    } else {
        (20 * 64 / n).max(12)
    }
}
