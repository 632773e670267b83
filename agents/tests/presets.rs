//! The baselines' preset files: the shipped ones parse and name tuning datasets that are not the
//! docs' evaluation datasets (seed 0); a file without `[tuning]`, with no seeds or an unknown
//! field is refused by name; an evaluation on one of the tuning datasets is refused.

use hrigym_agents::eval::presets::{Baselines, Benchmark, PresetFile};

#[test]
fn shipped_presets_name_their_tuning_sets_and_are_the_defaults() {
    for (task, kind) in [(Benchmark::Reach, "grasp"), (Benchmark::Walk, "walk")] {
        let p = PresetFile::shipped(task);
        assert_eq!(p.tuning.kind, kind);
        assert!(!p.tuning.seeds.is_empty() && !p.tuning.seeds.contains(&0));
        assert!(!p.tuning.report.is_empty() && !p.tuning.command.is_empty());
        let a = toml::to_string(&Baselines::for_task(task, 7)).unwrap();
        let b = toml::to_string(&p.baselines(7)).unwrap();
        assert_eq!(a, b);
    }
    let study = PresetFile::shipped_at(Benchmark::Reach, hrigym_sim::human::level::Level::Study);
    assert_eq!(study.tuning.level, hrigym_sim::human::level::Level::Study);
    assert!(!study.tuning.seeds.contains(&0) && study.tuning.command.contains("--level study"));
    // The goal-directed filter is the walk's only, with the room's destinations filled in.
    assert!(
        Baselines::for_task(Benchmark::Reach, 0)
            .particle_destinations
            .is_none()
    );
    let walk = Baselines::for_task(Benchmark::Walk, 3);
    let pd = walk.particle_destinations.unwrap();
    assert!(!pd.destinations.is_empty() && pd.seed == 3 && walk.particle.seed == 3);
}

#[test]
fn preset_files_must_name_a_tuning_set_the_evaluation_never_uses() {
    let tmp = tempfile::tempdir().unwrap();
    let shipped = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/presets/reach.toml"),
    )
    .unwrap();
    let write = |name: &str, text: &str| {
        let p = tmp.path().join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let ok = PresetFile::load(&write("ok.toml", &shipped)).unwrap();
    // No [tuning]: refused, saying what to add.
    let untuned: String = {
        let mut t: toml::Table = toml::from_str(&shipped).unwrap();
        t.remove("tuning");
        toml::to_string(&t).unwrap()
    };
    let e = PresetFile::load(&write("untuned.toml", &untuned))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("untuned.toml") && e.contains("names no tuning set"),
        "{e}"
    );
    let e = PresetFile::load(&write(
        "noseeds.toml",
        &shipped.replace("seeds = [101, 102]", "seeds = []"),
    ))
    .unwrap_err()
    .to_string();
    assert!(e.contains("tuning.seeds"), "{e}");
    let e = PresetFile::load(&write(
        "typo.toml",
        &shipped.replace("[linear]", "[linear]\nwindw = 3"),
    ))
    .unwrap_err()
    .to_string();
    assert!(e.contains("windw"), "{e}");
    // A dataset of a tuning seed is refused; another seed, or recorded data, is evaluated.
    let dataset = |name: &str, cfg: Option<&str>| {
        let d = tmp.path().join(name);
        std::fs::create_dir_all(&d).unwrap();
        if let Some(c) = cfg {
            std::fs::write(d.join("config.toml"), c).unwrap();
        }
        d
    };
    let seen = dataset("seen", Some("kind = \"grasp\"\nseed = 101\n"));
    let e = ok.check_unseen(&seen).unwrap_err().to_string();
    assert!(e.contains("seed 101") && e.contains("tuned on"), "{e}");
    ok.check_unseen(&dataset("unseen", Some("kind = \"grasp\"\nseed = 0\n")))
        .unwrap();
    ok.check_unseen(&dataset("walk", Some("kind = \"walk\"\nseed = 101\n")))
        .unwrap();
    ok.check_unseen(&dataset("recorded", None)).unwrap();
}
