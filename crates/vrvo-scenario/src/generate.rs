//! The `[[generators]]`: starts and goals of many agents from a few numbers.

use std::f64::consts::TAU;

use glam::DVec2;
use rand::distr::{Distribution, Uniform};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use toml::Spanned;
use vrvo_geometry::StaticObstacle;

use crate::check::{self, num, Unit};
use crate::error::Source;
use crate::raw::{GeneratorKind, RawGenerator, Xy};
use crate::spatial::PointGrid;
use crate::{AgentSpec, MovingObstacleSpec, ScenarioError, MAX_AGENTS};

/// Attempts a random generator makes for each start and each goal before it gives up.
pub const RANDOM_ATTEMPTS: usize = 1000;

/// What a generator must keep clear of: the agents placed before it and the obstacles.
pub(crate) struct Occupied<'a> {
    pub(crate) agents: &'a [AgentSpec],
    pub(crate) obstacles: &'a [StaticObstacle],
    pub(crate) moving_obstacles: &'a [MovingObstacleSpec],
}

/// One generator's task: its table, where it is, and what it draws from.
pub(crate) struct Job<'a> {
    /// The text it was read from, for errors.
    pub(crate) src: &'a Source<'a>,
    pub(crate) raw: &'a Spanned<RawGenerator>,
    /// Index of the generator in `[[generators]]`.
    pub(crate) index: usize,
    /// The parameters its agents get (radius, ...).
    pub(crate) template: &'a AgentSpec,
    /// Seed of the scenario (a generator's own `seed` takes precedence).
    pub(crate) scenario_seed: u64,
    /// How many more agents the scene may take.
    pub(crate) room: usize,
}

impl Job<'_> {
    fn g(&self) -> &RawGenerator {
        self.raw.get_ref()
    }

    fn label(&self) -> String {
        format!("generator {} ({})", self.index, self.g().kind.as_str())
    }

    fn header_error(&self, message: String) -> ScenarioError {
        self.src.at(self.raw.span(), message)
    }

    fn required<'v, T>(
        &self,
        key: &str,
        v: &'v Option<Spanned<T>>,
    ) -> Result<&'v Spanned<T>, ScenarioError> {
        v.as_ref()
            .ok_or_else(|| self.header_error(format!("{} needs `{key}`", self.label())))
    }

    fn point_or(
        &self,
        key: &str,
        v: &Option<Spanned<Xy>>,
        default: DVec2,
    ) -> Result<DVec2, ScenarioError> {
        v.as_ref()
            .map_or(Ok(default), |v| check::point(self.src, key, v))
    }

    fn required_point(&self, key: &str, v: &Option<Spanned<Xy>>) -> Result<DVec2, ScenarioError> {
        check::point(self.src, key, self.required(key, v)?)
    }

    fn required_positive(
        &self,
        key: &str,
        v: &Option<Spanned<f64>>,
        unit: Unit,
    ) -> Result<f64, ScenarioError> {
        check::positive(self.src, key, self.required(key, v)?, unit)
    }

    fn angle(&self) -> Result<f64, ScenarioError> {
        self.g()
            .start_angle
            .as_ref()
            .map_or(Ok(0.0), |v| check::finite(self.src, "start_angle", v))
    }

    /// A count of at least 1 that fits in the scene.
    fn count(&self, key: &str, v: &Option<Spanned<i64>>) -> Result<usize, ScenarioError> {
        let n = check::count(self.src, key, self.required(key, v)?, 1)?;
        self.fits(Some(n))
    }

    /// `n` (`None`: overflowed) agents, if the scene has room for them.
    fn fits(&self, n: Option<usize>) -> Result<usize, ScenarioError> {
        match n {
            Some(n) if n <= self.room => Ok(n),
            _ => Err(self.header_error(format!(
                "{} makes more agents than a scene may have ({MAX_AGENTS} in all)",
                self.label()
            ))),
        }
    }

    /// The keys this kind takes besides the agent parameters.
    fn keys(kind: GeneratorKind) -> &'static [&'static str] {
        match kind {
            GeneratorKind::Circle => &["count", "circle_radius", "center", "start_angle"],
            GeneratorKind::Grid => &[
                "rows",
                "cols",
                "spacing",
                "origin",
                "goal_origin",
                "goal_offset",
            ],
            GeneratorKind::Random => &["count", "min", "max", "min_spacing", "seed"],
            GeneratorKind::Line => &["count", "start", "end", "goal_offset"],
            GeneratorKind::Crossing => &[
                "flows",
                "count",
                "distance",
                "spacing",
                "center",
                "start_angle",
            ],
        }
    }

    /// The starts and goals of the generator's agents (m), in order.
    pub(crate) fn run(&self, around: &Occupied<'_>) -> Result<Vec<(DVec2, DVec2)>, ScenarioError> {
        let kind = self.g().kind;
        let allowed = Self::keys(kind);
        if let Some((key, at)) = self
            .g()
            .kind_keys()
            .into_iter()
            .find(|(key, _)| !allowed.contains(key))
        {
            return Err(self.src.at(
                at..at,
                format!(
                    "`{key}` is not a key of a `{}` generator (its keys: {})",
                    kind.as_str(),
                    allowed.join(", ")
                ),
            ));
        }
        let placed = match kind {
            GeneratorKind::Circle => self.circle(),
            GeneratorKind::Grid => self.grid(),
            GeneratorKind::Random => self.random(around),
            GeneratorKind::Line => self.line(),
            GeneratorKind::Crossing => self.crossing(),
        }?;
        // Each key is finite, but sums and products of huge ones (a spacing of 1e308 times a
        // column index) are not.
        if let Some((j, (start, goal))) = placed
            .iter()
            .enumerate()
            .find(|(_, (start, goal))| !(start.is_finite() && goal.is_finite()))
        {
            let (what, p) = if start.is_finite() {
                ("goal", goal)
            } else {
                ("start", start)
            };
            return Err(self.header_error(format!(
                "{} puts the {what} of member {j} at ({}, {}): its numbers are too large",
                self.label(),
                p.x,
                p.y
            )));
        }
        Ok(placed)
    }

    /// Agent `i` at `center + R (cos(a0 + 2πi/N), sin(a0 + 2πi/N))`, its goal the antipode.
    fn circle(&self) -> Result<Vec<(DVec2, DVec2)>, ScenarioError> {
        let g = self.g();
        let n = self.count("count", &g.count)?;
        let radius = self.required_positive("circle_radius", &g.circle_radius, Unit::M)?;
        let center = self.point_or("center", &g.center, DVec2::ZERO)?;
        let a0 = self.angle()?;
        Ok((0..n)
            .map(|i| {
                let offset = radius * DVec2::from_angle(a0 + TAU * i as f64 / n as f64);
                (center + offset, center - offset)
            })
            .collect())
    }

    /// Row-major from the lower-left `origin`: agent `r * cols + c` at `origin + spacing (c, r)`.
    fn grid(&self) -> Result<Vec<(DVec2, DVec2)>, ScenarioError> {
        let g = self.g();
        let rows = check::count(self.src, "rows", self.required("rows", &g.rows)?, 1)?;
        let cols = check::count(self.src, "cols", self.required("cols", &g.cols)?, 1)?;
        self.fits(rows.checked_mul(cols))?;
        let spacing = self.required_positive("spacing", &g.spacing, Unit::M)?;
        let origin = self.point_or("origin", &g.origin, DVec2::ZERO)?;
        let goal_shift = match (&g.goal_origin, &g.goal_offset) {
            (Some(o), None) => check::point(self.src, "goal_origin", o)? - origin,
            (None, Some(d)) => check::point(self.src, "goal_offset", d)?,
            (Some(_), Some(d)) => {
                return Err(self.src.at(
                    d.span(),
                    format!(
                        "{} takes `goal_origin` or `goal_offset`, not both",
                        self.label()
                    ),
                ))
            }
            (None, None) => {
                return Err(self.header_error(format!(
                    "{} needs `goal_origin` or `goal_offset`",
                    self.label()
                )))
            }
        };
        Ok((0..rows)
            .flat_map(|r| (0..cols).map(move |c| (r, c)))
            .map(|(r, c)| {
                let p = origin + spacing * DVec2::new(c as f64, r as f64);
                (p, p + goal_shift)
            })
            .collect())
    }

    /// Evenly spaced on `[start, end]`, both included; goals shifted by `goal_offset`.
    fn line(&self) -> Result<Vec<(DVec2, DVec2)>, ScenarioError> {
        let g = self.g();
        let n = self.count("count", &g.count)?;
        let start = self.required_point("start", &g.start)?;
        let end = self.required_point("end", &g.end)?;
        let offset = self.required_point("goal_offset", &g.goal_offset)?;
        let last = (n - 1).max(1) as f64;
        Ok((0..n)
            .map(|i| {
                let p = start.lerp(end, i as f64 / last);
                (p, p + offset)
            })
            .collect())
    }

    /// `flows` flows at angles `a0 + 2πk/flows` around `center`. Agent `j` of flow `k` starts at
    /// `center + (distance + j spacing) u_k` and the whole flow moves by
    /// `-(2 distance + (count - 1) spacing) u_k`: it crosses the centre and lands, in the same
    /// order, at the same distances on the opposite side (no agent has to pass another of its
    /// flow).
    fn crossing(&self) -> Result<Vec<(DVec2, DVec2)>, ScenarioError> {
        let g = self.g();
        let flows_v = self.required("flows", &g.flows)?;
        let flows = check::count(self.src, "flows", flows_v, 2)?;
        if flows > 8 {
            return Err(self.src.at(
                flows_v.span(),
                format!("`flows` must be at most 8, got {flows}"),
            ));
        }
        let n = check::count(self.src, "count", self.required("count", &g.count)?, 1)?;
        self.fits(n.checked_mul(flows))?;
        let distance = self.required_positive("distance", &g.distance, Unit::M)?;
        let spacing = self.required_positive("spacing", &g.spacing, Unit::M)?;
        let center = self.point_or("center", &g.center, DVec2::ZERO)?;
        let a0 = self.angle()?;
        let travel = 2.0 * distance + (n - 1) as f64 * spacing;
        Ok((0..flows)
            .flat_map(|k| (0..n).map(move |j| (k, j)))
            .map(|(k, j)| {
                let u = DVec2::from_angle(a0 + TAU * k as f64 / flows as f64);
                let p = center + (distance + j as f64 * spacing) * u;
                (p, p - travel * u)
            })
            .collect())
    }

    /// Uniform starts, then uniform goals, in the rectangle: each disc inside it, clear of the
    /// obstacles, and at least `min_spacing` (and the sum of radii) from every start (goal) placed
    /// before, this generator's or not.
    fn random(&self, around: &Occupied<'_>) -> Result<Vec<(DVec2, DVec2)>, ScenarioError> {
        let g = self.g();
        let r = self.template.radius;
        let n = self.count("count", &g.count)?;
        let min = self.required_point("min", &g.min)?;
        let max_v = self.required("max", &g.max)?;
        let max = check::point(self.src, "max", max_v)?;
        let spacing_v = self.required("min_spacing", &g.min_spacing)?;
        let spacing = check::positive(self.src, "min_spacing", spacing_v, Unit::M)?;
        if spacing < 2.0 * r {
            return Err(self.src.at(
                spacing_v.span(),
                format!(
                    "`min_spacing` must be at least twice the agents' radius ({} m), got {} m",
                    num(2.0 * r),
                    num(spacing)
                ),
            ));
        }
        let size = max - min;
        if size.x < 2.0 * r || size.y < 2.0 * r {
            return Err(self.src.at(
                max_v.span(),
                format!(
                    "`max` must exceed `min` by at least an agent's diameter ({} m) on both axes, \
                     got min {} and max {}",
                    num(2.0 * r),
                    check::pt(min),
                    check::pt(max)
                ),
            ));
        }
        let range = |lo: f64, hi: f64| {
            Uniform::new_inclusive(lo + r, hi - r).map_err(|e| {
                self.src
                    .at(max_v.span(), format!("cannot sample the rectangle: {e}"))
            })
        };
        let (ux, uy) = (range(min.x, max.x)?, range(min.y, max.y)?);
        let mut rng = match &g.seed {
            Some(seed) => ChaCha8Rng::seed_from_u64(*seed.get_ref()),
            None => {
                // One stream per generator, so two unseeded generators do not repeat each other.
                let mut rng = ChaCha8Rng::seed_from_u64(self.scenario_seed);
                rng.set_stream(self.index as u64);
                rng
            }
        };
        let clear_of_obstacles =
            |p: DVec2| around.obstacles.iter().all(|o| o.distance_to_point(p) >= r);
        let mut sample = |what: &str, others: &[(DVec2, f64)]| {
            let max_other = others.iter().map(|o| o.1).fold(r, f64::max);
            let mut grid = PointGrid::new(spacing.max(r + max_other));
            for (i, o) in others.iter().enumerate() {
                grid.insert(i, o.0);
            }
            let mut placed: Vec<(DVec2, f64)> = others.to_vec();
            let mut out = Vec::with_capacity(n);
            for k in 0..n {
                let p = (0..RANDOM_ATTEMPTS)
                    .map(|_| DVec2::new(ux.sample(&mut rng), uy.sample(&mut rng)))
                    .find(|&p| {
                        clear_of_obstacles(p)
                            && grid.near(p).all(|i| {
                                let (q, rq) = placed[i];
                                p.distance(q) >= spacing.max(r + rq)
                            })
                    });
                let Some(p) = p else {
                    let hint = "enlarge the rectangle, or lower `count` or `min_spacing`";
                    return Err(self.header_error(format!(
                        "{} could not place the {what} of member {k} of its {n} agents \
                         after {RANDOM_ATTEMPTS} attempts: {hint}",
                        self.label()
                    )));
                };
                grid.insert(placed.len(), p);
                placed.push((p, r));
                out.push(p);
            }
            Ok(out)
        };
        let starts_before: Vec<(DVec2, f64)> = around
            .agents
            .iter()
            .map(|a| (a.position, a.radius))
            .chain(
                around
                    .moving_obstacles
                    .iter()
                    .map(|m| (m.position, m.radius)),
            )
            .collect();
        let goals_before: Vec<(DVec2, f64)> =
            around.agents.iter().map(|a| (a.goal, a.radius)).collect();
        let starts = sample("start", &starts_before)?;
        let goals = sample("goal", &goals_before)?;
        Ok(starts.into_iter().zip(goals).collect())
    }
}
