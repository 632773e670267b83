//! Difficulty levels of the synthetic human: named presets of the dataset settings.
//!
//! Contract: a [`Level`] picks the defaults of every [`DatasetConfig`] field; a field a config
//! file sets overrides its level's default ([`DatasetConfig::from_toml`]). `easy` is the
//! original human, byte-identical datasets for a seed. `study` sets each source of difficulty
//! to a published statistic or, where none was found, a documented assumption; the sources are
//! `../shared/notes/human-study.md` (tags V verified, D derived, A assumption) and are cited
//! beside each value in [`DatasetConfig::at_level`]. Nothing in a level reads an evaluation's
//! results. Calibration against the published values: `hrigym data calibrate` and
//! `reports/2026-12-24-study-level-calibration.md`.

use crate::error::{SimError, SimResult};
use crate::human::dataset::{DatasetConfig, DatasetKind};
use crate::human::participant::{Effect, Population};
use crate::human::variation::ReachVariability;

/// A difficulty level.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Level {
    /// The original synthetic human: three goals far apart, straight reaches, one heading per
    /// walking destination.
    #[default]
    Easy,
    /// Variability and layouts as the published studies report them.
    Study,
}

impl Level {
    /// Every level, in order.
    pub const ALL: [Level; 2] = [Level::Easy, Level::Study];

    /// The level's name in configs and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Level::Easy => "easy",
            Level::Study => "study",
        }
    }

    /// Parses a level name; the error lists the valid ones.
    pub fn parse(name: &str) -> SimResult<Self> {
        Self::ALL
            .into_iter()
            .find(|l| l.name() == name)
            .ok_or_else(|| {
                SimError::bad(
                    "level",
                    format!(
                        "unknown level {name:?}: expected one of {}",
                        Self::ALL.map(Level::name).join(", ")
                    ),
                )
            })
    }
}

/// Settings whose defaults depend on a [`Level`].
pub trait Leveled: Sized + serde::Serialize + serde::de::DeserializeOwned {
    /// The defaults at `level` (at `Easy`, the type's `Default`).
    fn at_level(level: Level) -> Self;
    /// The level these settings name.
    fn level(&self) -> Level;
}

/// The `level` a TOML table or JSON object names (easy if none; an unknown one is an error that
/// lists the valid ones).
fn named_level(v: Option<&str>) -> Result<Level, String> {
    v.map_or(Ok(Level::Easy), |n| {
        Level::parse(n).map_err(|e| e.to_string())
    })
}

/// Reads `C` from TOML: its `level` picks the defaults, every field the text sets overrides
/// them; errors carry the line of a syntax, field or type error.
pub fn leveled_from_toml<C: Leveled>(text: &str) -> Result<C, String> {
    // An unknown level is named with the valid ones; then fields and types are checked with line
    // numbers (over the easy defaults). At the easy level that is the answer, and integers above
    // i64, which a TOML table cannot hold, pass.
    let table = toml::from_str::<toml::Table>(text);
    if let Ok(t) = &table {
        named_level(t.get("level").and_then(|v| v.as_str()))?;
    }
    let typed = toml::from_str::<C>(text).map_err(|e| e.to_string())?;
    if typed.level() == Level::Easy {
        return Ok(typed);
    }
    let table = table.map_err(|e| e.to_string())?;
    let level = typed.level();
    let toml::Value::Table(mut merged) =
        toml::Value::try_from(C::at_level(level)).map_err(|e| e.to_string())?
    else {
        unreachable!("settings serialise to a table")
    };
    overlay(&mut merged, &table);
    toml::Value::Table(merged)
        .try_into()
        .map_err(|e: toml::de::Error| e.to_string())
}

/// Reads `C` from JSON the way [`leveled_from_toml`] reads TOML; a wrong type is named by its
/// path.
pub fn leveled_from_json<C: Leveled>(v: serde_json::Value) -> Result<C, String> {
    let level = named_level(v.get("level").and_then(|l| l.as_str()))?;
    let mut base = serde_json::to_value(C::at_level(level)).map_err(|e| e.to_string())?;
    fn lay(base: &mut serde_json::Value, over: serde_json::Value) {
        match (base, over) {
            (serde_json::Value::Object(b), serde_json::Value::Object(o)) => {
                for (k, v) in o {
                    match b.get_mut(&k) {
                        Some(slot) if slot.is_object() && v.is_object() => lay(slot, v),
                        _ => {
                            b.insert(k, v);
                        }
                    }
                }
            }
            (b, o) => *b = o,
        }
    }
    lay(&mut base, v);
    serde_path_to_error::deserialize::<_, C>(base).map_err(|e| e.to_string())
}

/// Recursively lays `over` onto `base`: tables merge key by key, everything else replaces.
fn overlay(base: &mut toml::Table, over: &toml::Table) {
    for (k, v) in over {
        match (base.get_mut(k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => overlay(b, o),
            _ => {
                base.insert(k.clone(), v.clone());
            }
        }
    }
}

/// The study level's population of participants (sources beside each value).
pub fn study_population() -> Population {
    let mut pop = Population::default();
    let p = &mut pop;
    // Between-participant CV of movement time ~20 % (human-study.md §1, MT CV [A]): the
    // intercept's spread carries it (0.12 s of a ~0.65 s reach, with the slope's 0.025 s/bit).
    p.fitts_a = Effect::new(0.26, 0.12);
    p.fitts_b = Effect::new(0.125, 0.025);
    // Within-participant CV of movement time 8 % (§1 [A]).
    p.mt_noise = Effect::new(0.08, 0.02);
    // Peak speed at ~0.40 MT (SD 0.05) (§1 Jeannerod 1984 [V], Marteniuk 1987 [V]; value [A]).
    p.decel_skew = Effect::new(1.15, 0.12);
    // Maximum lateral deviation / path length 0.05 (SD 0.03) (§1 curvature [A]).
    p.curvature = Effect::new(0.05, 0.03);
    // MGA slope 0.8, SD 0.10 between participants; within SD 4 mm, independent of size (§1
    // MGA [A], Ganel 2008 [V qualitative]). The intercept is 30 mm rather than the note's
    // 20 mm so the 7.5 cm cube keeps a margin (at 20 mm its MGA would be its own edge); its
    // spread between participants is an assumption (8 mm: hand sizes differ by ~15 %).
    p.mga_slope = Effect::new(0.8, 0.10);
    p.mga_intercept = Effect::new(0.03, 0.008);
    p.mga_noise = Effect::new(0.004, 0.001);
    // MGA at 0.67 MT (SD 0.08) (§1 Hu 2005 [V]; SD [A]).
    p.mga_timing = Effect::new(0.67, 0.08);
    // Walking keeps the easy speed (0.6 m/s, SD 0.06): [target-pred]'s own recordings have
    // 80-100 detections at 7-8 fps on the 6.6 m path, i.e. 0.5-0.6 m/s indoors [D], well
    // below the outdoor usual 1.31 m/s (§5 Murtagh 2020 [V]).
    pop
}

/// The study level's reach variation (sources beside each value).
pub fn study_reach() -> ReachVariability {
    let mut rv = ReachVariability::default();
    let r = &mut rv;
    // Mid-reach changes of mind: 2-5 % of reaches (§2 [A]); the upper end, since close goals
    // are harder to tell apart and changes of mind grow with difficulty (Resulaj 2009 [V]).
    r.switch_probability = 0.05;
    // Correction latency 120 ms (§2 Brenner & Smeets 1997, Prablanc & Martin 1992 [V]) and a
    // movement 70 ms longer (Prablanc & Martin 1992: 66-80 ms [V]).
    r.switch_latency = 0.12;
    r.switch_extension = 0.07;
    // Extra velocity peaks in 10 % of reaches, dipping below 20 % of the speed (§1, §2 [A]).
    r.hesitation_probability = 0.10;
    r.hesitation_depth = 0.8;
    // Endpoint SD 6 mm across, 9 mm along the movement (§1 Gordon 1994 [V qual.], [A]).
    r.endpoint_sd_across = 0.006;
    r.endpoint_sd_along = 0.009;
    // The resting posture varies by ~2 cm per axis between reaches [A].
    r.start_sd = 0.02;
    rv
}

impl DatasetConfig {
    /// The defaults of `kind` at `level`; see the module docs.
    pub fn at_level(kind: DatasetKind, level: Level) -> Self {
        let mut c = Self {
            kind,
            level,
            ..Self::default()
        };
        if level == Level::Easy {
            return c;
        }
        c.population = study_population();
        // An assembly bench: seven cube places 10-15 cm apart, three of them on one line from the
        // start ((0.22, -0.015), (0.12, 0.0), (0.02, 0.015)), so a direction alone does not tell
        // them apart (issue 43; spacing [A]: parts bins of a bench are a hand's width apart).
        c.grasp.goals = vec![
            [0.22, 0.10],
            [0.22, -0.015],
            [0.12, 0.12],
            [0.12, 0.0],
            [0.12, -0.12],
            [0.02, 0.015],
            [0.02, -0.10],
        ];
        c.reach = study_reach();
        // Gaze leads the hand by 0.56 s (SD 0.2) (§3 Land 1999 [V]; SD [A]); look-ahead
        // fixations elsewhere precede 20 % of reaches (Mennie 2007 [V]); wearable tracker
        // accuracy ~1 degree (MacInnes 2018: 0.8-1.4 [V]); 3 % of samples lost (MacInnes 2018:
        // 97-99 % valid [V]): a dropout starts with p 0.005 per frame and lasts 6 frames.
        let z = &mut c.gaze;
        z.lead_mean = 0.56;
        z.lead_sd = 0.2;
        z.distractor_probability = 0.2;
        z.tracker_noise_deg = 1.0;
        z.dropout_probability = 0.005;
        // The gaze is on the target before the hand starts in ~90 % of reaches (§3 [A], from
        // Land & Hayhoe 2001 "usually" and Johansson 2001); in the rest it arrives during the
        // reach, 0.25 s after onset on average [A] (eye-hand latency after a look-ahead is
        // +122 ms: Mennie 2007 [V]).
        z.late_probability = 0.10;
        z.late_delay = 0.25;
        // Hand keypoints: 2-D error ~1.8 % of the hand crop (§4 MMPose EPE [V/D]; the sensor's
        // hand spans ~120 px, so ~2 px), 3 % of frames lost (§4 [A]).
        c.camera.pixel_noise = 2.0;
        c.camera.drop_probability = 0.03;
        // The 3-D wrist that reach predictors read, as a multi-view OpenPose gives it: 47 % of
        // errors under 20 mm, 80 % under 30 mm, 10 % over 40 mm from 2-D failures (§4 Nakano
        // 2020 [V]): 13 mm per axis and 10 % gross errors of 40 mm per axis give ~47 / 78 / 10 % [D];
        // 3 % of frames without a detection (§4 [A]).
        c.detector.noise = 0.013;
        c.detector.outlier_probability = 0.1;
        c.detector.outlier_sd = 0.04;
        c.detector.dropout_probability = 0.03;
        let w = &mut c.walk;
        // A room with nine destinations on three headings (two or three share one) and a table
        // in the middle that the central paths walk around (issue 43; layout [A]).
        let placed = [
            (-30.0f64, 2.4),
            (-30.0, 4.2),
            (-30.0, 6.0),
            (0.0, 2.0),
            (0.0, 5.2),
            (0.0, 6.6),
            (30.0, 2.4),
            (30.0, 4.2),
            (30.0, 6.0),
        ];
        w.destinations = placed
            .iter()
            .map(|(a, d)| [d * a.to_radians().cos(), d * a.to_radians().sin()])
            .collect();
        w.obstacles = vec![[3.4, 0.0, 0.5]];
        // A person detector's ground-plane error from one camera 1.5-2.4 m high ([target-pred]):
        // 0.10 m per axis [A] (no published figure found; a box's foot point moves by ~2 % of the
        // distance with a few pixels of box error at 5 m).
        w.detection_noise = 0.10;
        // Lateral path deviation ~5 % of the goal distance (§5 Sreenivasa 2015 [V]): 0.22 m of a
        // 4.5 m walk.
        w.turn_sd = 0.22;
        // Stops on the way in 10 % of walks, ~1 s each [A] (daily-life bouts are short and
        // broken by rests: §5 Orendurff 2008 [V]).
        w.stop_probability = 0.1;
        w.stop_duration = 1.0;
        c
    }

    /// Parses a dataset config: `level` (default easy) picks the defaults, every field the text
    /// sets overrides them ([`leveled_from_toml`]); `origin` names the text in errors.
    pub fn from_toml(text: &str, origin: &str) -> SimResult<Self> {
        leveled_from_toml(text)
            .map_err(|e| SimError::bad("dataset config", format!("{origin}: {e}")))
    }
}

impl Leveled for DatasetConfig {
    /// The defaults of a grasp dataset at `level` (the kind is a field like any other).
    fn at_level(level: Level) -> Self {
        Self::at_level(DatasetKind::Grasp, level)
    }
    fn level(&self) -> Level {
        self.level
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_overrides_its_levels_defaults_and_unknown_levels_are_listed() {
        let c =
            DatasetConfig::from_toml("level = \"study\"\n[reach]\nstart_sd = 0.0\n", "t").unwrap();
        assert_eq!(c.level, Level::Study);
        assert_eq!(c.reach.start_sd, 0.0);
        assert_eq!(c.reach.switch_probability, 0.05);
        assert_eq!(c.grasp.goals.len(), 7);
        let easy = DatasetConfig::from_toml("", "t").unwrap();
        assert_eq!(easy, DatasetConfig::default());
        let e = DatasetConfig::from_toml("level = \"hard\"\n", "f.toml")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("f.toml") && e.contains("easy") && e.contains("study"),
            "{e}"
        );
        assert!(
            Level::parse("hard")
                .unwrap_err()
                .to_string()
                .contains("easy, study")
        );
    }

    #[test]
    fn the_study_level_round_trips_through_its_saved_config() {
        for kind in [DatasetKind::Grasp, DatasetKind::Walk, DatasetKind::Handover] {
            let c = DatasetConfig::at_level(kind, Level::Study);
            crate::human::dataset::validate(&c).unwrap();
            let text = toml::to_string_pretty(&c).unwrap();
            assert_eq!(DatasetConfig::from_toml(&text, "saved").unwrap(), c);
        }
    }
}
