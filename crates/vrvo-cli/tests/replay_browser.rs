#![allow(clippy::unwrap_used, clippy::expect_used)]
//! The HTML replay in a real browser: headless Chromium loads the page, the test reads back the
//! DOM (the page's status line) and the screenshot's pixels.
//!
//! The tests need headless Chromium and never skip. They look for `chromium` or
//! `chromium-browser` on `PATH` (`CHROMIUM=/path/to/binary` overrides the search). When there is
//! none and the tests run as root on a machine with `apt-get`, the first test that needs the browser
//! installs it (`apt-get update`, then `DEBIAN_FRONTEND=noninteractive apt-get install -y chromium`),
//! once per test process and under a lock file in the system's temporary directory, so parallel
//! tests and test processes wait for one installation. Otherwise every browser test fails with a
//! message that names the package to install (`chromium`).

mod common;

use std::fs::{self, File};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::{Mutex, OnceLock};
use std::time::{Duration, Instant};

use common::*;
use vrvo_cli::*;

/// The browser window (px) for every run.
const WINDOW: (u32, u32) = (800, 600);
/// The fixed canvas (CSS px) asked for with `?canvas=WxH`; it fits below the toolbar in the window.
const CANVAS: (f64, f64) = (760.0, 480.0);
/// How long one browser run may take before the test gives up: the watchdog of a hung browser
/// (a run takes seconds; the page's clock is Chromium's virtual time, so what the page shows does
/// not depend on how long the run takes).
const BROWSER_TIMEOUT: Duration = common::WATCHDOG;

/// One browser at a time: the machine has two cores.
static BROWSER: Mutex<()> = Mutex::new(());

/// The browser, found or installed once per test process (see the module's docs); the error says
/// what to install.
static CHROMIUM: OnceLock<Result<PathBuf, String>> = OnceLock::new();

/// The Debian package that provides the browser.
const PACKAGE: &str = "chromium";

fn chromium() -> PathBuf {
    match CHROMIUM.get_or_init(find_or_install) {
        Ok(path) => path.clone(),
        Err(message) => panic!("{message}"),
    }
}

/// The first of `names` that is a file in a directory of `PATH`.
fn on_path(names: &[&str]) -> Option<PathBuf> {
    let paths = std::env::var_os("PATH")?;
    std::env::split_paths(&paths)
        .flat_map(|dir| names.iter().map(move |n| dir.join(n)))
        .find(|p| p.is_file())
}

fn find_browser() -> Option<PathBuf> {
    on_path(&["chromium", "chromium-browser"])
}

fn find_or_install() -> Result<PathBuf, String> {
    if let Some(path) = std::env::var_os("CHROMIUM") {
        return Ok(PathBuf::from(path));
    }
    if let Some(path) = find_browser() {
        return Ok(path);
    }
    let install = format!(
        "install the `{PACKAGE}` package (`apt-get install -y {PACKAGE}`), or set CHROMIUM to a \
         Chromium binary"
    );
    let is_root = Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| o.status.success() && o.stdout.trim_ascii() == b"0");
    let Some(apt_get) = on_path(&["apt-get"]).filter(|_| is_root) else {
        return Err(format!(
            "headless Chromium is needed for the replay tests but no `chromium` is on PATH, and \
             the tests install it themselves only as root with apt-get: {install}"
        ));
    };
    // Test processes of other `cargo test` runs may try at the same time: one installs, the
    // others wait and then find the browser.
    let lock_path = std::env::temp_dir().join("vrvo-chromium-install.lock");
    let lock = File::create(&lock_path)
        .map_err(|e| format!("cannot create {}: {e}; {install}", lock_path.display()))?;
    lock.lock()
        .map_err(|e| format!("cannot lock {}: {e}; {install}", lock_path.display()))?;
    if let Some(path) = find_browser() {
        return Ok(path);
    }
    eprintln!("no chromium on PATH: installing the `{PACKAGE}` package with apt-get");
    for args in [&["update"][..], &["install", "-y", PACKAGE][..]] {
        let out = Command::new(&apt_get)
            .args(args)
            .env("DEBIAN_FRONTEND", "noninteractive")
            .stdin(Stdio::null())
            .output()
            .map_err(|e| format!("cannot run apt-get: {e}; {install}"))?;
        if !out.status.success() {
            return Err(format!(
                "`apt-get {}` failed ({}): {}; {install}",
                args.join(" "),
                out.status,
                String::from_utf8_lossy(&out.stderr).trim()
            ));
        }
    }
    find_browser().ok_or_else(|| {
        format!("`apt-get install -y {PACKAGE}` succeeded but no `chromium` is on PATH; {install}")
    })
}

/// What one page load gave.
struct PageRun {
    /// The page's `<pre id="status">` JSON.
    status: serde_json::Value,
    /// The dumped DOM.
    dom: String,
    /// The screenshot, RGB, row-major.
    pixels: Vec<[u8; 3]>,
    width: u32,
    height: u32,
    elapsed: Duration,
}

impl PageRun {
    fn pixel(&self, x: f64, y: f64) -> [u8; 3] {
        let (x, y) = (x.round() as i64, y.round() as i64);
        assert!(
            (0..i64::from(self.width)).contains(&x) && (0..i64::from(self.height)).contains(&y),
            "pixel ({x}, {y}) is outside the {}x{} screenshot",
            self.width,
            self.height
        );
        self.pixels[(y as usize) * self.width as usize + x as usize]
    }

    fn errors(&self) -> &Vec<serde_json::Value> {
        self.status["errors"]
            .as_array()
            .expect("the status has an error list")
    }
}

/// Loads `page` with `query` (and `#test`) in headless Chromium, for 3 s of virtual time, and
/// returns the dumped status and the screenshot of the same load.
fn load(page: &Path, query: &str) -> PageRun {
    let _one_at_a_time = BROWSER.lock().unwrap_or_else(|e| e.into_inner());
    let work = page
        .parent()
        .unwrap()
        .join(format!("browser-{}", query.replace(['?', '&', '='], "_")));
    let _ = fs::remove_dir_all(&work);
    fs::create_dir_all(work.join("profile")).unwrap();
    let screenshot = work.join("screenshot.png");
    let dom = work.join("dom.html");
    let log = work.join("stderr.txt");
    let url = format!("file://{}{query}#test", page.display());

    let browser = chromium();
    let started = Instant::now();
    let mut child = Command::new(&browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--hide-scrollbars",
            "--force-device-scale-factor=1",
            "--virtual-time-budget=3000",
        ])
        .arg(format!(
            "--user-data-dir={}",
            work.join("profile").display()
        ))
        .arg(format!("--window-size={},{}", WINDOW.0, WINDOW.1))
        .arg(format!("--screenshot={}", screenshot.display()))
        .arg("--dump-dom")
        .arg(&url)
        .stdin(Stdio::null())
        .stdout(File::create(&dom).unwrap())
        .stderr(File::create(&log).unwrap())
        .spawn()
        .unwrap_or_else(|e| panic!("cannot start {}: {e}", browser.display()));
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if started.elapsed() > BROWSER_TIMEOUT {
            let _ = child.kill();
            let _ = child.wait();
            panic!(
                "chromium did not finish within {BROWSER_TIMEOUT:?}; see {}",
                log.display()
            );
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let elapsed = started.elapsed();
    assert!(
        status.success(),
        "chromium failed ({status}): {}",
        fs::read_to_string(&log).unwrap_or_default()
    );

    let dom = fs::read_to_string(&dom).unwrap();
    let open = "<pre id=\"status\" hidden=\"\">";
    let start = dom
        .find(open)
        .unwrap_or_else(|| panic!("no status element in the dumped DOM:\n{dom}"))
        + open.len();
    let end = start + dom[start..].find("</pre>").unwrap();
    let text = dom[start..end]
        .replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&amp;", "&");
    let status: serde_json::Value = serde_json::from_str(&text)
        .unwrap_or_else(|e| panic!("the status is not JSON ({e}): {text:?}"));

    let decoder = png::Decoder::new(std::io::BufReader::new(File::open(&screenshot).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buffer = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buffer).unwrap();
    let channels = match info.color_type {
        png::ColorType::Rgb => 3,
        png::ColorType::Rgba => 4,
        other => panic!("unexpected screenshot colour type {other:?}"),
    };
    assert_eq!(info.bit_depth, png::BitDepth::Eight);
    let pixels = buffer[..info.buffer_size()]
        .chunks_exact(channels)
        .map(|c| [c[0], c[1], c[2]])
        .collect();
    PageRun {
        status,
        dom,
        pixels,
        width: info.width,
        height: info.height,
        elapsed,
    }
}

/// The documented world-to-screen transform of the replay (see `write_replay_html`), for a canvas
/// of `CANVAS` CSS px: computed here from the recording without the crate's help.
struct Transform {
    centre: DVec2,
    scale: f64,
}

impl Transform {
    fn of(recording: &Recording) -> Self {
        let mut min = DVec2::splat(f64::INFINITY);
        let mut max = DVec2::splat(f64::NEG_INFINITY);
        let mut add = |p: DVec2, r: f64| {
            min = min.min(p - r);
            max = max.max(p + r);
        };
        for a in &recording.agents {
            add(a.start, a.radius);
            add(a.goal, a.radius);
        }
        for f in &recording.frames {
            for s in &f.agents {
                add(s.position, recording.agents[s.id].radius);
            }
        }
        for v in recording.obstacles.iter().flatten() {
            add(*v, 0.0);
        }
        let span = max - min;
        let m = REPLAY_MARGIN_PX;
        Transform {
            centre: (min + max) / 2.0,
            scale: ((CANVAS.0 - 2.0 * m) / span.x).min((CANVAS.1 - 2.0 * m) / span.y),
        }
    }

    /// The window pixel (px) at which the world point `p` (m) is drawn.
    fn screen(&self, p: DVec2) -> (f64, f64) {
        (
            CANVAS.0 / 2.0 + (p.x - self.centre.x) * self.scale,
            REPLAY_TOOLBAR_PX + CANVAS.1 / 2.0 - (p.y - self.centre.y) * self.scale,
        )
    }
}

/// The frame the tests look at.
const K: usize = 12;

/// Three agents of radius 0.5 m on straight lines over 21 frames, far apart at frame K: agent 0
/// (blue) from (-4, -2) going east at 0.5 m/s, agent 1 (orange) from (4, -2) going west at
/// 0.5 m/s facing east (reversing), agent 2 (green) from (0, 3) going south at 1 m/s, the others
/// facing where they go; a static obstacle; a collision at frame K at (-3, 2.5), away from
/// everything.
fn scene() -> Recording {
    let starts = [
        DVec2::new(-4.0, -2.0),
        DVec2::new(4.0, -2.0),
        DVec2::new(0.0, 3.0),
    ];
    let velocities = [
        DVec2::new(0.5, 0.0),
        DVec2::new(-0.5, 0.0),
        DVec2::new(0.0, -1.0),
    ];
    let mut recording = empty_recording();
    recording.scenario = "browser".into();
    recording.agents = (0..3)
        .map(|i| info(i, 0.5, starts[i], starts[i] + velocities[i] * 4.0, i))
        .collect();
    recording.frames = (0..=20)
        .map(|k| {
            let t = k as f64 * 0.1;
            Frame {
                step: k as u64,
                time: t,
                agents: (0..3)
                    .map(|i| AgentFrame {
                        // Agent 1 reverses: it faces east while it moves west.
                        heading: if i == 1 {
                            0.0
                        } else {
                            velocities[i].to_angle()
                        },
                        ..at(i, starts[i] + velocities[i] * t, velocities[i])
                    })
                    .collect(),
                moving_obstacles: vec![],
            }
        })
        .collect();
    recording.obstacles = vec![vec![
        DVec2::new(2.5, 1.5),
        DVec2::new(4.0, 1.5),
        DVec2::new(4.0, 3.0),
        DVec2::new(2.5, 3.0),
    ]];
    recording.collisions = vec![Collision {
        step: K as u64,
        time: K as f64 * 0.1,
        agent: 0,
        other: Other::StaticObstacle(0),
        position: DVec2::new(-3.0, 2.5),
        clearance: -0.01,
    }];
    recording
}

/// The page of `recording`, in a fresh directory that lives as long as the first value.
fn write_page(test: &str, recording: &Recording) -> (TestDir, PathBuf) {
    let dir = fresh_dir(test);
    let page = dir.join("replay.html");
    write_replay_html(&page, recording).unwrap();
    (dir, page)
}

fn close(actual: [u8; 3], expected: [u8; 3]) -> bool {
    actual
        .iter()
        .zip(expected)
        .all(|(&a, e)| a.abs_diff(e) <= 2)
}

fn numbers(value: &serde_json::Value) -> Vec<f64> {
    value
        .as_array()
        .unwrap_or_else(|| panic!("not a list: {value}"))
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect()
}

const WHITE: [u8; 3] = [255, 255, 255];

#[test]
fn replay_at_frame_k_draws_each_agent_in_its_colour_where_the_transform_puts_it() {
    let recording = scene();
    let (_dir, page) = write_page("browser-frame", &recording);
    let run = load(
        &page,
        &format!("?frame={K}&canvas={}x{}", CANVAS.0, CANVAS.1),
    );
    eprintln!("chromium took {:?}", run.elapsed);

    assert_eq!(
        run.errors(),
        &Vec::<serde_json::Value>::new(),
        "script errors"
    );
    assert_eq!(run.status["frame"], K);
    assert_eq!(run.status["frames"], 21);
    assert_eq!(run.status["playing"], false);
    assert_eq!(run.status["dpr"], 1);
    assert_eq!(
        numbers(&run.status["canvas"]),
        vec![0.0, REPLAY_TOOLBAR_PX, CANVAS.0, CANVAS.1]
    );
    let transform = Transform::of(&recording);
    let scale = run.status["scale"].as_f64().unwrap();
    assert!(
        (scale - transform.scale).abs() < 1e-9,
        "{scale} vs {}",
        transform.scale
    );
    assert_eq!(
        numbers(&run.status["centre"]),
        vec![transform.centre.x, transform.centre.y]
    );
    assert_eq!((run.width, run.height), WINDOW);

    let radius_px = 0.5 * transform.scale;
    assert!(
        radius_px > 10.0,
        "discs large enough to sample: {radius_px} px"
    );
    assert_eq!(run.status["heading_marks"], 3);
    for state in &recording.frames[K].agents {
        let colour = agent_colour(recording.agents[state.id].colour);
        let (x, y) = transform.screen(state.position);
        // Points well inside the disc, off its heading line and off the trail through its centre
        // (turned from the heading by these angles, on screen, where y is down).
        for turn in [0.5, 0.8, 1.2, 1.5] {
            let angle = state.heading + turn * std::f64::consts::PI;
            let (dx, dy) = (0.6 * angle.cos(), -0.6 * angle.sin());
            let p = run.pixel(x + dx * radius_px, y + dy * radius_px);
            assert!(
                close(p, colour),
                "agent {} at ({x:.1}, {y:.1}) + ({dx:.2}, {dy:.2}) r: {p:?}, expected {colour:?}",
                state.id
            );
        }
        // The heading: a line from the centre to the edge, in the colour that shows on the disc
        // (for agent 1, against its motion).
        let mark = heading_colour(recording.agents[state.id].colour);
        for along in [0.3, 0.8] {
            let (dx, dy) = (along * state.heading.cos(), -along * state.heading.sin());
            let p = run.pixel(x + dx * radius_px, y + dy * radius_px);
            assert!(
                close(p, mark),
                "agent {}'s heading at {along} r: {p:?}, expected {mark:?}",
                state.id
            );
        }
        // Just outside the disc, across the direction of motion: background.
        let across = if state.velocity.x != 0.0 {
            (0.0, 1.4)
        } else {
            (1.4, 0.0)
        };
        let p = run.pixel(x + across.0 * radius_px, y + across.1 * radius_px);
        assert_eq!(p, WHITE, "beside agent {}", state.id);
        // Where the agent was at frame 0 there is only its trail, no disc.
        let (x0, y0) = transform.screen(recording.frames[0].agents[state.id].position);
        let p = run.pixel(
            x0 + across.0 * 0.6 * radius_px,
            y0 + across.1 * 0.6 * radius_px,
        );
        assert_eq!(p, WHITE, "agent {}'s start at frame {K}", state.id);
    }

    // The collision at frame K flashes red; the obstacle is grey; empty ground is white.
    let (x, y) = transform.screen(recording.collisions[0].position);
    assert!(
        close(run.pixel(x, y), COLLISION_COLOUR),
        "{:?}",
        run.pixel(x, y)
    );
    let (x, y) = transform.screen(DVec2::new(3.25, 2.25));
    assert!(
        close(run.pixel(x, y), OBSTACLE_COLOUR),
        "{:?}",
        run.pixel(x, y)
    );
    for p in [
        DVec2::new(-2.0, 1.0),
        DVec2::new(2.0, 0.5),
        DVec2::new(0.0, -2.2),
    ] {
        let (x, y) = transform.screen(p);
        assert_eq!(run.pixel(x, y), WHITE, "ground at {p}");
    }
    // Below the fixed canvas the page is blank.
    assert_eq!(run.pixel(400.0, REPLAY_TOOLBAR_PX + CANVAS.1 + 20.0), WHITE);
}

#[test]
fn replay_plays_when_opened_and_honours_the_speed() {
    let recording = scene();
    let (_dir, page) = write_page("browser-play", &recording);
    // 3 s of virtual time at 1x covers the 2 s recording: it ends on the last frame, paused.
    let run = load(&page, "");
    assert_eq!(
        run.errors(),
        &Vec::<serde_json::Value>::new(),
        "script errors"
    );
    assert_eq!(run.status["frame"], 20);
    assert_eq!(run.status["playing"], false);
    // At 0.25x, 3 s show 0.75 s of the run: somewhere in the middle, still playing.
    let run = load(&page, "?speed=0.25");
    assert_eq!(
        run.errors(),
        &Vec::<serde_json::Value>::new(),
        "script errors"
    );
    assert_eq!(run.status["speed"], 0.25);
    let frame = run.status["frame"].as_u64().unwrap();
    assert!(
        (3..=9).contains(&frame),
        "frame {frame} after 0.75 s of simulated time"
    );
    assert_eq!(run.status["playing"], true);
}

#[test]
fn replay_of_an_empty_recording_shows_nothing_and_raises_no_error() {
    let (_dir, page) = write_page("browser-empty", &empty_recording());
    let run = load(&page, "?frame=3&cells=1");
    assert_eq!(
        run.errors(),
        &Vec::<serde_json::Value>::new(),
        "script errors"
    );
    assert_eq!(run.status["frames"], 0);
    assert_eq!(run.status["frame"], 0);
    // The canvas, below the toolbar (whose checkbox and slider are blue).
    let agent_coloured = run.pixels[(REPLAY_TOOLBAR_PX as usize + 1) * WINDOW.0 as usize..]
        .iter()
        .filter(|p| PALETTE.iter().any(|c| close(**p, *c)))
        .count();
    assert_eq!(agent_coloured, 0);
}

#[test]
fn replay_draws_cells_only_when_asked_and_copes_with_agents_without_cells() {
    let mut recording = scene();
    // Agent 0 has a cell at frame K, a square of 3 m around it; the others have none.
    let p = recording.frames[K].agents[0].position;
    recording.frames[K].agents[0].cell = Some(vec![
        p + DVec2::new(-1.5, -1.5),
        p + DVec2::new(1.5, -1.5),
        p + DVec2::new(1.5, 1.5),
        p + DVec2::new(-1.5, 1.5),
    ]);
    let (_dir, page) = write_page("browser-cells", &recording);
    let transform = Transform::of(&recording);
    // Inside the cell, outside the disc and off the trail.
    let (x, y) = transform.screen(p + DVec2::new(0.0, 1.0));

    let size = format!("canvas={}x{}", CANVAS.0, CANVAS.1);
    let off = load(&page, &format!("?frame={K}&{size}"));
    assert_eq!(
        off.errors(),
        &Vec::<serde_json::Value>::new(),
        "script errors"
    );
    assert_eq!(off.status["cells"], false);
    assert_eq!(off.pixel(x, y), WHITE);

    let on = load(&page, &format!("?frame={K}&cells=1&{size}"));
    assert_eq!(
        on.errors(),
        &Vec::<serde_json::Value>::new(),
        "script errors"
    );
    assert_eq!(on.status["cells"], true);
    let tinted = on.pixel(x, y);
    assert_ne!(tinted, WHITE, "the cell is drawn");
    // A light tint of the agent's blue: more blue than red.
    assert!(tinted[2] > tinted[0], "{tinted:?}");
}

#[test]
fn script_errors_are_reported_in_the_status() {
    // The error hook must work, or an empty error list above proves nothing: a recording whose
    // agent list is not a list makes the player throw.
    let (_dir, page) = write_page("browser-error", &scene());
    let text = fs::read_to_string(&page).unwrap();
    let broken = text.replacen("\"agents\":[", "\"agents\":7,\"x\":[", 1);
    assert_ne!(broken, text);
    fs::write(&page, broken).unwrap();
    let run = load(&page, "?frame=1");
    assert_eq!(run.errors().len(), 1, "{:?}", run.status);
}

#[test]
fn thinned_replay_opens_plays_and_names_its_thinning() {
    // 3,000 frames (300 s) of three agents, in a page capped at a fifth of their size.
    let recording = three_agents(3000);
    let dir = fresh_dir("browser-thinned");
    let page = dir.join("replay.html");
    write_replay_html_within(&page, &recording, usize::MAX).unwrap();
    let cap = fs::metadata(&page).unwrap().len() as usize / 5;
    write_replay_html_within(&page, &recording, cap).unwrap();
    assert!(fs::metadata(&page).unwrap().len() as usize <= cap);
    let text = fs::read_to_string(&page).unwrap();
    let every = text
        .split("<span id=\"thinned\">every ")
        .nth(1)
        .and_then(|rest| rest.split(" step shown</span>").next())
        .expect("the page names its thinning")
        .trim_end_matches(char::is_alphabetic)
        .parse::<usize>()
        .unwrap();
    assert!(every >= 5, "every {every}");
    let kept = recording.thinned(every);

    // At 4x, 3 s of virtual time show about 12 s of the run.
    let run = load(&page, "?speed=4");
    assert_eq!(
        run.errors(),
        &Vec::<serde_json::Value>::new(),
        "script errors"
    );
    assert_eq!(run.status["frames"], kept.frames.len());
    assert_eq!(run.status["playing"], true);
    let frame = run.status["frame"].as_u64().unwrap() as usize;
    assert!(frame >= 1, "it plays");
    assert!(
        kept.frames[frame].time <= 12.5,
        "frame {frame} at {} s",
        kept.frames[frame].time
    );
    assert!(
        run.dom
            .contains(&format!("every {} step shown", ordinal(every as u64))),
        "the note is on the page"
    );

    // The last frame, the last step of the run, is there too.
    let last = kept.frames.len() - 1;
    let run = load(&page, &format!("?frame={last}"));
    assert_eq!(
        run.errors(),
        &Vec::<serde_json::Value>::new(),
        "script errors"
    );
    assert_eq!(run.status["frame"], last);
    assert_eq!(kept.frames[last].step, 2999);
}
