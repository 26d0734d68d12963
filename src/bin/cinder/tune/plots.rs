//! A study's plots (SVG and PNG): the optimisation history (each complete trial's value by
//! trial number, the best so far as a line, pruned trials at their last evaluation) and the
//! value against each searched parameter, one panel each (log axes for `loguniform`, the
//! values' names for `choice`).

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use cinder::tune::{Dist, Param, Trial, TrialState};

use crate::plot::{COLOURS, Chart, FONT, SIZE, trim, write_chart};

/// The history plot's file stem in the study folder.
pub const HISTORY: &str = "history";
/// The parameters plot's file stem.
pub const PARAMS: &str = "params";

/// Writes `DIR/history.{svg,png}` and `DIR/params.{svg,png}`; nothing before a trial has
/// a value.
pub fn write_plots(
    dir: &Path,
    space: &[Param],
    trials: &[Trial],
    objective: &str,
) -> Result<(), String> {
    let points = Points::of(trials);
    if points.complete.is_empty() && points.pruned.is_empty() {
        return Ok(());
    }
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let history = History { points: &points, objective };
    let panels = ParamPanels { points: &points, space, trials, objective };
    let rows = space.len().div_ceil(2) as u32;
    let params_size = (SIZE.0, 60 + 300 * rows);
    for ext in ["svg", "png"] {
        write_chart(&dir.join(format!("{HISTORY}.{ext}")), SIZE, &history)?;
        write_chart(&dir.join(format!("{PARAMS}.{ext}")), params_size, &panels)?;
    }
    Ok(())
}

/// The trials' values: `(trial index in the list, value)`.
struct Points {
    complete: Vec<(usize, f64)>,
    /// Pruned trials at their last reported value.
    pruned: Vec<(usize, f64)>,
    numbers: Vec<u64>,
}

impl Points {
    fn of(trials: &[Trial]) -> Points {
        let mut points = Points { complete: Vec::new(), pruned: Vec::new(), numbers: Vec::new() };
        for (i, t) in trials.iter().enumerate() {
            points.numbers.push(t.number);
            match (t.state, t.value, t.reports.last()) {
                (TrialState::Complete, Some(v), _) if v.is_finite() => points.complete.push((i, v)),
                (TrialState::Pruned, _, Some(r)) if r.value.is_finite() => {
                    points.pruned.push((i, r.value))
                }
                _ => {}
            }
        }
        points
    }

    /// The y range of every point, with a margin.
    fn y_range(&self) -> (f64, f64) {
        let all = self.complete.iter().chain(&self.pruned).map(|p| p.1);
        let lo = all.clone().fold(f64::INFINITY, f64::min);
        let hi = all.fold(f64::NEG_INFINITY, f64::max);
        let pad = (hi - lo).max(1e-9) * 0.06;
        (lo - pad, hi + pad)
    }
}

const GREY: RGBColor = RGBColor(0x99, 0x99, 0x99);
const MESH: RGBColor = RGBColor(0xdd, 0xdd, 0xdd);

struct History<'a> {
    points: &'a Points,
    objective: &'a str,
}

impl Chart for History<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        root: DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        root.fill(&WHITE)?;
        let p = self.points;
        let n = p.numbers.last().map_or(1, |&x| x + 1) as f64;
        let (y_lo, y_hi) = p.y_range();
        let mut chart = ChartBuilder::on(&root)
            .caption("optimisation history", (FONT, 20))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(75)
            .build_cartesian_2d(-0.5..n - 0.5, y_lo..y_hi)?;
        chart
            .configure_mesh()
            .x_desc("trial")
            .y_desc(format!("objective ({})", self.objective))
            .x_label_formatter(&|v| format!("{v:.0}"))
            .y_label_formatter(&|v| trim(*v))
            .label_style((FONT, 14))
            .axis_desc_style((FONT, 15))
            .bold_line_style(MESH)
            .light_line_style(WHITE)
            .draw()?;
        let number = |i: usize| p.numbers[i] as f64;
        let blue = COLOURS[0];
        chart
            .draw_series(p.pruned.iter().map(|&(i, v)| Cross::new((number(i), v), 4, GREY)))?
            .label("pruned (its last evaluation)")
            .legend(|(x, y)| Cross::new((x + 12, y), 4, GREY));
        chart
            .draw_series(
                p.complete.iter().map(|&(i, v)| Circle::new((number(i), v), 4, blue.filled())),
            )?
            .label("complete")
            .legend(move |(x, y)| Circle::new((x + 12, y), 4, blue.filled()));
        let mut best = f64::NEG_INFINITY;
        let running: Vec<(f64, f64)> = p
            .complete
            .iter()
            .map(|&(i, v)| {
                best = best.max(v);
                (number(i), best)
            })
            .collect();
        let red = COLOURS[1];
        let mut steps = Vec::new();
        for (k, &(x, y)) in running.iter().enumerate() {
            if k > 0 {
                steps.push((x, running[k - 1].1));
            }
            steps.push((x, y));
        }
        if let Some(&(_, y)) = running.last() {
            steps.push((n - 0.5, y));
        }
        chart
            .draw_series(LineSeries::new(steps, red.stroke_width(2)))?
            .label("best so far")
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 24, y)], red.stroke_width(3)));
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .label_font((FONT, 13))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(0xcc, 0xcc, 0xcc))
            .draw()?;
        root.present()
    }
}

struct ParamPanels<'a> {
    points: &'a Points,
    space: &'a [Param],
    trials: &'a [Trial],
    objective: &'a str,
}

impl Chart for ParamPanels<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        root: DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        root.fill(&WHITE)?;
        let root = root.titled(
            &format!("objective ({}) against each parameter", self.objective),
            (FONT, 20),
        )?;
        let rows = self.space.len().div_ceil(2);
        let panels = root.split_evenly((rows, 2));
        let (y_lo, y_hi) = self.points.y_range();
        for (k, (param, area)) in self.space.iter().zip(&panels).enumerate() {
            let (x_lo, x_hi) = param.dist.internal_bounds();
            let (x_lo, x_hi) = match &param.dist {
                Dist::Choice { values } => (-0.5, values.len() as f64 - 0.5),
                _ => (x_lo, x_hi),
            };
            let mut chart = ChartBuilder::on(area)
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(65)
                .build_cartesian_2d(x_lo..x_hi, y_lo..y_hi)?;
            let label = |x: &f64| match &param.dist {
                Dist::LogUniform { .. } => format!("{:.1e}", x.exp()),
                Dist::Choice { values } => {
                    let i = x.round();
                    if (x - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < values.len() {
                        values[i as usize].clone()
                    } else {
                        String::new()
                    }
                }
                Dist::Int { .. } => format!("{x:.0}"),
                Dist::Uniform { .. } => trim(*x),
            };
            let x_labels = match &param.dist {
                Dist::Choice { values } => values.len().max(2),
                _ => 6,
            };
            chart
                .configure_mesh()
                .x_desc(param.key.as_str())
                .x_labels(x_labels)
                .x_label_formatter(&label)
                .y_label_formatter(&|v| trim(*v))
                .label_style((FONT, 12))
                .axis_desc_style((FONT, 14))
                .bold_line_style(MESH)
                .light_line_style(WHITE)
                .draw()?;
            // A choice's internal value is its index; its dot sits on the category.
            let x_of = |i: usize| {
                let internal = self.trials[i].params.get(k).map_or(f64::NAN, |p| p.internal);
                match param.dist {
                    Dist::Choice { .. } => internal.floor(),
                    _ => internal,
                }
            };
            chart.draw_series(
                self.points.pruned.iter().map(|&(i, v)| Cross::new((x_of(i), v), 4, GREY)),
            )?;
            chart.draw_series(
                self.points
                    .complete
                    .iter()
                    .map(|&(i, v)| Circle::new((x_of(i), v), 4, COLOURS[0].filled())),
            )?;
        }
        root.present()
    }
}
