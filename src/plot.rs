//! Learning-curve plots as SVG: evaluation return against env steps, one colour per group,
//! the mean over seeds as a line and the min–max over seeds as a band.

use std::fmt::Write as _;

use crate::report::{RunGroup, aggregate};

const WIDTH: f64 = 820.0;
const HEIGHT: f64 = 500.0;
const LEFT: f64 = 80.0;
const RIGHT: f64 = 20.0;
const TOP: f64 = 50.0;
const BOTTOM: f64 = 60.0;
const COLOURS: [&str; 8] =
    ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf"];

/// About 4–7 round tick values covering `[lo, hi]`.
fn ticks(lo: f64, hi: f64) -> Vec<f64> {
    let span = (hi - lo).max(1e-9);
    let raw = span / 6.0;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| span / s <= 6.0)
        .unwrap_or(10.0 * mag);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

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

fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// An SVG of the groups' learning curves; `hline` draws a dashed reference (e.g. a target).
pub fn learning_curves_svg(title: &str, groups: &[RunGroup], hline: Option<f64>) -> String {
    let curves: Vec<_> = groups.iter().map(aggregate).collect();
    let points = curves.iter().flatten();
    let x_max = points.clone().map(|p| p.0 as f64).fold(0.0, f64::max).max(1.0);
    let mut y_lo = points.clone().map(|p| p.2).fold(f64::INFINITY, f64::min);
    let mut y_hi = points.map(|p| p.3).fold(f64::NEG_INFINITY, f64::max);
    if let Some(h) = hline {
        y_lo = y_lo.min(h);
        y_hi = y_hi.max(h);
    }
    if !y_lo.is_finite() {
        (y_lo, y_hi) = (0.0, 1.0);
    }
    let pad = (y_hi - y_lo).max(1.0) * 0.05;
    let (y_lo, y_hi) = (y_lo - pad, y_hi + pad);
    let (pw, ph) = (WIDTH - LEFT - RIGHT, HEIGHT - TOP - BOTTOM);
    let x = |v: f64| LEFT + v / x_max * pw;
    let y = |v: f64| TOP + (y_hi - v) / (y_hi - y_lo) * ph;

    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{WIDTH}" height="{HEIGHT}" viewBox="0 0 {WIDTH} {HEIGHT}" font-family="sans-serif" font-size="13">"#
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        s,
        r#"<text x="{}" y="28" text-anchor="middle" font-size="16">{}</text>"#,
        WIDTH / 2.0,
        escape(title)
    );
    // Grid and ticks.
    for t in ticks(0.0, x_max) {
        let _ = writeln!(
            s,
            r##"<line x1="{0:.1}" y1="{TOP}" x2="{0:.1}" y2="{1:.1}" stroke="#e5e5e5"/>"##,
            x(t),
            TOP + ph
        );
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{}</text>"#,
            x(t),
            TOP + ph + 18.0,
            steps_label(t)
        );
    }
    for t in ticks(y_lo, y_hi) {
        let _ = writeln!(
            s,
            r##"<line x1="{LEFT}" y1="{0:.1}" x2="{1:.1}" y2="{0:.1}" stroke="#e5e5e5"/>"##,
            y(t),
            LEFT + pw
        );
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{:.1}" text-anchor="end">{}</text>"#,
            LEFT - 6.0,
            y(t) + 4.0,
            trim(t)
        );
    }
    let _ = writeln!(
        s,
        r#"<rect x="{LEFT}" y="{TOP}" width="{pw}" height="{ph}" fill="none" stroke="black"/>"#
    );
    let _ = writeln!(
        s,
        r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">environment steps</text>"#,
        LEFT + pw / 2.0,
        HEIGHT - 15.0
    );
    let _ = writeln!(
        s,
        r#"<text x="18" y="{0:.1}" text-anchor="middle" transform="rotate(-90 18 {0:.1})">evaluation return (deterministic policy)</text>"#,
        TOP + ph / 2.0
    );
    if let Some(h) = hline {
        let _ = writeln!(
            s,
            r##"<line x1="{LEFT}" y1="{0:.1}" x2="{1:.1}" y2="{0:.1}" stroke="#555" stroke-dasharray="6 4"/>"##,
            y(h),
            LEFT + pw
        );
        let _ = writeln!(
            s,
            r##"<text x="{:.1}" y="{:.1}" text-anchor="end" fill="#555">target {}</text>"##,
            LEFT + pw - 6.0,
            y(h) - 6.0,
            trim(h)
        );
    }
    // Bands, then mean lines on top.
    for (k, curve) in curves.iter().enumerate() {
        let colour = COLOURS[k % COLOURS.len()];
        let upper = curve.iter().map(|p| format!("{:.1},{:.1}", x(p.0 as f64), y(p.3)));
        let lower = curve.iter().rev().map(|p| format!("{:.1},{:.1}", x(p.0 as f64), y(p.2)));
        let band: Vec<String> = upper.chain(lower).collect();
        let _ = writeln!(
            s,
            r#"<polygon points="{}" fill="{colour}" fill-opacity="0.18" stroke="none"/>"#,
            band.join(" ")
        );
    }
    for (k, curve) in curves.iter().enumerate() {
        let colour = COLOURS[k % COLOURS.len()];
        let line: Vec<String> =
            curve.iter().map(|p| format!("{:.1},{:.1}", x(p.0 as f64), y(p.1))).collect();
        let _ = writeln!(
            s,
            r#"<polyline points="{}" fill="none" stroke="{colour}" stroke-width="2"/>"#,
            line.join(" ")
        );
    }
    // Legend in the lower right, where rising learning curves leave room, on a white box so
    // that curves passing underneath do not hide it.
    let (lx, bottom) = (LEFT + pw - 400.0, TOP + ph - 16.0);
    let top = bottom - 20.0 * (groups.len() - 1) as f64;
    let _ = writeln!(
        s,
        r##"<rect x="{}" y="{:.1}" width="390" height="{:.1}" fill="white" fill-opacity="0.85" stroke="#ccc"/>"##,
        lx - 8.0,
        top - 13.0,
        bottom - top + 24.0
    );
    for (k, group) in groups.iter().enumerate() {
        let colour = COLOURS[k % COLOURS.len()];
        let ly = top + 20.0 * k as f64;
        let _ = writeln!(
            s,
            r#"<line x1="{lx}" y1="{ly:.1}" x2="{}" y2="{ly:.1}" stroke="{colour}" stroke-width="3"/>"#,
            lx + 24.0
        );
        let label = format!("{} (mean and min–max of {} seeds)", group.label, group.runs.len());
        let _ =
            writeln!(s, r#"<text x="{}" y="{:.1}">{}</text>"#, lx + 30.0, ly + 4.0, escape(&label));
    }
    s.push_str("</svg>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_and_cover_the_range() {
        assert_eq!(ticks(0.0, 200_000.0), vec![0.0, 50_000.0, 100_000.0, 150_000.0, 200_000.0]);
        let t = ticks(-1300.0, -100.0);
        assert!(
            t.first().unwrap() >= &-1300.0 && t.last().unwrap() <= &-100.0 && t.len() >= 4,
            "{t:?}"
        );
        assert_eq!(steps_label(1_500_000.0), "1.5M");
        assert_eq!(steps_label(50_000.0), "50k");
    }
}
