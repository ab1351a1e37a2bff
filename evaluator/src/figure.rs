//! The training curve as an SVG figure, from a run's `train.jsonl`: episodic return (each match
//! and a rolling mean) above; rolling win rate, opponent skill and epsilon below, on [0, 1].

use serde::Deserialize;
use std::fmt::Write;

/// The fields of a `train.jsonl` line the figure uses.
#[derive(Clone, Debug, Deserialize)]
pub struct TrainingPoint {
    pub r#match: u64,
    #[serde(rename = "return")]
    pub episode_return: f64,
    pub won: bool,
    pub skill: f64,
    pub epsilon: f64,
}

pub fn read_training_log(text: &str) -> anyhow::Result<Vec<TrainingPoint>> {
    text.lines()
        .filter(|l| !l.trim().is_empty())
        .enumerate()
        .map(|(i, line)| {
            serde_json::from_str(line).map_err(|e| anyhow::anyhow!("line {}: {e}", i + 1))
        })
        .collect()
}

/// Trailing mean over up to `window` values.
pub fn rolling_mean(values: &[f64], window: usize) -> Vec<f64> {
    let mut sum = 0.0;
    values
        .iter()
        .enumerate()
        .map(|(i, &v)| {
            sum += v;
            if i >= window {
                sum -= values[i - window];
            }
            sum / (i + 1).min(window) as f64
        })
        .collect()
}

const WIDTH: f64 = 900.0;
const PANEL_HEIGHT: f64 = 220.0;
const LEFT: f64 = 60.0;
const RIGHT: f64 = 20.0;
const TOP: f64 = 30.0;
const GAP: f64 = 50.0;

struct Panel {
    top: f64,
    y_min: f64,
    y_max: f64,
    x_max: f64,
}

impl Panel {
    fn x(&self, x: f64) -> f64 {
        LEFT + (WIDTH - LEFT - RIGHT) * x / self.x_max.max(1.0)
    }

    fn y(&self, y: f64) -> f64 {
        self.top + PANEL_HEIGHT * (1.0 - (y - self.y_min) / (self.y_max - self.y_min))
    }

    fn polyline(&self, out: &mut String, ys: &[f64], style: &str) {
        let points: Vec<String> = ys
            .iter()
            .enumerate()
            .map(|(i, &y)| format!("{:.1},{:.1}", self.x(i as f64), self.y(y)))
            .collect();
        let _ = writeln!(out, r#"<polyline fill="none" {style} points="{}"/>"#, points.join(" "));
    }

    fn axes(&self, out: &mut String, label: &str, ticks: &[f64]) {
        let (x0, x1) = (self.x(0.0), self.x(self.x_max));
        let (y0, y1) = (self.y(self.y_min), self.y(self.y_max));
        let _ = writeln!(
            out,
            r##"<rect x="{x0}" y="{y1}" width="{}" height="{}" fill="none" stroke="#888"/>"##,
            x1 - x0,
            y0 - y1
        );
        for &t in ticks {
            let y = self.y(t);
            let _ = writeln!(
                out,
                r##"<line x1="{x0}" x2="{x1}" y1="{y:.1}" y2="{y:.1}" stroke="#eee"/><text x="{}" y="{:.1}" text-anchor="end" font-size="11">{t}</text>"##,
                x0 - 4.0,
                y + 4.0
            );
        }
        let _ = writeln!(out, r#"<text x="{x0}" y="{}" font-size="13">{label}</text>"#, y1 - 8.0);
    }
}

/// The figure as an SVG document.
pub fn training_curve_svg(title: &str, points: &[TrainingPoint]) -> String {
    let returns: Vec<f64> = points.iter().map(|p| p.episode_return).collect();
    let wins: Vec<f64> = points.iter().map(|p| f64::from(u8::from(p.won))).collect();
    let x_max = points.len().saturating_sub(1) as f64;
    let (low, high) =
        returns.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &r| (l.min(r), h.max(r)));
    // The return axis in steps of 20 around the data.
    let (low, high) = if low.is_finite() {
        let (low, high) = ((low / 20.0).floor() * 20.0, (high / 20.0).ceil() * 20.0);
        (low, if high > low { high } else { low + 20.0 })
    } else {
        (0.0, 20.0)
    };
    let height = TOP + 2.0 * PANEL_HEIGHT + GAP + 40.0;
    let mut out = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{WIDTH}" height="{height}" font-family="sans-serif">
<rect width="100%" height="100%" fill="white"/>
<text x="{LEFT}" y="18" font-size="15">{title}</text>
"#
    );
    let upper = Panel { top: TOP + 10.0, y_min: low, y_max: high, x_max };
    let ticks: Vec<f64> =
        (0..=4).map(|k| (low + (high - low) * f64::from(k) / 4.0).round()).collect();
    upper.axes(&mut out, "episodic return (points: each match; line: mean of the last 25)", &ticks);
    for (i, &r) in returns.iter().enumerate() {
        let _ = writeln!(
            out,
            r##"<circle cx="{:.1}" cy="{:.1}" r="1.2" fill="#9ab"/>"##,
            upper.x(i as f64),
            upper.y(r)
        );
    }
    upper.polyline(&mut out, &rolling_mean(&returns, 25), r##"stroke="#1f4e9c" stroke-width="2""##);
    let lower = Panel { top: TOP + PANEL_HEIGHT + GAP + 10.0, y_min: 0.0, y_max: 1.0, x_max };
    lower.axes(
        &mut out,
        "win rate over the last 100 matches (green), opponent skill (red), epsilon (grey)",
        &[0.0, 0.25, 0.5, 0.75, 1.0],
    );
    lower.polyline(&mut out, &rolling_mean(&wins, 100), r##"stroke="#2a8d3c" stroke-width="2""##);
    lower.polyline(
        &mut out,
        &points.iter().map(|p| p.skill).collect::<Vec<_>>(),
        r##"stroke="#c0392b" stroke-width="1.5""##,
    );
    lower.polyline(
        &mut out,
        &points.iter().map(|p| p.epsilon).collect::<Vec<_>>(),
        r##"stroke="#999" stroke-dasharray="4 3""##,
    );
    let axis_y = lower.y(0.0) + 16.0;
    for k in 0..=5 {
        let m = x_max * f64::from(k) / 5.0;
        let label = points.get(m as usize).map_or(0, |p| p.r#match);
        let _ = writeln!(
            out,
            r#"<text x="{:.1}" y="{axis_y}" text-anchor="middle" font-size="11">{label}</text>"#,
            lower.x(m)
        );
    }
    let _ = writeln!(
        out,
        r#"<text x="{}" y="{}" text-anchor="middle" font-size="12">match</text>"#,
        WIDTH / 2.0,
        axis_y + 16.0
    );
    out.push_str("</svg>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rolling_mean_over_a_trailing_window() {
        assert_eq!(rolling_mean(&[1.0, 2.0, 3.0, 4.0], 2), vec![1.0, 1.5, 2.5, 3.5]);
        assert_eq!(rolling_mean(&[], 3), Vec::<f64>::new());
    }

    #[test]
    fn figure_has_a_line_per_series_and_a_point_per_match() {
        let log = (0..30)
            .map(|i| {
                format!(
                    r#"{{"match":{i},"return":{},"won":{},"skill":0.4,"epsilon":0.9,"steps":1}}"#,
                    i * 2,
                    i % 3 != 0
                )
            })
            .collect::<Vec<_>>()
            .join("\n");
        let points = read_training_log(&log).unwrap();
        let svg = training_curve_svg("test", &points);
        assert_eq!(svg.matches("<circle").count(), 30);
        assert_eq!(svg.matches("<polyline").count(), 4);
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        assert!(read_training_log("{\"match\": 1}").is_err());
    }
}
