//! The self-contained HTML replay of a run.

use std::io::Write;
use std::path::Path;

use glam::DVec2;
use serde::Serialize;

use crate::atomic::write_atomically;
use crate::error::{Failure, OutputError};
use crate::palette::{heading_colour, hex, COLLISION_COLOUR, OBSTACLE_COLOUR, PALETTE};
use crate::recording::{
    agent_note, json_len, thinning_note, AgentInfo, Collision, Frame, Recording,
};

/// The height (CSS px) of the replay's control bar, above the canvas.
pub const REPLAY_TOOLBAR_PX: f64 = 40.0;
/// The smallest blank border (CSS px) between the replay's canvas edge and the scene.
pub const REPLAY_MARGIN_PX: f64 = 20.0;
/// How many past frames an agent's trail in the replay spans.
pub const REPLAY_TRAIL_FRAMES: usize = 40;
/// How long (s of simulation time) a collision flashes in the replay.
pub const REPLAY_FLASH_SECONDS: f64 = 0.5;

/// The page, with the placeholders [`TITLE_SLOT`], [`NOTE_SLOT`] and [`DATA_SLOT`], each once.
const TEMPLATE: &str = include_str!("replay.html");
const TITLE_SLOT: &str = "__VRVO_TITLE__";
const DATA_SLOT: &str = "__VRVO_DATA__";
/// Replaced by nothing, or by the thinning note when frames were left out.
const NOTE_SLOT: &str = "__VRVO_NOTE__";

/// The default size cap (bytes) of a replay page: up to it every frame is kept, beyond it the
/// frames are thinned evenly (see [`write_replay_html_within`]).
///
/// 20 MiB (20,971,520 bytes): the largest replay of a shipped scenario
/// (`scenarios/crowd/random-swap-200.toml`, 200 agents for 1,200 steps, 20,706,167 bytes) kept
/// every frame when this was chosen; with the headings in the frames (issue 30) and today's
/// planner, it runs 250 steps into 7,082,130 bytes, about 140 bytes per agent per frame.
pub const REPLAY_MAX_BYTES: usize = 20 * 1024 * 1024;

/// What the page's script reads.
#[derive(Serialize)]
struct ReplayData<'a> {
    recording: RecordingView<'a>,
    view: View,
    palette: Vec<String>,
    heading_palette: Vec<String>,
    collision_colour: String,
    obstacle_colour: String,
    constants: Constants,
}

#[derive(Serialize)]
struct View {
    min: DVec2,
    max: DVec2,
}

#[derive(Serialize)]
struct Constants {
    toolbar_px: f64,
    margin_px: f64,
    trail_frames: usize,
    flash_seconds: f64,
    flash_dot_px: f64,
    flash_ring_px: f64,
    goal_cross_px: f64,
    tick_ms: f64,
}

/// Writes a replay of a recording: one self-contained HTML file (no network access, no external
/// script, style or font) with the recording embedded as JSON and a small player, written
/// atomically (see [`crate::write_json`]).
///
/// The page has a control bar [`REPLAY_TOOLBAR_PX`] high with a play/pause button (`#play`), a
/// frame slider (`#slider`), a speed selector (`#speed`, 0.25× to 4× real time), a checkbox to show
/// the agents' cells when the recording has them (`#cells`) and the current time; below it a canvas
/// (`#canvas`) filling the rest of the window. The canvas shows the static obstacles, the goals as
/// crosses, the moving obstacles, the agents as discs of their radius in their colours with their
/// last [`REPLAY_TRAIL_FRAMES`] positions as a trail, each agent's heading
/// ([`AgentFrame::heading`](crate::AgentFrame::heading)) as a 2 px line from its centre to its
/// disc's edge ([`crate::heading_colour`]), an outline for the `hold` (dashed) and `deadlock`
/// modes, and a red flash for [`REPLAY_FLASH_SECONDS`] after each collision. It plays
/// when opened; the space bar toggles playing.
///
/// World to screen: with the canvas `W` × `H` CSS px (the window's inner width, and its inner
/// height less [`REPLAY_TOOLBAR_PX`]), `(min, max)` = [`Recording::extent`] and `c` its centre, the
/// scale is `s = min((W − 2m) / (max.x − min.x), (H − 2m) / (max.y − min.y))` px/m with
/// `m` = [`REPLAY_MARGIN_PX`], and the point `(x, y)` (m) is drawn at
/// `(W/2 + (x − c.x)·s, REPLAY_TOOLBAR_PX + H/2 − (y − c.y)·s)` px from the window's top left
/// corner, y up.
///
/// The page's address can carry `?frame=K` (show frame K, paused), `cells=1` (cells shown),
/// `speed=S` (one of the selector's values) and `canvas=WxH` (a canvas of `W` × `H` CSS px whatever
/// the window's size, for screenshots), and the hash `#test`, with which the page writes its
/// state as JSON into the hidden `<pre id="status">`: `frame`, `frames`, `playing`, `cells`,
/// `speed`, `canvas` (`[left, top, W, H]`), `dpr`, `scale`, `centre`, `heading_marks` (how many
/// heading lines the shown frame has) and `errors`. Script errors are
/// recorded in `errors` (and the status written) with or without `#test`.
///
/// The page is at most [`REPLAY_MAX_BYTES`] long; see [`write_replay_html_within`].
///
/// # Errors
/// [`OutputError::InvalidRecording`] if [`Recording::validate`] fails, otherwise an I/O error.
pub fn write_replay_html(path: impl AsRef<Path>, recording: &Recording) -> Result<(), OutputError> {
    write_replay_html_within(path, recording, REPLAY_MAX_BYTES)
}

/// Writes the replay of [`write_replay_html`] in at most `max_bytes` bytes: with every frame when
/// they fit, otherwise with every k-th frame and the last (the smallest k that fits, see
/// [`Recording::thinned`]). A page whose frames are [`Recording::step_spacing`] × k > 1 steps apart
/// says so in its control bar (`<span id="thinned">every 12th step shown</span>`). When even the
/// first and last frames do not fit (about 140 bytes per agent per frame, so with some hundred
/// thousand agents), the page shows every j-th agent and every agent in a collision
/// ([`Recording::with_every_nth_agent`]) and says that too ("every 12th step shown; every 2nd
/// agent shown"). A page of one agent can still be longer than `max_bytes`: it is written as it is.
///
/// # Errors
/// [`OutputError::InvalidRecording`] if [`Recording::validate`] fails, otherwise an I/O error.
pub fn write_replay_html_within(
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
    write_atomically(path, |out| write_capped_page(out, recording, max_bytes))
}

/// The page within `max_bytes`, thinned as little as that allows, written into `out`. Nothing of
/// the page is built in memory: its length is counted by writing it into a counter.
fn write_capped_page(
    out: &mut impl Write,
    recording: &Recording,
    max_bytes: usize,
) -> Result<(), Failure> {
    let all = recording.frames.len();
    // The first and the last frame, which every page keeps.
    let ends: Vec<usize> = thinned_indices(all, all).collect();
    // Agents first: with very many agents even the first and last frames do not fit.
    let mut agents_every = 1;
    let mut subset = None;
    if all > 0 {
        let mut length = page_len(recording, &ends, 1)?;
        while length > max_bytes && agents_every < recording.agents.len() {
            let estimate = agents_every.saturating_mul(length.div_ceil(max_bytes.max(1)));
            agents_every = estimate.max(agents_every + 1).min(recording.agents.len());
            let fewer = recording.with_every_nth_agent(agents_every);
            length = page_len(&fewer, &ends, agents_every)?;
            subset = Some(fewer);
        }
    }
    let recording = subset.as_ref().unwrap_or(recording);
    let every_frame: Vec<usize> = (0..all).collect();
    // The frames' JSON is nearly all of a long page: start from the smallest k for which the
    // thinned frames fit with the rest of the page, then check the real page's length.
    let mut every = 1;
    if all > 2 {
        let sizes: Vec<usize> = recording.frames.iter().map(json_len).collect();
        let frames_bytes: usize = sizes.iter().map(|s| s + 1).sum();
        let room = max_bytes.saturating_sub(page_len(recording, &[], agents_every)?);
        let thinned_bytes = |k: usize| thinned_indices(all, k).map(|i| sizes[i] + 1).sum::<usize>();
        if frames_bytes > room {
            every = (frames_bytes / room.max(1)).max(2);
            while every < all && thinned_bytes(every) > room {
                every += 1;
            }
        }
    }
    loop {
        let shown: Vec<usize> = if every == 1 {
            every_frame.clone()
        } else {
            thinned_indices(all, every).collect()
        };
        if every >= all || page_len(recording, &shown, agents_every)? <= max_bytes {
            return write_page(out, recording, &shown, agents_every);
        }
        every += 1;
    }
}

/// The places of every `every`-th frame of `all` and of the last, as [`Recording::thinned`]
/// keeps them.
fn thinned_indices(all: usize, every: usize) -> impl Iterator<Item = usize> {
    let every = every.max(1);
    (0..all).filter(move |i| i % every == 0 || *i + 1 == all)
}

/// The length (bytes) of the page [`write_page`] writes.
fn page_len(
    recording: &Recording,
    frames: &[usize],
    agents_every: usize,
) -> Result<usize, Failure> {
    let mut count = Count(0);
    write_page(&mut count, recording, frames, agents_every)?;
    Ok(count.0)
}

/// Counts the bytes written into it.
struct Count(usize);

impl Write for Count {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.0 += buf.len();
        Ok(buf.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// Writes what it is given with every `<` as `\u003c`: inside `<script>`, `</script>` or `<!--` in
/// a string would end or confuse the element; JSON never has `<` outside strings, and `\u003c`
/// reads back as `<`.
struct EscapeLt<'a, W: Write>(&'a mut W);

impl<W: Write> Write for EscapeLt<'_, W> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        for (k, part) in buf.split(|&b| b == b'<').enumerate() {
            if k > 0 {
                self.0.write_all(b"\\u003c")?;
            }
            self.0.write_all(part)?;
        }
        Ok(buf.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.0.flush()
    }
}

/// The recording as the page embeds it, with the frames at `frames` only: the same JSON as
/// [`Recording`]'s, field for field.
#[derive(Serialize)]
struct RecordingView<'a> {
    scenario: &'a str,
    planner: &'a str,
    dynamics: &'a str,
    dt: f64,
    obstacles: &'a [Vec<DVec2>],
    agents: &'a [AgentInfo],
    frames: Vec<&'a Frame>,
    collisions: &'a [Collision],
}

/// Writes the page of the frames of `recording` at the places `frames`, with the thinning note
/// when those are more than a step apart or only every `agents_every`-th agent is shown.
fn write_page(
    out: &mut impl Write,
    recording: &Recording,
    frames: &[usize],
    agents_every: usize,
) -> Result<(), Failure> {
    let Recording {
        scenario,
        planner,
        dynamics,
        dt,
        obstacles,
        agents,
        frames: all_frames,
        collisions,
    } = recording;
    let view = RecordingView {
        scenario,
        planner,
        dynamics,
        dt: *dt,
        obstacles,
        agents,
        frames: frames.iter().filter_map(|&i| all_frames.get(i)).collect(),
        collisions,
    };
    // The page shows the extent of the frames it has.
    let (min, max) = recording.extent_of(&view.frames);
    let spacing = match view.frames.as_slice() {
        [first, second, ..] => second.step.saturating_sub(first.step).max(1),
        _ => 1,
    };
    let data = ReplayData {
        recording: view,
        view: View { min, max },
        palette: PALETTE.iter().map(|&c| hex(c)).collect(),
        heading_palette: (0..PALETTE.len()).map(|c| hex(heading_colour(c))).collect(),
        collision_colour: hex(COLLISION_COLOUR),
        obstacle_colour: hex(OBSTACLE_COLOUR),
        constants: Constants {
            toolbar_px: REPLAY_TOOLBAR_PX,
            margin_px: REPLAY_MARGIN_PX,
            trail_frames: REPLAY_TRAIL_FRAMES,
            flash_seconds: REPLAY_FLASH_SECONDS,
            flash_dot_px: 6.0,
            flash_ring_px: 14.0,
            goal_cross_px: 6.0,
            tick_ms: 1000.0 / 60.0,
        },
    };
    let (head, rest) = TEMPLATE
        .split_once(TITLE_SLOT)
        .ok_or_else(|| std::io::Error::other("the replay template has no title slot"))?;
    let (middle, rest) = rest
        .split_once(NOTE_SLOT)
        .ok_or_else(|| std::io::Error::other("the replay template has no note slot"))?;
    let (bar_end, tail) = rest
        .split_once(DATA_SLOT)
        .ok_or_else(|| std::io::Error::other("the replay template has no data slot"))?;
    let title = escape_html(&format!("{scenario} ({planner}, {dynamics})"));
    let notes: Vec<String> = [thinning_note(spacing), agent_note(agents_every)]
        .into_iter()
        .flatten()
        .collect();
    out.write_all(head.as_bytes())?;
    out.write_all(title.as_bytes())?;
    out.write_all(middle.as_bytes())?;
    if !notes.is_empty() {
        let notes = escape_html(&notes.join("; "));
        write!(out, " <span id=\"thinned\">{notes}</span>")?;
    }
    out.write_all(bar_end.as_bytes())?;
    serde_json::to_writer(&mut EscapeLt(out), &data)?;
    out.write_all(tail.as_bytes())?;
    Ok(())
}

/// The page's text with every frame, for the tests.
#[cfg(test)]
fn replay_page(recording: &Recording, agents_every: usize) -> Result<String, Failure> {
    let mut page = Vec::new();
    let frames: Vec<usize> = (0..recording.frames.len()).collect();
    write_page(&mut page, recording, &frames, agents_every)?;
    Ok(String::from_utf8_lossy(&page).into_owned())
}

/// Text made safe for HTML element content.
fn escape_html(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn empty(name: &str) -> Recording {
        Recording {
            scenario: name.into(),
            planner: "vrvo".into(),
            dynamics: "single_integrator".into(),
            dt: 0.1,
            obstacles: vec![],
            agents: vec![],
            frames: vec![],
            collisions: vec![],
        }
    }

    #[test]
    fn template_has_each_slot_once() {
        assert_eq!(TEMPLATE.matches(TITLE_SLOT).count(), 1);
        assert_eq!(TEMPLATE.matches(DATA_SLOT).count(), 1);
        assert_eq!(TEMPLATE.matches(NOTE_SLOT).count(), 1);
    }

    #[test]
    fn script_closing_tag_in_a_name_cannot_end_the_data_script() {
        let page = replay_page(&empty("evil</script><script>alert(1)</script><!--"), 1).unwrap();
        // The template's own scripts: the error hook, the data and the player.
        assert_eq!(page.matches("</script>").count(), 3);
        assert!(!page.contains("<!--"));
        assert!(page.contains("evil\\u003c/script>"));
        assert!(page.contains("<title>vrvo replay: evil&lt;/script&gt;"));
    }

    #[test]
    fn embedded_data_reads_back_as_the_recording() {
        let recording = empty("a <b> & \"c\"");
        let page = replay_page(&recording, 1).unwrap();
        let start = page.find(r#"id="recording">"#).unwrap() + r#"id="recording">"#.len();
        let end = start + page[start..].find("</script>").unwrap();
        let data: serde_json::Value = serde_json::from_str(&page[start..end]).unwrap();
        let back: Recording = serde_json::from_value(data["recording"].clone()).unwrap();
        assert_eq!(back, recording);
        assert_eq!(data["view"]["min"], serde_json::json!([-1.0, -1.0]));
        assert_eq!(data["palette"][0], "#0072B2");
    }

    #[test]
    fn page_loads_nothing_from_outside() {
        let page = replay_page(&empty("x"), 1).unwrap();
        for needle in ["http:", "https:", "//", "src=", "<link", "@import", "url("] {
            let found = page
                .lines()
                .filter(|l| !l.trim_start().starts_with("//"))
                .any(|l| l.contains(needle));
            assert!(!found, "the page contains {needle:?}");
        }
    }
}
