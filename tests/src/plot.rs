//! SVG line charts for the benches (plotters' SVG backend): mtp-bench's Figure 20 and
//! ptp-bench's planning times. One function, [`line_chart`], so every bench draws alike.

use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// One line of a chart: its legend name and its `(x, y)` points.
pub struct Series {
    /// The legend entry.
    pub name: String,
    /// The points, in drawing order.
    pub points: Vec<(f64, f64)>,
}

/// What a chart shows.
pub struct Chart<'a> {
    /// The caption.
    pub title: &'a str,
    /// The x axis' label.
    pub x_label: &'a str,
    /// The y axis' label.
    pub y_label: &'a str,
    /// A logarithmic y axis (non-positive values are left out).
    pub log_y: bool,
}

/// The plots folder: `--plots DIR` from `args`, else `target/plots`.
pub fn plots_dir(args: &[String]) -> PathBuf {
    args.iter()
        .position(|a| a == "--plots")
        .and_then(|i| args.get(i + 1))
        .map_or_else(|| PathBuf::from("target/plots"), PathBuf::from)
}

/// A file name part for `name`: lowercase ASCII letters and digits, `-` for anything else.
pub fn slug(name: &str) -> String {
    name.to_ascii_lowercase()
        .replace(|c: char| !c.is_ascii_alphanumeric(), "-")
}

/// [`line_chart`], then says so: `wrote FILE` on stdout (nothing with `quiet`, when stdout is
/// for JSON), or the error on stderr (a plot is not worth stopping a bench for).
pub fn save(file: &Path, chart: &Chart<'_>, series: &[Series], quiet: bool) {
    match line_chart(file, chart, series) {
        Ok(()) if !quiet => println!("wrote {}", file.display()),
        Ok(()) => {}
        Err(e) => eprintln!("cannot write the plot {}: {e}", file.display()),
    }
}

const COLOURS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

/// Draws `series` as lines with point marks into the SVG file `file` (folders created).
pub fn line_chart(file: &Path, chart: &Chart<'_>, series: &[Series]) -> Result<(), String> {
    if let Some(dir) = file.parent() {
        std::fs::create_dir_all(dir).map_err(|e| e.to_string())?;
    }
    let keep = |p: &&(f64, f64)| p.0.is_finite() && p.1.is_finite() && (!chart.log_y || p.1 > 0.0);
    let all: Vec<(f64, f64)> = series
        .iter()
        .flat_map(|s| s.points.iter().filter(keep).copied())
        .collect();
    let (x0, x1) = bounds(all.iter().map(|p| p.0));
    let (y0, y1) = bounds(all.iter().map(|p| p.1));
    let root = SVGBackend::new(file, (900, 540)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let mut b = ChartBuilder::on(&root);
    b.caption(chart.title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(64);
    let e = |e: DrawingAreaErrorKind<_>| e.to_string();
    let pad = (x1 - x0) * 0.02;
    let xr = (x0 - pad)..(x1 + pad);
    if chart.log_y {
        let y = (y0 * 0.8..y1 * 1.25).log_scale();
        draw(
            &mut b.build_cartesian_2d(xr, y).map_err(e)?,
            chart,
            series,
            keep,
        )?;
    } else {
        let ypad = (y1 - y0).max(1e-9) * 0.05;
        let y = (y0 - ypad)..(y1 + ypad);
        draw(
            &mut b.build_cartesian_2d(xr, y).map_err(e)?,
            chart,
            series,
            keep,
        )?;
    }
    root.present().map_err(|e| e.to_string())
}

/// The axes, lines, marks and legend (one code path for the linear and the log axis).
fn draw<'a, Y>(
    c: &mut ChartContext<
        'a,
        SVGBackend<'a>,
        Cartesian2d<plotters::coord::types::RangedCoordf64, Y>,
    >,
    chart: &Chart<'_>,
    series: &[Series],
    keep: impl Fn(&&(f64, f64)) -> bool,
) -> Result<(), String>
where
    Y: Ranged<ValueType = f64> + plotters::coord::ranged1d::ValueFormatter<f64>,
{
    c.configure_mesh()
        .x_label_formatter(&|x| format!("{x}"))
        .x_desc(chart.x_label)
        .y_desc(chart.y_label)
        .draw()
        .map_err(|e| e.to_string())?;
    for (i, s) in series.iter().enumerate() {
        let colour = COLOURS[i % COLOURS.len()];
        let pts: Vec<(f64, f64)> = s.points.iter().filter(&keep).copied().collect();
        c.draw_series(LineSeries::new(pts.clone(), colour.stroke_width(2)))
            .map_err(|e| e.to_string())?
            .label(s.name.as_str())
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 18, y)], colour.stroke_width(2)));
        c.draw_series(pts.iter().map(|p| Circle::new(*p, 3, colour.filled())))
            .map_err(|e| e.to_string())?;
    }
    c.configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperMiddle)
        .draw()
        .map_err(|e| e.to_string())
}

/// The smallest and largest value (0..1 for none, a small span around a single value).
fn bounds(v: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = v.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
        (a.min(x), b.max(x))
    });
    if !lo.is_finite() {
        (0.0, 1.0)
    } else if hi - lo < 1e-12 {
        (lo - 0.5 * lo.abs().max(1.0), hi + 0.5 * hi.abs().max(1.0))
    } else {
        (lo, hi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_an_svg_with_both_series() {
        let dir = std::env::temp_dir().join(format!("mgp-plot-{}", std::process::id()));
        let file = dir.join("t.svg");
        let s = [
            Series {
                name: "alpha".into(),
                points: vec![(1.0, 10.0), (2.0, 1.0), (3.0, 0.5)],
            },
            Series {
                name: "beta".into(),
                points: vec![(1.0, 3.0), (3.0, f64::INFINITY)],
            },
        ];
        for log_y in [false, true] {
            let c = Chart {
                title: "t",
                x_label: "x",
                y_label: "y",
                log_y,
            };
            line_chart(&file, &c, &s).unwrap();
            let svg = std::fs::read_to_string(&file).unwrap();
            assert!(svg.starts_with("<svg") && svg.contains("alpha") && svg.contains("beta"));
        }
        let _ = std::fs::remove_dir_all(dir);
    }
}
