//! Plots with `plotters`, as SVG or PNG (by the file's extension), one colour per group:
//! learning curves (evaluation return against env steps, the mean over seeds as a line and the
//! min–max over seeds as a band) and performance profiles (the fraction of runs above each
//! score, with its bootstrap band). Text is drawn with DejaVu Sans compiled into the binary
//! (`assets/fonts/`), so PNGs come out the same on machines without any system font.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};

use cinder::stats::{Bootstrap, Normalization, linspace};

use crate::report::{RunGroup, aggregate, seeds};
use crate::statistics::group_scores;

/// The embedded font (DejaVu Sans, Bitstream Vera license: `assets/fonts/DejaVuSans-LICENSE.txt`).
const FONT_BYTES: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");
/// The family name the plots ask for.
pub const FONT: &str = "sans-serif";
/// A chart's size in pixels.
pub const SIZE: (u32, u32) = (900, 540);
/// The groups' colours, in order.
pub const COLOURS: [RGBColor; 8] = [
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

/// At most two decimals, trailing zeros dropped.
pub fn trim(v: f64) -> String {
    let s = format!("{v:.2}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// One group's curve, ready to draw.
struct Curve {
    label: String,
    colour: RGBColor,
    /// `(x, y, band low, band high)`.
    points: Vec<(f64, f64, f64, f64)>,
}

/// What a chart shows besides its curves.
struct Axes<'a> {
    title: &'a str,
    x_desc: &'a str,
    y_desc: &'a str,
    x_label: fn(f64) -> String,
    /// The x axis starts here, or at the smallest x if that is lower.
    x_from: f64,
    /// A dashed horizontal reference line (e.g. the target).
    hline: Option<f64>,
    legend: SeriesLabelPosition,
}

/// The axes' ranges: all x from `x_from`, and all y (bands and `hline`) with a 5 % margin.
fn ranges(curves: &[Curve], x_from: f64, hline: Option<f64>) -> ((f64, f64), (f64, f64)) {
    let points = curves.iter().flat_map(|c| &c.points);
    let x_lo = points.clone().map(|p| p.0).fold(x_from, f64::min);
    let x_hi = points.clone().map(|p| p.0).fold(x_lo, f64::max).max(x_lo + 1.0);
    let lo = points.clone().map(|p| p.2).chain(hline).fold(f64::INFINITY, f64::min);
    let hi = points.map(|p| p.3).chain(hline).fold(f64::NEG_INFINITY, f64::max);
    let (lo, hi) = if lo.is_finite() { (lo, hi) } else { (0.0, 1.0) };
    let pad = (hi - lo).max(1.0) * 0.05;
    ((x_lo, x_hi), (lo - pad, hi + pad))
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
    let curves: Vec<Curve> = groups
        .iter()
        .enumerate()
        .map(|(k, g)| Curve {
            label: format!("{} (mean, band min–max of {})", g.label, seeds(g.runs.len())),
            colour: COLOURS[k % COLOURS.len()],
            points: aggregate(g).into_iter().map(|(s, m, lo, hi)| (s as f64, m, lo, hi)).collect(),
        })
        .collect();
    let axes = Axes {
        title,
        x_desc: "environment steps",
        y_desc: y_label,
        x_label: steps_label,
        x_from: 0.0,
        hline,
        legend: SeriesLabelPosition::LowerRight,
    };
    render(out, &axes, &curves)
}

/// Thresholds of a performance profile.
const PROFILE_POINTS: usize = 101;

/// Draws the groups' performance profiles into `out` (`.svg` or `.png`): per group, the
/// fraction of its runs' final evaluations above each threshold τ, with its 95 % band by
/// `boot` (rliable's `create_performance_profile`). Scores are returns when the groups share
/// one env, else normalised by `table`.
pub fn performance_profiles(
    out: &Path,
    title: &str,
    groups: &[RunGroup],
    table: &BTreeMap<String, Normalization>,
    boot: &Bootstrap,
) -> Result<(), String> {
    let envs: BTreeSet<Option<&String>> =
        groups.iter().flat_map(|g| &g.runs).map(|r| r.config.get("env.id")).collect();
    let normalise = envs.len() > 1;
    let scores: Vec<Vec<Vec<f64>>> = groups
        .iter()
        .map(|g| group_scores(g, normalise.then_some(table)))
        .collect::<Result<_, _>>()?;
    let all = scores.iter().flatten().flatten().copied();
    let lo = all.clone().fold(f64::INFINITY, f64::min);
    let hi = all.fold(f64::NEG_INFINITY, f64::max);
    let taus = linspace(lo, hi.max(lo + 1e-9), PROFILE_POINTS);
    let curves: Vec<Curve> = groups
        .iter()
        .zip(&scores)
        .enumerate()
        .map(|(k, (g, s))| {
            let (profile, bands) = boot.profile(s, &taus);
            let points = taus.iter().zip(profile).zip(bands);
            Curve {
                label: format!("{} ({}, 95 % band)", g.label, seeds(s.len())),
                colour: COLOURS[k % COLOURS.len()],
                points: points.map(|((&t, p), b)| (t, p, b.lo, b.hi)).collect(),
            }
        })
        .collect();
    let x_desc = if normalise {
        "normalised final evaluation τ (0 = random policy, 1 = reference)"
    } else {
        "final evaluation return τ"
    };
    let axes = Axes {
        title,
        x_desc,
        y_desc: "fraction of runs with score > τ",
        x_label: trim,
        x_from: lo,
        hline: None,
        legend: SeriesLabelPosition::UpperRight,
    };
    render(out, &axes, &curves)
}

/// Something drawn on a chart's area, by any plotters backend.
pub trait Chart {
    /// Draws it on `root`.
    fn draw<DB: DrawingBackend>(
        &self,
        root: DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>;
}

/// Writes `chart` to `out` at `size`, SVG or PNG by its extension, in the embedded font.
pub fn write_chart(out: &Path, size: (u32, u32), chart: &impl Chart) -> Result<(), String> {
    static REGISTER: Once = Once::new();
    REGISTER.call_once(|| {
        // The font is compiled in and known to parse; a failure would show as missing text.
        let _ = register_font(FONT, FontStyle::Normal, FONT_BYTES);
    });
    let fail = |e: String| format!("{}: {e}", out.display());
    match out.extension().and_then(|e| e.to_str()) {
        Some("svg") => chart
            .draw(SVGBackend::new(out, size).into_drawing_area())
            .map_err(|e| fail(e.to_string())),
        Some("png") => chart
            .draw(BitMapBackend::new(out, size).into_drawing_area())
            .map_err(|e| fail(e.to_string())),
        _ => Err(format!("{}: the plot must be a .svg or .png file", out.display())),
    }
}

/// A chart of curves with bands.
struct CurveChart<'a> {
    axes: &'a Axes<'a>,
    curves: &'a [Curve],
}

impl Chart for CurveChart<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        root: DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        draw(root, self.axes, self.curves)
    }
}

/// Writes the chart to `out`, SVG or PNG by its extension.
fn render(out: &Path, axes: &Axes, curves: &[Curve]) -> Result<(), String> {
    write_chart(out, SIZE, &CurveChart { axes, curves })
}

/// Draws the chart on `root`: axes with their units, bands, lines, `hline`, legend.
fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    axes: &Axes,
    curves: &[Curve],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let ((x_lo, x_hi), (y_lo, y_hi)) = ranges(curves, axes.x_from, axes.hline);
    let mut chart = ChartBuilder::on(&root)
        .caption(axes.title, (FONT, 20))
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(75)
        .build_cartesian_2d(x_lo..x_hi, y_lo..y_hi)?;
    chart
        .configure_mesh()
        .x_desc(axes.x_desc)
        .y_desc(axes.y_desc)
        .x_label_formatter(&|v| (axes.x_label)(*v))
        .y_label_formatter(&|v| trim(*v))
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 15))
        .bold_line_style(RGBColor(0xdd, 0xdd, 0xdd))
        .light_line_style(WHITE)
        .draw()?;
    for curve in curves {
        let upper = curve.points.iter().map(|p| (p.0, p.3));
        let lower = curve.points.iter().rev().map(|p| (p.0, p.2));
        let band = Polygon::new(upper.chain(lower).collect::<Vec<_>>(), curve.colour.mix(0.18));
        chart.draw_series(std::iter::once(band))?;
    }
    for curve in curves {
        let colour = curve.colour;
        let line = curve.points.iter().map(|p| (p.0, p.1));
        chart
            .draw_series(LineSeries::new(line, colour.stroke_width(2)))?
            .label(curve.label.as_str())
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 24, y)], colour.stroke_width(3)));
    }
    if let Some(h) = axes.hline {
        let grey = RGBColor(0x55, 0x55, 0x55);
        let line = [(x_lo, h), (x_hi, h)];
        chart
            .draw_series(DashedLineSeries::new(line, 8, 5, grey.stroke_width(1)))?
            .label(format!("target {}", trim(h)))
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 24, y)], grey));
    }
    chart
        .configure_series_labels()
        .position(axes.legend.clone())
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
