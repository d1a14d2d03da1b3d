//! The anatomy of a drop: where 8-Pickup&Place boxes are let go, whether they come to rest
//! on their targets, and where they end, per drop type (box, slot, level).
//!
//! A [`ReleaseRecorder`] watches a [`PickPlace`] episode step by step, whatever acts in it
//! (the scripted expert, an agent, a replay), and writes one [`Release`] per release
//! attempt: each time a drop stage ends ([`super::Info::release`]). For each it keeps
//! - the **release point**: the box centre relative to its target, `[dx, dz]` (m), at the
//!   last step the hand still held the box (a pinch: both sides of the gripper touching,
//!   the fingers closed, the box near the fingertips);
//! - the **outcome**: the drop completed (the box rests on its target, the hand away) or
//!   the box was let go off its target;
//! - the **aftermath**, [`AFTERMATH_STEPS`] control steps later (or at the episode's end):
//!   the box's offset from the target, its speed, its tilt, and whether it is held again.
//!
//! [`ReleaseTable`] sums them per drop type. Heights are of box centres; a box resting on
//! its level-0 target has its centre [`BOX_HALF`] above the table, on level 1 three box
//! halves.

use super::pick_place::{Drop, PickPlace};
use super::stacker::BOX_HALF;
use super::stage::{Geometry, Stage};
use super::Step;

/// Control steps (0.01 s each) after a release's outcome at which its aftermath is read.
pub const AFTERMATH_STEPS: usize = 50;

/// The box's state [`AFTERMATH_STEPS`] after a release's outcome.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aftermath {
    /// Box centre minus target, `[dx, dz]` (m).
    pub offset: [f32; 2],
    /// Speed of the box centre (m/s).
    pub speed: f32,
    /// Tilt: the box's angle folded to [0, 45°] (degrees; a box lying on any face is 0).
    pub tilt_deg: f32,
    /// Whether the hand holds it again.
    pub held: bool,
    /// Whether it is the box of a later drop, past that drop's reach-above stage (the
    /// hand is at it again on purpose: tasks that move one box twice in a row).
    pub taken_again: bool,
}

impl Aftermath {
    /// At rest: slower than 1 cm/s and not held.
    pub fn at_rest(&self) -> bool {
        self.speed < 0.01 && !self.held
    }

    /// Where the box ends, read from its height: `on target` (within the stage rules'
    /// tolerance of 1.5 box sizes across and 2 mm up), else `table` (its centre one box half
    /// above the floor level, ±5 mm), `on a box` (three halves), `elsewhere` (tilted, on a
    /// wall or a slope, in the air), `taken again` (for its next drop) or `held`.
    pub fn place(&self, target_z: f32) -> &'static str {
        let z = target_z + self.offset[1];
        if self.taken_again {
            "taken again"
        } else if self.held {
            "held"
        } else if self.offset[0].abs() < 1.5 * BOX_HALF && self.offset[1].abs() < 0.002 {
            "on target"
        } else if (z - BOX_HALF).abs() < 0.005 {
            "table"
        } else if (z - 3.0 * BOX_HALF).abs() < 0.005 {
            "on a box"
        } else {
            "elsewhere"
        }
    }
}

/// One release attempt.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Release {
    /// Which drop of the task (0-based).
    pub drop_index: usize,
    /// The drop: box, slot, level.
    pub drop: Drop,
    /// Its target centre `[x, z]` (m, world).
    pub target: [f32; 2],
    /// Box centre minus target at the last step the box was held, `[dx, dz]` (m); `None`
    /// when the box was not held in this drop stage (it was pushed, or fell from a grasp
    /// that the stage rules did not count as held).
    pub release_point: Option<[f32; 2]>,
    /// Whether the drop completed.
    pub completed: bool,
    /// The box [`AFTERMATH_STEPS`] later (or at the episode's end, `aftermath_steps` fewer).
    pub aftermath: Aftermath,
    /// Control steps from the outcome to the aftermath's reading.
    pub aftermath_steps: usize,
}

/// A release whose aftermath is still being waited for.
struct Pending {
    release: Release,
    steps: usize,
}

/// Records the releases of one [`PickPlace`] episode: [`ReleaseRecorder::observe`] after
/// every step, [`ReleaseRecorder::finish`] at its end.
#[derive(Default)]
pub struct ReleaseRecorder {
    /// The current drop's last held release point.
    held_at: Option<(usize, [f32; 2])>,
    pending: Vec<Pending>,
    done: Vec<Release>,
    /// Per drop worked on: its index, the drop, the furthest stage reached and the
    /// closest approach of the grasp site to the drop point (m).
    furthest: Vec<(usize, Drop, Stage, f32)>,
    completed: Vec<Drop>,
}

/// What one episode did: its releases, and how far it got with each drop it worked on.
#[derive(Clone, Debug, Default)]
pub struct EpisodeReleases {
    /// The releases, in order of their outcome.
    pub releases: Vec<Release>,
    /// Each drop the episode worked on (from its start drop to the one it ended in), with
    /// the furthest stage it reached there and the closest approach (m) of the grasp site
    /// to the drop point, 3 box sizes above the target (the drop stage begins within 1.5
    /// box sizes of it).
    pub furthest: Vec<(Drop, Stage, f32)>,
    /// The drops it completed, in order, whether or not a release preceded them (a box let
    /// go high above its target falls out of the drop stage, which counts a failed
    /// release, and lands on its target from another stage).
    pub completed: Vec<Drop>,
    /// Whether it finished every drop.
    pub solved: bool,
}

/// Whether the hand holds the box of `drop` (`g` its geometry): a pinch, both sides of
/// the gripper touching (finger or fingertip, and thumb or thumbtip), the fingers closed
/// (tip gap below 2.5 box sizes, the stage rules' threshold), the box centre within 3 box
/// sizes of the fingertips' hinges. (The stage rules measure 2 box sizes from the grasp
/// site instead, so a box that slips down in the fingers while carried counts there as let
/// go: the expert's do, now and then.)
fn held(env: &PickPlace, g: &Geometry) -> bool {
    let t = env.stacker().touch();
    let m = g.midtip();
    let d = [m[0] - g.box_position[0], m[1] - g.box_position[1]];
    (t[1] > 0.0 || t[3] > 0.0)
        && (t[2] > 0.0 || t[4] > 0.0)
        && g.finger_dist() < 2.5 * BOX_HALF
        && (d[0] * d[0] + d[1] * d[1]).sqrt() < 3.0 * BOX_HALF
}

fn offset(g: &Geometry) -> [f32; 2] {
    [
        g.box_position[0] - g.target[0],
        g.box_position[1] - g.target[1],
    ]
}

fn aftermath(env: &PickPlace, drop_index: usize, drop: Drop, target: [f32; 2]) -> Aftermath {
    let s = env.stacker().state().boxes[drop.box_index];
    let g = Geometry {
        target,
        ..env.geometry(drop)
    };
    let q = std::f32::consts::FRAC_PI_2;
    let folded = s.angle.rem_euclid(q);
    Aftermath {
        offset: offset(&g),
        speed: (s.velocity[0].powi(2) + s.velocity[1].powi(2)).sqrt(),
        tilt_deg: folded.min(q - folded).to_degrees(),
        held: held(env, &g),
        taken_again: env.drops_done() > drop_index
            && env
                .current_drop()
                .is_some_and(|d| d.box_index == drop.box_index)
            && env.stage().is_some_and(|s| s != Stage::ReachAbove),
    }
}

impl ReleaseRecorder {
    /// A recorder for a new episode.
    pub fn new() -> Self {
        Self::default()
    }

    /// Reads `env` after a step that returned `step`; `drop_before` is the current drop's
    /// index before that step ([`PickPlace::drops_done`]).
    pub fn observe(&mut self, env: &PickPlace, drop_before: usize, step: &Step) {
        let drops = env.task().drops();
        for p in &mut self.pending {
            p.steps += 1;
        }
        // In order of their outcomes, so the ready ones come first.
        let ready = self
            .pending
            .iter()
            .take_while(|p| p.steps >= AFTERMATH_STEPS)
            .count();
        self.done
            .extend(self.pending.drain(..ready).map(|p| Self::read(env, p)));
        let drop = drops[drop_before];
        if env.drops_done() > drop_before {
            self.completed.push(drop);
        }
        if let Some(completed) = step.info.release {
            let target = env.target(drop);
            let release_point = self
                .held_at
                .take()
                .filter(|(i, _)| *i == drop_before)
                .map(|(_, p)| p);
            self.pending.push(Pending {
                release: Release {
                    drop_index: drop_before,
                    drop,
                    target,
                    release_point,
                    completed,
                    aftermath: aftermath(env, drop_before, drop, target),
                    aftermath_steps: 0,
                },
                steps: 0,
            });
        }
        if let (Some(current), Some(stage)) = (env.current_drop(), env.stage()) {
            let i = env.drops_done();
            let g = env.geometry(current);
            let [ax, az] = g.above_target();
            let approach = ((g.grasp[0] - ax).powi(2) + (g.grasp[1] - az).powi(2)).sqrt();
            match self.furthest.last_mut() {
                Some((j, _, s, closest)) if *j == i => {
                    if stage.index() > s.index() {
                        *s = stage;
                    }
                    *closest = closest.min(approach);
                }
                _ => self.furthest.push((i, current, stage, approach)),
            }
            if held(env, &g) {
                self.held_at = Some((env.drops_done(), offset(&g)));
            }
        }
    }

    fn read(env: &PickPlace, p: Pending) -> Release {
        Release {
            aftermath: aftermath(env, p.release.drop_index, p.release.drop, p.release.target),
            aftermath_steps: p.steps,
            ..p.release
        }
    }

    /// What the episode did, `solved` or not; the releases still waiting for their
    /// aftermath read it from `env`'s last state.
    pub fn finish(mut self, env: &PickPlace, solved: bool) -> EpisodeReleases {
        self.done
            .extend(self.pending.drain(..).map(|p| Self::read(env, p)));
        EpisodeReleases {
            releases: self.done,
            furthest: self
                .furthest
                .into_iter()
                .map(|(_, d, s, a)| (d, s, a))
                .collect(),
            completed: self.completed,
            solved,
        }
    }
}

/// Running mean and standard deviation.
#[derive(Clone, Copy, Debug, Default)]
struct Moments {
    n: usize,
    sum: f64,
    sum_sq: f64,
}

impl Moments {
    fn add(&mut self, x: f32) {
        self.n += 1;
        self.sum += x as f64;
        self.sum_sq += (x as f64).powi(2);
    }

    /// "mean ± sd" in `scale` units, or "–".
    fn show(&self, scale: f64) -> String {
        if self.n == 0 {
            return "–".into();
        }
        let m = self.sum / self.n as f64;
        let var = (self.sum_sq / self.n as f64 - m * m).max(0.0);
        format!("{:.1} ± {:.1}", m * scale, var.sqrt() * scale)
    }
}

/// The releases of one drop type.
#[derive(Clone, Debug, Default)]
struct Row {
    attempts: usize,
    completed: usize,
    unheld: usize,
    height: Moments,
    across: Moments,
    at_rest: usize,
    places: std::collections::BTreeMap<&'static str, usize>,
    completed_then_moved: usize,
    /// Episodes that worked on this drop, by the furthest stage reached (index).
    furthest: [usize; 6],
    /// Their closest approaches to the drop point (m).
    approach: Moments,
    /// Completions of the drop, with or without a release event.
    done: usize,
}

/// Releases summed per drop type (box, slot, level), printable as a Markdown table.
#[derive(Clone, Debug, Default)]
pub struct ReleaseTable {
    rows: std::collections::BTreeMap<(usize, usize, usize), Row>,
    /// Episodes added.
    pub episodes: usize,
    /// Episodes that finished every drop.
    pub solved: usize,
}

impl ReleaseTable {
    /// Adds one episode's releases and whether it solved its task.
    pub fn add_episode(&mut self, episode: &EpisodeReleases) {
        self.episodes += 1;
        self.solved += episode.solved as usize;
        for (d, stage, approach) in &episode.furthest {
            let row = self.rows.entry((d.box_index, d.slot, d.level)).or_default();
            row.furthest[stage.index()] += 1;
            row.approach.add(*approach);
        }
        for d in &episode.completed {
            self.rows
                .entry((d.box_index, d.slot, d.level))
                .or_default()
                .done += 1;
        }
        for r in &episode.releases {
            let d = r.drop;
            let row = self.rows.entry((d.box_index, d.slot, d.level)).or_default();
            row.attempts += 1;
            row.completed += r.completed as usize;
            match r.release_point {
                Some([dx, dz]) => {
                    row.height.add(dz);
                    row.across.add(dx);
                }
                None => row.unheld += 1,
            }
            if r.aftermath_steps < AFTERMATH_STEPS {
                // The episode ended first (at the task's last drop, always): nothing to see.
                *row.places
                    .entry("not seen (the episode ended)")
                    .or_default() += 1;
                continue;
            }
            row.at_rest += r.aftermath.at_rest() as usize;
            let place = r.aftermath.place(r.target[1]);
            *row.places.entry(place).or_default() += 1;
            row.completed_then_moved +=
                (r.completed && !matches!(place, "on target" | "held" | "taken again")) as usize;
        }
    }

    /// Release attempts and the completed ones of drop type (box, slot, level).
    pub fn counts(&self, box_index: usize, slot: usize, level: usize) -> (usize, usize) {
        self.rows
            .get(&(box_index, slot, level))
            .map_or((0, 0), |r| (r.attempts, r.completed))
    }

    /// Mean height above the target (m) at which boxes of drop type (box, slot, level) were
    /// let go, over the releases whose box was held; `None` when there were none.
    pub fn mean_release_height(&self, box_index: usize, slot: usize, level: usize) -> Option<f64> {
        let m = self.rows.get(&(box_index, slot, level))?.height;
        (m.n > 0).then(|| m.sum / m.n as f64)
    }

    /// The table: one row per drop type.
    pub fn markdown(&self) -> String {
        let mut s = String::from(
            "| drop (box → slot, level) | episodes at it, by the furthest stage reached | closest approach to the drop point (mm) | drop completed | release attempts | completed | released at, height above target (mm) | released at, offset across (mm) | not held before | at rest after 0.5 s | where the box is 0.5 s later | completed, then moved off |\n| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n",
        );
        for ((b, slot, level), r) in &self.rows {
            let places: Vec<String> = r.places.iter().map(|(p, n)| format!("{p} {n}")).collect();
            let furthest: Vec<String> = Stage::ALL
                .iter()
                .zip(r.furthest)
                .filter(|(_, n)| *n > 0)
                .map(|(st, n)| format!("{} {n}", st.name()))
                .collect();
            s += &format!(
                "| box {b} → slot {slot}, {} | {} | {} | {} | {} | {} ({:.0} %) | {} | {} | {} | {} | {} | {} |\n",
                if *level == 0 { "table" } else { "on a box" },
                furthest.join(", "),
                r.approach.show(1000.0),
                r.done,
                r.attempts,
                r.completed,
                100.0 * r.completed as f64 / r.attempts.max(1) as f64,
                r.height.show(1000.0),
                r.across.show(1000.0),
                r.unheld,
                r.at_rest,
                places.join(", "),
                r.completed_then_moved,
            );
        }
        s
    }
}

/// What acts in the episodes of [`record_releases`]: the scripted expert, an agent, ….
pub trait Controller {
    /// A new episode starts from `env`'s reset state; `seed` is the episode's.
    fn reset(&mut self, env: &PickPlace, seed: u64);
    /// The action (5 values) for observation `obs` of `env`.
    fn act(&mut self, env: &PickPlace, obs: &[f32], action: &mut [f32]);
}

/// `episodes` episodes of `controller` in `env` (each to its end or the horizon), their
/// releases summed per drop type. Episode i is reset with the i-th draw of a ChaCha8
/// stream of `seed`.
pub fn record_releases(
    env: &mut PickPlace,
    controller: &mut dyn Controller,
    episodes: usize,
    seed: u64,
) -> ReleaseTable {
    use super::Env;
    use rand::{RngExt, SeedableRng};
    let mut seeds = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut table = ReleaseTable::default();
    let mut obs = vec![0.0; env.observation_dim()];
    let mut action = vec![0.0; env.action_dim()];
    for _ in 0..episodes {
        let episode_seed: u64 = seeds.random();
        env.reset(episode_seed, &mut obs);
        controller.reset(env, episode_seed);
        let mut recorder = ReleaseRecorder::new();
        let mut solved = false;
        for _ in 0..env.horizon() {
            controller.act(env, &obs, &mut action);
            let before = env.drops_done();
            let step = env.step(&action, &mut obs);
            recorder.observe(env, before, &step);
            if step.terminated || step.truncated {
                solved = step.info.success;
                break;
            }
        }
        table.add_episode(&recorder.finish(env, solved));
    }
    table
}
