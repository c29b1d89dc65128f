//! The paper's figures, as PNG and SVG (plotters, an embedded font, no
//! system libraries): Fig. 9, the road; Figs. 10-12, the chassis' vertical
//! acceleration, velocity and position, every method overlaid. For a
//! spatial model: the road of each track, and the chassis' height, roll,
//! pitch and vertical acceleration.

use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;
use vehsim_forces::{Road, RoadProfile, Track};
use vehsim_model::{Model, Space};

use crate::compare::Comparison;
use crate::output::write_file_atomically;
use crate::{Error, Method};

/// One line of a figure.
struct Line {
    label: String,
    points: Vec<(f64, f64)>,
    colour: RGBColor,
    /// Dash length and gap in pixels (0: solid).
    dash: (u32, u32),
}

/// One figure: what its axes say and its lines.
struct Figure {
    file: &'static str,
    title: String,
    x_label: &'static str,
    y_label: &'static str,
    lines: Vec<Line>,
}

const WIDTH: u32 = 1000;
const HEIGHT: u32 = 560;

fn style(method: Method) -> (RGBColor, (u32, u32)) {
    match method {
        Method::Recursive => (RGBColor(20, 20, 20), (0, 0)),
        Method::Superelement => (RGBColor(31, 119, 180), (14, 8)),
        Method::VelocityTransform => (RGBColor(44, 160, 44), (6, 10)),
        Method::Cartesian => (RGBColor(214, 39, 40), (2, 8)),
    }
}

/// Axis numbers without "-0" and with as few digits as the range needs.
fn tick(v: f64, span: f64) -> String {
    let digits = if span > 0.0 { (2.0 - span.log10().floor()).clamp(0.0, 6.0) as usize } else { 2 };
    let s = format!("{v:.digits$}");
    if s.trim_start_matches('-').chars().all(|c| c == '0' || c == '.') {
        format!("{:.digits$}", 0.0)
    } else {
        s
    }
}

fn draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, f: &Figure) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let (mut x0, mut x1, mut y0, mut y1) =
        (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for (x, y) in f.lines.iter().flat_map(|l| l.points.iter()) {
        (x0, x1, y0, y1) = (x0.min(*x), x1.max(*x), y0.min(*y), y1.max(*y));
    }
    let pad = 0.06 * (y1 - y0).max(1e-9);
    let (y0, y1) = (y0 - pad, y1 + pad);
    let mut chart = ChartBuilder::on(&root)
        .caption(&f.title, ("sans-serif", 22))
        .margin(14)
        .x_label_area_size(48)
        .y_label_area_size(86)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(err)?;
    let (xs, ys) = (x1 - x0, y1 - y0);
    chart
        .configure_mesh()
        .x_desc(f.x_label)
        .y_desc(f.y_label)
        .axis_desc_style(("sans-serif", 17))
        .label_style(("sans-serif", 14))
        .x_label_formatter(&|v| tick(*v, xs))
        .y_label_formatter(&|v| tick(*v, ys))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(err)?;
    for line in &f.lines {
        let stroke = ShapeStyle { color: line.colour.to_rgba(), filled: false, stroke_width: 2 };
        let legend = move |(x, y): (i32, i32)| PathElement::new(vec![(x, y), (x + 24, y)], stroke);
        let series = if line.dash.0 == 0 {
            chart.draw_series(LineSeries::new(line.points.iter().copied(), stroke)).map_err(err)?
        } else {
            chart
                .draw_series(DashedLineSeries::new(
                    line.points.iter().copied(),
                    line.dash.0,
                    line.dash.1,
                    stroke,
                ))
                .map_err(err)?
        };
        series.label(line.label.clone()).legend(legend);
    }
    if f.lines.len() > 1 {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.9))
            .border_style(RGBColor(180, 180, 180))
            .label_font(("sans-serif", 15))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(err)?;
    }
    root.present().map_err(err)
}

/// The range of distances where `profile` is not flat, if anywhere.
fn uneven(profile: &RoadProfile) -> Option<(f64, f64)> {
    match profile {
        RoadProfile::Bump(bump) => {
            Some((bump.start - 0.5 * bump.length, bump.start + 1.5 * bump.length))
        }
        RoadProfile::Table(t) => {
            let p = t.points();
            Some((p[0][0], p[p.len() - 1][0]))
        }
        RoadProfile::Flat => None,
    }
}

/// The road under the run: where it is not flat, or the travelled range;
/// one line per track.
fn road_figure(model: &Model, comparison: &Comparison, file: &'static str, title: &str) -> Figure {
    let travelled = comparison.reference().trajectory.column("x_B").unwrap_or_default();
    let (start, end) =
        (travelled.first().copied().unwrap_or(0.0), travelled.last().copied().unwrap_or(1.0));
    let tracks = model.ground().tracks();
    let (a, b) = tracks
        .iter()
        .filter_map(uneven)
        .reduce(|(a0, b0), (a1, b1)| (a0.min(a1), b0.max(b1)))
        .unwrap_or((start - 2.0, end + 2.0));
    let lines = tracks
        .iter()
        .enumerate()
        .map(|(k, profile)| Line {
            label: match tracks.len() {
                1 => "h(x)".into(),
                _ => format!("{} track", Track::ALL[k].name()),
            },
            points: (0..=800)
                .map(|j| a + (b - a) * j as f64 / 800.0)
                .map(|x| (x, profile.height(x)))
                .collect(),
            colour: if k == 0 { RGBColor(20, 20, 20) } else { RGBColor(31, 119, 180) },
            dash: if k == 0 { (0, 0) } else { (14, 8) },
        })
        .collect();
    Figure {
        file,
        title: format!("{title} ({})", vehsim_topology::escape(&comparison.model)),
        x_label: match model.space() {
            Space::Planar => "x (m)",
            Space::Spatial => "distance along the road (m)",
        },
        y_label: "road height h (m)",
        lines,
    }
}

fn response_figure(
    comparison: &Comparison,
    file: &'static str,
    title: &str,
    column: &str,
    y_label: &'static str,
) -> Figure {
    let lines = comparison
        .runs
        .iter()
        .rev() // the recursive formula first, underneath the dashed lines
        .map(|r| {
            let t = r.trajectory.column("t").unwrap_or_default();
            let y = r.trajectory.column(column).unwrap_or_default();
            let (colour, dash) = style(r.method);
            Line {
                label: r.method.name().to_owned(),
                points: t.into_iter().zip(y).collect(),
                colour,
                dash,
            }
        })
        .collect();
    Figure {
        file,
        title: format!("{title} ({})", vehsim_topology::escape(&comparison.model)),
        x_label: "t (s)",
        y_label,
        lines,
    }
}

/// Figs. 9-12 of the paper.
fn planar_figures(model: &Model, comparison: &Comparison) -> Vec<Figure> {
    vec![
        road_figure(model, comparison, "fig09-road-profile", "Fig. 9  Road profile"),
        response_figure(
            comparison,
            "fig10-vertical-acceleration",
            "Fig. 10  Vertical acceleration of chassis",
            "y_B_ddot",
            "d²y_B/dt² (m/s²)",
        ),
        response_figure(
            comparison,
            "fig11-vertical-velocity",
            "Fig. 11  Vertical velocity of chassis",
            "y_B_dot",
            "dy_B/dt (m/s)",
        ),
        response_figure(
            comparison,
            "fig12-vertical-position",
            "Fig. 12  Vertical position of chassis",
            "y_B",
            "y_B (m)",
        ),
    ]
}

/// The spatial study's figures: the tracks, and the chassis' height,
/// roll, pitch and vertical acceleration.
fn spatial_figures(model: &Model, comparison: &Comparison) -> Vec<Figure> {
    vec![
        road_figure(model, comparison, "road-profiles", "Road profile of each track"),
        response_figure(
            comparison,
            "chassis-height",
            "Height of the chassis' mass centre",
            "z_B",
            "z_B (m)",
        ),
        response_figure(
            comparison,
            "chassis-roll",
            "Roll of the chassis",
            "roll_B",
            "roll_B (rad)",
        ),
        response_figure(
            comparison,
            "chassis-pitch",
            "Pitch of the chassis (positive nose down)",
            "pitch_B",
            "pitch_B (rad)",
        ),
        response_figure(
            comparison,
            "chassis-vertical-acceleration",
            "Vertical acceleration of the chassis",
            "z_B_ddot",
            "d²z_B/dt² (m/s²)",
        ),
    ]
}

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The embedded DejaVu Sans is valid; plotters only fails on a malformed font.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
    });
}

/// Writes Figs. 9-12 (a spatial model: the tracks, and the chassis'
/// height, roll, pitch and vertical acceleration) into `dir` (created if
/// missing) as PNG and SVG and returns the files written. Each file
/// appears only once complete.
///
/// # Errors
/// [`Error::Write`] when `dir` or a file cannot be written, or a figure
/// cannot be drawn.
pub fn write_figures(
    dir: &Path,
    model: &Model,
    comparison: &Comparison,
) -> Result<Vec<PathBuf>, Error> {
    register_font();
    std::fs::create_dir_all(dir).map_err(|source| Error::Write { path: dir.to_owned(), source })?;
    let figures = match model.space() {
        Space::Planar => planar_figures(model, comparison),
        Space::Spatial => spatial_figures(model, comparison),
    };
    let mut written = Vec::new();
    for f in &figures {
        let drawing =
            |e: String| Error::Write { path: dir.join(f.file), source: std::io::Error::other(e) };
        // PNG: drawn to a temporary file beside the target, renamed when done.
        let png = dir.join(format!("{}.png", f.file));
        // (The encoder takes the format from the extension: keep `.png` last.)
        let temp = dir.join(format!(".{}.{}.tmp.png", f.file, std::process::id()));
        let result = draw(BitMapBackend::new(&temp, (WIDTH, HEIGHT)).into_drawing_area(), f)
            .and_then(|()| std::fs::rename(&temp, &png).map_err(|e| e.to_string()));
        if let Err(e) = result {
            let _ = std::fs::remove_file(&temp);
            return Err(drawing(e));
        }
        written.push(png);
        // SVG: drawn to memory, written atomically.
        let mut svg = String::new();
        draw(SVGBackend::with_string(&mut svg, (WIDTH, HEIGHT)).into_drawing_area(), f)
            .map_err(drawing)?;
        let path = dir.join(format!("{}.svg", f.file));
        write_file_atomically(&path, |w| w.write_all(svg.as_bytes()))?;
        written.push(path);
    }
    Ok(written)
}
