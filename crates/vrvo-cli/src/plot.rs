//! The SVG plot of a run's trajectories.

use std::collections::HashMap;
use std::io::Write;
use std::path::Path;

use glam::DVec2;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::atomic::write_atomically;
use crate::error::{Failure, OutputError};
use crate::palette::{agent_colour, heading_colour, COLLISION_COLOUR, OBSTACLE_COLOUR};
use crate::recording::{agent_note, thinning_note, Recording};

/// The default size cap (bytes) of a plot: up to it the plot is drawn from every frame, beyond it
/// from evenly thinned frames (see [`write_svg_plot_within`]). 5 MiB (5,242,880 bytes).
pub const PLOT_MAX_BYTES: usize = 5 * 1024 * 1024;

/// The length (px) of the longer side of the plotting area.
const PLOT_LONG_PX: f64 = 720.0;
/// The smallest length (px) of the shorter side of the plotting area: a long thin scene gets room
/// around it rather than a sliver of a plot.
const PLOT_SHORT_MIN_PX: f64 = 240.0;
/// The height (px) of the title strip.
const TITLE_PX: u32 = 36;
/// The margin (px) around the chart.
const MARGIN_PX: u32 = 16;
/// The height (px) of the x-axis labels.
const X_LABEL_PX: u32 = 48;
/// The width (px) of the y-axis labels.
const Y_LABEL_PX: u32 = 64;
/// The blank border (fraction of the longer side of [`Recording::extent`]) around the scene.
const PADDING: f64 = 0.05;
/// The radius (px) of a collision marker.
const COLLISION_MARK_PX: u32 = 5;
/// The half-size (px) of a goal cross.
const GOAL_CROSS_PX: i32 = 6;

/// Where the chart's pieces go, chosen so that a metre is as long on both axes.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Layout {
    /// The image size (px).
    size: (u32, u32),
    /// The plotted range of x (m).
    x: (f64, f64),
    /// The plotted range of y (m).
    y: (f64, f64),
    /// Pixels per metre on both axes.
    scale: f64,
}

impl Layout {
    /// The layout for a scene spanning `min`–`max` (m), as [`Recording::extent`] gives it.
    fn new(min: DVec2, max: DVec2) -> Self {
        let pad = PADDING * (max - min).max_element();
        let (min, max) = (min - pad, max + pad);
        let span = max - min;
        let (w, h) = if span.x >= span.y {
            (
                PLOT_LONG_PX,
                (PLOT_LONG_PX * span.y / span.x).max(PLOT_SHORT_MIN_PX),
            )
        } else {
            (
                (PLOT_LONG_PX * span.x / span.y).max(PLOT_SHORT_MIN_PX),
                PLOT_LONG_PX,
            )
        };
        let (w, h) = (w.round(), h.round());
        let scale = (w / span.x).min(h / span.y);
        let centre = (min + max) / 2.0;
        let half = DVec2::new(w, h) / scale / 2.0;
        // The casts are exact: w and h are whole numbers between 240 and 720.
        Layout {
            size: (
                w as u32 + Y_LABEL_PX + 2 * MARGIN_PX,
                h as u32 + X_LABEL_PX + 2 * MARGIN_PX + TITLE_PX,
            ),
            x: (centre.x - half.x, centre.x + half.x),
            y: (centre.y - half.y, centre.y + half.y),
            scale,
        }
    }

    /// A length (m) in whole pixels, at least one.
    fn pixels(&self, metres: f64) -> u32 {
        let px = (metres * self.scale).round();
        if px.is_finite() && px >= 1.0 {
            px as u32
        } else {
            1
        }
    }
}

/// Draws a recording's trajectories as an SVG image, written atomically (see
/// [`crate::write_json`]).
///
/// The plot shows, in metres on both axes at the same scale: the static obstacles filled grey,
/// each agent's path as a line in its colour ([`crate::agent_colour`]; one line per stretch of
/// frames in which the agent is present), its start as a circle outline of its radius, its goal
/// as a cross, its last recorded position as a disc of its radius with its heading there as a line
/// from the centre to the disc's edge ([`crate::heading_colour`]), the moving obstacles' paths in
/// light grey, and each collision as a red dot ([`crate::COLLISION_COLOUR`]). The title names the
/// scenario, the planner and the dynamics. Non-finite positions are left out.
///
/// The image is at most [`PLOT_MAX_BYTES`] long; see [`write_svg_plot_within`].
///
/// # Errors
/// [`OutputError::InvalidRecording`] if [`Recording::validate`] fails, [`OutputError::Plot`] if
/// plotting fails, otherwise an I/O error.
pub fn write_svg_plot(path: impl AsRef<Path>, recording: &Recording) -> Result<(), OutputError> {
    write_svg_plot_within(path, recording, PLOT_MAX_BYTES)
}

/// Draws the plot of [`write_svg_plot`] in at most `max_bytes` bytes: from every frame when the
/// image fits, otherwise from every k-th frame and the last (the smallest k found that fits, see
/// [`Recording::thinned`]). When even the first and last frames do not fit (each agent's start,
/// goal and path cost a few hundred bytes, so this happens with many thousand agents), the plot
/// shows every j-th agent and every agent in a collision ([`Recording::with_every_nth_agent`]).
/// The title says what was left out: "(every 12th step shown)", "(every 12th step shown; every
/// 4th agent shown)", the step from [`Recording::step_spacing`] × k. A plot of one agent can still
/// be longer than `max_bytes`: it is written as it is.
///
/// # Errors
/// As [`write_svg_plot`].
pub fn write_svg_plot_within(
    path: impl AsRef<Path>,
    recording: &Recording,
    max_bytes: usize,
) -> Result<(), OutputError> {
    let path = path.as_ref();
    recording
        .validate()
        .map_err(|source| OutputError::InvalidRecording {
            path: path.to_owned(),
            source,
        })?;
    let plot_error = |e: String| Failure::Plot(e).at(path.to_owned());
    let svg = capped_svg(recording, max_bytes).map_err(plot_error)?;
    write_atomically(path, |out| Ok(out.write_all(svg.as_bytes())?))
}

/// The plot within `max_bytes`, leaving out as little as that allows.
fn capped_svg(recording: &Recording, max_bytes: usize) -> Result<String, String> {
    let mut svg = svg_text(recording, 1)?;
    if svg.len() <= max_bytes {
        return Ok(svg);
    }
    let frames = recording.frames.len();
    let agents = recording.agents.len();
    // Agents first: as few left out as lets the first and last frames fit.
    let mut agents_every = 1;
    let mut ends = svg_text(&recording.thinned(frames), 1)?;
    while ends.len() > max_bytes && agents_every < agents {
        let estimate = agents_every.saturating_mul(ends.len().div_ceil(max_bytes.max(1)));
        agents_every = estimate.max(agents_every + 1).min(agents);
        let shown = recording.with_every_nth_agent(agents_every);
        ends = svg_text(&shown.thinned(frames), agents_every)?;
    }
    // Then frames: as few left out as fit. The paths are nearly all of a long plot and shrink in
    // proportion to the frames.
    let subset;
    let shown = if agents_every > 1 {
        subset = recording.with_every_nth_agent(agents_every);
        svg = svg_text(&subset, agents_every)?;
        &subset
    } else {
        recording
    };
    let mut every = 1;
    while svg.len() > max_bytes && every < frames {
        let estimate = every.saturating_mul(svg.len().div_ceil(max_bytes.max(1)));
        every = estimate.max(every + 1).min(frames);
        svg = svg_text(&shown.thinned(every), agents_every)?;
    }
    Ok(svg)
}

/// The SVG text of a recording's plot, noting in the title that it shows every `agents_every`-th
/// agent.
fn svg_text(recording: &Recording, agents_every: usize) -> Result<String, String> {
    let (min, max) = recording.extent();
    let layout = Layout::new(min, max);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, layout.size).into_drawing_area();
        draw(&root, recording, &layout, agents_every).map_err(|e| e.to_string())?;
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(svg)
}

type DrawResult<E> = Result<(), DrawingAreaErrorKind<E>>;

/// The chart the trajectories are drawn on: metres on both axes.
type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The whole plot on `root`: the title, the axes, the obstacles, the agents and the collisions,
/// in that order (each drawn over the ones before).
fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    recording: &Recording,
    layout: &Layout,
    agents_every: usize,
) -> DrawResult<DB::ErrorType> {
    root.fill(&WHITE)?;
    let (title_area, chart_area) = root.split_vertically(TITLE_PX);
    draw_title(&title_area, recording, agents_every)?;

    let mut chart = ChartBuilder::on(&chart_area)
        .margin(MARGIN_PX)
        .x_label_area_size(X_LABEL_PX)
        .y_label_area_size(Y_LABEL_PX)
        .build_cartesian_2d(layout.x.0..layout.x.1, layout.y.0..layout.y.1)?;
    chart
        .configure_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(215, 215, 215))
        .draw()?;

    draw_obstacles(&mut chart, recording)?;
    draw_agents(&mut chart, recording, layout)?;
    let [r, g, b] = COLLISION_COLOUR;
    let red = RGBColor(r, g, b);
    chart.draw_series(
        recording
            .collisions
            .iter()
            .filter_map(|c| point(c.position))
            .map(|p| Circle::new(p, COLLISION_MARK_PX, red.filled())),
    )?;
    Ok(())
}

/// A position as a chart point, or none when it is not finite.
fn point(p: DVec2) -> Option<(f64, f64)> {
    p.is_finite().then_some((p.x, p.y))
}

/// The title, centred in `title_area`: scenario, planner and dynamics, with the notes on thinned
/// frames and on showing every `agents_every`-th agent.
fn draw_title<DB: DrawingBackend>(
    title_area: &DrawingArea<DB, Shift>,
    recording: &Recording,
    agents_every: usize,
) -> DrawResult<DB::ErrorType> {
    let mut title = format!(
        "{} \u{2014} planner {}, dynamics {}",
        recording.scenario, recording.planner, recording.dynamics
    );
    let notes: Vec<String> = [
        thinning_note(recording.step_spacing()),
        agent_note(agents_every),
    ]
    .into_iter()
    .flatten()
    .collect();
    if !notes.is_empty() {
        title.push_str(&format!(" ({})", notes.join("; ")));
    }
    let (width, _) = title_area.dim_in_pixel();
    title_area.draw(&Text::new(
        title,
        (width as i32 / 2, 10),
        ("sans-serif", 20)
            .into_font()
            .color(&BLACK)
            .pos(Pos::new(HPos::Center, VPos::Top)),
    ))?;
    Ok(())
}

/// The static obstacles, filled, and the moving obstacles' tracks: one per index in the frames'
/// lists.
fn draw_obstacles<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    recording: &Recording,
) -> DrawResult<DB::ErrorType> {
    let [r, g, b] = OBSTACLE_COLOUR;
    let obstacle_fill = RGBColor(r, g, b);
    for polygon in &recording.obstacles {
        let vertices: Vec<(f64, f64)> = polygon.iter().filter_map(|&p| point(p)).collect();
        if vertices.is_empty() {
            continue;
        }
        chart.draw_series(std::iter::once(Polygon::new(
            vertices,
            obstacle_fill.filled(),
        )))?;
    }

    // Moving obstacles: a track per index in the frames' lists.
    let mut tracks: Vec<Vec<(f64, f64)>> = Vec::new();
    for frame in &recording.frames {
        for (index, obstacle) in frame.moving_obstacles.iter().enumerate() {
            if index >= tracks.len() {
                tracks.resize_with(index + 1, Vec::new);
            }
            tracks[index].extend(point(obstacle.position));
        }
    }
    for track in tracks {
        chart.draw_series(LineSeries::new(track, RGBColor(190, 190, 190)))?;
    }
    Ok(())
}

/// Each agent's path, start circle and goal cross in its colour, then every agent's disc where it
/// was last seen (last, so that no line hides where an agent ended up); radii to `layout`'s scale.
fn draw_agents<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    recording: &Recording,
    layout: &Layout,
) -> DrawResult<DB::ErrorType> {
    let infos = recording.agents_by_id();
    let paths = agent_paths(recording);
    for agent in &recording.agents {
        let [r, g, b] = agent_colour(agent.colour);
        let colour = RGBColor(r, g, b);
        for segment in paths.get(&agent.id).into_iter().flatten() {
            chart.draw_series(LineSeries::new(
                segment.iter().copied(),
                colour.stroke_width(2),
            ))?;
        }
        if let Some(start) = point(agent.start) {
            chart.draw_series(std::iter::once(Circle::new(
                start,
                layout.pixels(agent.radius),
                colour.stroke_width(1),
            )))?;
        }
        if let Some(goal) = point(agent.goal) {
            chart.draw_series(std::iter::once(Cross::new(
                goal,
                GOAL_CROSS_PX,
                colour.stroke_width(2),
            )))?;
        }
    }
    // The discs last, so that no line hides where an agent ended up, each with its heading.
    for (id, position, heading) in last_positions(recording) {
        let Some(agent) = infos.get(&id) else {
            continue;
        };
        let [r, g, b] = agent_colour(agent.colour);
        chart.draw_series(std::iter::once(Circle::new(
            position,
            layout.pixels(agent.radius),
            RGBColor(r, g, b).filled(),
        )))?;
        let edge = DVec2::from(position) + agent.radius * DVec2::from_angle(heading);
        if let Some(edge) = point(edge) {
            let [r, g, b] = heading_colour(agent.colour);
            chart.draw_series(std::iter::once(PathElement::new(
                vec![position, edge],
                RGBColor(r, g, b).stroke_width(2),
            )))?;
        }
    }
    Ok(())
}

/// Each agent's finite positions (m), split into one list per stretch of consecutive frames in
/// which it is present.
fn agent_paths(recording: &Recording) -> HashMap<usize, Vec<Vec<(f64, f64)>>> {
    let mut paths: HashMap<usize, Vec<Vec<(f64, f64)>>> = HashMap::new();
    // The index of the frame in which each agent was last seen with a finite position.
    let mut last_seen: HashMap<usize, usize> = HashMap::new();
    for (k, frame) in recording.frames.iter().enumerate() {
        for state in &frame.agents {
            if !state.position.is_finite() {
                continue;
            }
            let segments = paths.entry(state.id).or_default();
            let continues = k > 0 && last_seen.get(&state.id) == Some(&(k - 1));
            match segments.last_mut() {
                Some(segment) if continues => segment.push((state.position.x, state.position.y)),
                _ => segments.push(vec![(state.position.x, state.position.y)]),
            }
            last_seen.insert(state.id, k);
        }
    }
    paths
}

/// Each agent's last finite recorded position (m) and its heading there (rad), in the order of
/// [`Recording::agents`].
fn last_positions(recording: &Recording) -> Vec<(usize, (f64, f64), f64)> {
    let mut last: HashMap<usize, ((f64, f64), f64)> = HashMap::new();
    for state in recording.frames.iter().flat_map(|f| &f.agents) {
        if state.position.is_finite() {
            last.insert(
                state.id,
                ((state.position.x, state.position.y), state.heading),
            );
        }
    }
    recording
        .agents
        .iter()
        .filter_map(|a| last.get(&a.id).map(|&(p, h)| (a.id, p, h)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_gives_both_axes_the_same_scale() {
        for (min, max) in [
            (DVec2::new(-3.0, -1.0), DVec2::new(5.0, 2.0)),
            (DVec2::new(0.0, 0.0), DVec2::new(1.0, 30.0)),
            (DVec2::new(-100.0, -0.5), DVec2::new(100.0, 0.5)),
        ] {
            let layout = Layout::new(min, max);
            let plot_w = f64::from(layout.size.0 - Y_LABEL_PX - 2 * MARGIN_PX);
            let plot_h = f64::from(layout.size.1 - X_LABEL_PX - 2 * MARGIN_PX - TITLE_PX);
            let x_scale = plot_w / (layout.x.1 - layout.x.0);
            let y_scale = plot_h / (layout.y.1 - layout.y.0);
            assert!((x_scale - y_scale).abs() < 1e-9 * x_scale, "{layout:?}");
            assert!(
                (x_scale - layout.scale).abs() < 1e-9 * x_scale,
                "{layout:?}"
            );
            assert!(layout.x.0 < min.x && layout.x.1 > max.x, "{layout:?}");
            assert!(layout.y.0 < min.y && layout.y.1 > max.y, "{layout:?}");
        }
    }

    #[test]
    fn chart_area_matches_the_layout() {
        let layout = Layout::new(DVec2::new(-3.0, -1.0), DVec2::new(5.0, 2.0));
        let mut svg = String::new();
        let root = SVGBackend::with_string(&mut svg, layout.size).into_drawing_area();
        let (_, chart_area) = root.split_vertically(TITLE_PX);
        let chart = ChartBuilder::on(&chart_area)
            .margin(MARGIN_PX)
            .x_label_area_size(X_LABEL_PX)
            .y_label_area_size(Y_LABEL_PX)
            .build_cartesian_2d(layout.x.0..layout.x.1, layout.y.0..layout.y.1)
            .unwrap();
        let area = chart.plotting_area();
        let (x0, y0) = area.map_coordinate(&(0.0, 0.0));
        let (x1, y1) = area.map_coordinate(&(2.0, 2.0));
        let dx = f64::from(x1 - x0);
        let dy = f64::from(y0 - y1);
        assert!(
            (dx - 2.0 * layout.scale).abs() <= 1.0,
            "{dx} vs {}",
            layout.scale
        );
        assert!(
            (dy - 2.0 * layout.scale).abs() <= 1.0,
            "{dy} vs {}",
            layout.scale
        );
    }
}
