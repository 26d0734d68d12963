//! Learning-curve plots with `plotters`, as SVG or PNG (by the file's extension): evaluation
//! return against env steps, one colour per group, the mean over seeds as a line and the
//! min–max over seeds as a band. Text is drawn with DejaVu Sans compiled into the binary
//! (`assets/fonts/`), so PNGs come out the same on machines without any system font.

use std::path::Path;
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};

use crate::report::{RunGroup, aggregate, seeds};

/// The embedded font (DejaVu Sans, Bitstream Vera license: `assets/fonts/DejaVuSans-LICENSE.txt`).
const FONT_BYTES: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");
/// The family name the plots ask for.
const FONT: &str = "sans-serif";
const SIZE: (u32, u32) = (900, 540);
const COLOURS: [RGBColor; 8] = [
    RGBColor(0x1f, 0x77, 0xb4),
    RGBColor(0xd6, 0x27, 0x28),
    RGBColor(0x2c, 0xa0, 0x2c),
    RGBColor(0xff, 0x7f, 0x0e),
    RGBColor(0x94, 0x67, 0xbd),
    RGBColor(0x8c, 0x56, 0x4b),
    RGBColor(0xe3, 0x77, 0xc2),
    RGBColor(0x17, 0xbe, 0xcf),
];

/// `1.5M`, `200k`, `0`.
fn steps_label(v: f64) -> String {
    if v >= 1e6 {
        format!("{}M", trim(v / 1e6))
    } else if v >= 1e3 {
        format!("{}k", trim(v / 1e3))
    } else {
        trim(v)
    }
}

fn trim(v: f64) -> String {
    let s = format!("{v:.2}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// One group's curve, ready to draw.
struct Curve {
    label: String,
    colour: RGBColor,
    /// `(step, mean, min, max)`.
    points: Vec<(u64, f64, f64, f64)>,
}

/// The axes' ranges: all steps, and all returns (band and `hline`) with a 5 % margin.
fn ranges(curves: &[Curve], hline: Option<f64>) -> (f64, (f64, f64)) {
    let points = curves.iter().flat_map(|c| &c.points);
    let x_max = points.clone().map(|p| p.0 as f64).fold(0.0, f64::max).max(1.0);
    let lo = points.clone().map(|p| p.2).chain(hline).fold(f64::INFINITY, f64::min);
    let hi = points.map(|p| p.3).chain(hline).fold(f64::NEG_INFINITY, f64::max);
    let (lo, hi) = if lo.is_finite() { (lo, hi) } else { (0.0, 1.0) };
    let pad = (hi - lo).max(1.0) * 0.05;
    (x_max, (lo - pad, hi + pad))
}

/// What the y axis of a learning-curve plot shows by default.
pub const EVAL_RETURN: &str = "evaluation return (deterministic policy, mean of episodes)";

/// Draws the groups' learning curves into `out` (`.svg` or `.png`), with `y_label` on the y
/// axis (the curves' values: [`EVAL_RETURN`], or a training metric); `hline` draws a dashed
/// reference (e.g. the target).
pub fn learning_curves(
    out: &Path,
    title: &str,
    y_label: &str,
    groups: &[RunGroup],
    hline: Option<f64>,
) -> Result<(), String> {
    static REGISTER: Once = Once::new();
    REGISTER.call_once(|| {
        // The font is compiled in and known to parse; a failure would show as missing text.
        let _ = register_font(FONT, FontStyle::Normal, FONT_BYTES);
    });
    let curves: Vec<Curve> = groups
        .iter()
        .enumerate()
        .map(|(k, g)| Curve {
            label: format!("{} (mean, band min–max of {})", g.label, seeds(g.runs.len())),
            colour: COLOURS[k % COLOURS.len()],
            points: aggregate(g),
        })
        .collect();
    let fail = |e: String| format!("{}: {e}", out.display());
    match out.extension().and_then(|e| e.to_str()) {
        Some("svg") => {
            let root = SVGBackend::new(out, SIZE).into_drawing_area();
            draw(root, title, y_label, &curves, hline).map_err(|e| fail(e.to_string()))
        }
        Some("png") => {
            let root = BitMapBackend::new(out, SIZE).into_drawing_area();
            draw(root, title, y_label, &curves, hline).map_err(|e| fail(e.to_string()))
        }
        _ => Err(format!("{}: the plot must be a .svg or .png file", out.display())),
    }
}

/// Draws the chart on `root`: axes with their units, bands, mean lines, `hline`, legend.
fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    title: &str,
    y_label: &str,
    curves: &[Curve],
    hline: Option<f64>,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let (x_max, (y_lo, y_hi)) = ranges(curves, hline);
    let mut chart = ChartBuilder::on(&root)
        .caption(title, (FONT, 20))
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(75)
        .build_cartesian_2d(0.0..x_max, y_lo..y_hi)?;
    chart
        .configure_mesh()
        .x_desc("environment steps")
        .y_desc(y_label)
        .x_label_formatter(&|v| steps_label(*v))
        .y_label_formatter(&|v| trim(*v))
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 15))
        .bold_line_style(RGBColor(0xdd, 0xdd, 0xdd))
        .light_line_style(WHITE)
        .draw()?;
    for curve in curves {
        let upper = curve.points.iter().map(|p| (p.0 as f64, p.3));
        let lower = curve.points.iter().rev().map(|p| (p.0 as f64, p.2));
        let band = Polygon::new(upper.chain(lower).collect::<Vec<_>>(), curve.colour.mix(0.18));
        chart.draw_series(std::iter::once(band))?;
    }
    for curve in curves {
        let colour = curve.colour;
        let line = curve.points.iter().map(|p| (p.0 as f64, p.1));
        chart
            .draw_series(LineSeries::new(line, colour.stroke_width(2)))?
            .label(curve.label.as_str())
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 24, y)], colour.stroke_width(3)));
    }
    if let Some(h) = hline {
        let grey = RGBColor(0x55, 0x55, 0x55);
        let line = [(0.0, h), (x_max, h)];
        chart
            .draw_series(DashedLineSeries::new(line, 8, 5, grey.stroke_width(1)))?
            .label(format!("target {}", trim(h)))
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 24, y)], grey));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .label_font((FONT, 13))
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(0xcc, 0xcc, 0xcc))
        .draw()?;
    root.present()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn step_labels_are_short() {
        assert_eq!(steps_label(1_500_000.0), "1.5M");
        assert_eq!(steps_label(50_000.0), "50k");
        assert_eq!(steps_label(0.0), "0");
        assert_eq!(trim(-150.0), "-150");
    }
}
