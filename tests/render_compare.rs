//! End to end: `render --compare` puts one labelled tile per driver into one MP4, each tile's
//! outcome is the outcome `eval-controllers` scores on the same seed, the final frame is held
//! `--hold` seconds, and bad driver lists are refused before anything is written.

mod common;
use common::{fails, hrigym, ok, probe_video, s};

use std::path::Path;
use std::process::Command;

/// The last frame of a video as RGB bytes.
fn last_frame(path: &Path, w: usize, h: usize) -> Vec<u8> {
    let out = Command::new("ffmpeg")
        .args(["-v", "error", "-sseof", "-0.3", "-i"])
        .arg(path)
        .args(["-frames:v", "1", "-f", "rawvideo", "-pix_fmt", "rgb24", "-"])
        .output()
        .expect("ffmpeg runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(out.stdout.len(), w * h * 3);
    out.stdout
}

fn compare(out: &Path, hold: &str) -> String {
    ok(&hrigym(&[
        "render",
        "--task",
        "handover-r2h",
        "--compare",
        "--controller",
        "oracle",
        "--controller",
        "reactive",
        "--seed",
        "3",
        "--camera",
        "handover_close",
        "--fps",
        "10",
        "--width",
        "160",
        "--height",
        "120",
        "--hold",
        hold,
        "--out",
        s(out),
    ]))
}

#[test]
fn each_tile_is_its_driver_s_eval_controllers_episode() {
    let dir = tempfile::tempdir().unwrap();
    let (held, bare) = (dir.path().join("held.mp4"), dir.path().join("bare.mp4"));
    let printed = compare(&held, "1");
    let tiles: Vec<(String, String)> = printed
        .lines()
        .filter_map(|l| l.strip_prefix("tile "))
        .map(|l| {
            let mut parts = l.splitn(3, ": ");
            let _k = parts.next().unwrap();
            (
                parts.next().unwrap().to_string(),
                parts.next().unwrap().to_string(),
            )
        })
        .collect();
    assert_eq!(tiles.len(), 2, "{printed}");
    // The same seed through eval-controllers.
    let json = ok(&hrigym(&[
        "eval-controllers",
        "--task",
        "handover-r2h",
        "--controller",
        "oracle",
        "--controller",
        "reactive",
        "--episodes",
        "1",
        "--seed",
        "3",
        "--json",
    ]));
    let summaries: Vec<serde_json::Value> = serde_json::from_str(json.trim()).unwrap();
    for ((label, outcome), sum) in tiles.iter().zip(&summaries) {
        assert_eq!(label, sum["controller"].as_str().unwrap());
        let o = sum;
        let expected = if o["success_rate"] == 1.0 {
            format!(
                "success at {:.2} s",
                o["mean_execution_time"].as_f64().unwrap()
            )
        } else {
            let failure = [
                ("contact", "human contact"),
                ("drop", "drop"),
                ("timeout", "timeout"),
                ("diverged", "diverged"),
            ]
            .iter()
            .find(|(k, _)| o[*k] == 1.0)
            .map(|(_, v)| *v)
            .unwrap_or_else(|| panic!("one outcome: {o}"));
            format!("failure: {failure} at")
        };
        assert!(
            outcome.starts_with(&expected),
            "{label}: tile says '{outcome}', eval-controllers '{expected}'"
        );
    }
    // The seed tells the drivers apart (one succeeds, one touches the human).
    assert_ne!(tiles[0].1, tiles[1].1);
    // One tile per driver, side by side; the hold adds 1 s of frames.
    let (_, n_held, size) = probe_video(&held);
    assert_eq!(size, "320x120");
    compare(&bare, "0");
    let (_, n_bare, _) = probe_video(&bare);
    assert_eq!(n_held, n_bare + 10, "--hold 1 at 10 fps");
    // Each tile shows its own episode: the final frames differ between the tiles and neither is
    // blank.
    let rgb = last_frame(&held, 320, 120);
    let tile = |k: usize| -> Vec<u8> {
        (0..120)
            .flat_map(|y| {
                let at = (y * 320 + k * 160) * 3;
                rgb[at..at + 160 * 3].to_vec()
            })
            .collect()
    };
    let (a, b) = (tile(0), tile(1));
    let spread = |t: &[u8]| {
        t.iter().map(|&v| v as i32).max().unwrap() - t.iter().map(|&v| v as i32).min().unwrap()
    };
    assert!(spread(&a) > 100 && spread(&b) > 100);
    let differing = a
        .iter()
        .zip(&b)
        .filter(|(x, y)| x.abs_diff(**y) > 30)
        .count();
    assert!(
        differing > 500,
        "tiles differ in {differing} channel values"
    );
}

#[test]
fn driver_lists_are_checked_before_anything_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.mp4");
    let base = ["render", "--task", "handover-r2h", "--out", s(&out)];
    let with = |extra: &[&str]| {
        let mut a: Vec<&str> = base.to_vec();
        a.extend_from_slice(extra);
        hrigym(&a)
    };
    fails(
        &with(&["--controller", "oracle", "--controller", "reactive"]),
        &["2 drivers", "--compare"],
    );
    fails(
        &with(&["--compare", "--controller", "oracle"]),
        &["--compare needs 2 to 9 drivers", "got 1"],
    );
    fails(
        &with(&[
            "--compare",
            "--controller",
            "oracle",
            "--controller",
            "nope",
        ]),
        &["nope"],
    );
    fails(&with(&["--hold=-1"]), &["--hold must be in"]);
    let o = hrigym(&[
        "render",
        "--compare",
        "--controller",
        "oracle",
        "--controller",
        "reactive",
        "--out",
        s(&out),
    ]);
    fails(&o, &["--compare runs task episodes"]);
    assert!(!out.exists());
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        0,
        "nothing left"
    );
}
