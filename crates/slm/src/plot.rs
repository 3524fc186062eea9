//! The learning curve as a PNG (plotters, bitmap backend), drawn without text so that no
//! system font is needed; the report names the axes.

use std::path::Path;

use plotters::prelude::*;

use crate::{SlmError, TrainOutcome};

/// Width and height of the chart (px).
const SIZE_PX: (u32, u32) = (900, 500);

/// The reward range the chart shows: every rollout and both evaluation means, padded by 5 %.
pub fn reward_range(outcome: &TrainOutcome) -> (f64, f64) {
    let ev = &outcome.evaluation;
    let (lo, hi) = outcome
        .history
        .iter()
        .flat_map(|h| h.rollouts.iter().map(|r| r.metrics.reward))
        .chain([ev.start.mean_reward, ev.learned.mean_reward])
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if !(lo.is_finite() && hi.is_finite()) {
        return (-1.0, 0.0);
    }
    let pad = ((hi - lo) * 0.05).max(1e-6);
    (lo - pad, hi + pad)
}

/// Draws the learning curve of `outcome` into the PNG file `path`.
pub fn learning_curve(path: &Path, outcome: &TrainOutcome) -> Result<(), SlmError> {
    draw(path, outcome).map_err(|e| SlmError::Plot {
        path: path.to_owned(),
        message: e.to_string(),
    })
}

fn draw(path: &Path, outcome: &TrainOutcome) -> Result<(), Box<dyn std::error::Error>> {
    let root = BitMapBackend::new(path, SIZE_PX).into_drawing_area();
    root.fill(&WHITE)?;
    let iterations = outcome.history.len().max(1) as f64;
    let (lo, hi) = reward_range(outcome);
    let x_range = 0.5..iterations + 0.5;
    let mut chart = ChartBuilder::on(&root)
        .margin(20)
        .build_cartesian_2d(x_range.clone(), lo..hi)?;
    let grid = RGBColor(225, 225, 225);
    for k in 0..=10 {
        let f = f64::from(k) / 10.0;
        let y = lo + f * (hi - lo);
        let x = x_range.start + f * (x_range.end - x_range.start);
        chart.draw_series(LineSeries::new(
            [(x_range.start, y), (x_range.end, y)],
            grid,
        ))?;
        chart.draw_series(LineSeries::new([(x, lo), (x, hi)], grid))?;
    }
    let dots = outcome.history.iter().enumerate().flat_map(|(i, h)| {
        h.rollouts.iter().map(move |r| {
            Circle::new(
                (i as f64 + 1.0, r.metrics.reward),
                2,
                RGBColor(150, 150, 150).filled(),
            )
        })
    });
    chart.draw_series(dots)?;
    let mean = outcome.history.iter().enumerate().map(|(i, h)| {
        let m = h.rollouts.iter().map(|r| r.metrics.reward).sum::<f64>()
            / h.rollouts.len().max(1) as f64;
        (i as f64 + 1.0, m)
    });
    chart.draw_series(LineSeries::new(mean, BLUE.stroke_width(2)))?;
    let best = outcome.history.iter().enumerate().map(|(i, h)| {
        let b = h
            .fitness
            .iter()
            .map(|f| -f)
            .fold(f64::NEG_INFINITY, f64::max);
        (i as f64 + 1.0, b)
    });
    chart.draw_series(LineSeries::new(best, GREEN.stroke_width(2)))?;
    let ev = &outcome.evaluation;
    for (v, c) in [(ev.start.mean_reward, RED), (ev.learned.mean_reward, BLACK)] {
        chart.draw_series(LineSeries::new(
            [(x_range.start, v), (x_range.end, v)],
            c.stroke_width(1),
        ))?;
    }
    root.present()?;
    Ok(())
}
