//! End to end: `hrigym render` writes an H.264 MP4 that ffprobe decodes with the right frame
//! count; bad input fails with a clear message and leaves nothing behind.

mod common;
use common::probe_video;

use std::path::Path;
use std::process::Command;

fn hrigym() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_hrigym"));
    c.current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

#[test]
fn render_writes_a_decodable_h264_mp4() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("clip.mp4");
    let status = hrigym()
        .args([
            "render",
            "--scene",
            "assets/scene.xml",
            "--camera",
            "side",
            "--seconds",
            "1",
            "--fps",
            "20",
        ])
        .args(["--width", "320", "--height", "240", "--out"])
        .arg(&out)
        .status()
        .unwrap();
    assert!(status.success());
    let (codec, frames, size) = probe_video(&out);
    assert_eq!(codec, "h264");
    assert_eq!(frames, 20);
    assert_eq!(size, "320x240");
    // Only the video is left in the folder (no temporary file).
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    // An existing file is refused and left as it was; --force replaces it.
    let precious = dir.path().join("precious.txt");
    std::fs::write(&precious, "mine").unwrap();
    let again = |force: bool| {
        let mut c = hrigym();
        c.args(["render", "--seconds", "0.2", "--fps", "10", "--width", "64"])
            .args(["--height", "48", "--out"])
            .arg(&precious);
        if force {
            c.arg("--force");
        }
        c.output().unwrap()
    };
    let refused = again(false);
    assert!(!refused.status.success());
    let err = String::from_utf8_lossy(&refused.stderr);
    assert!(err.contains("exists") && err.contains("--force"), "{err}");
    assert_eq!(std::fs::read_to_string(&precious).unwrap(), "mine");
    assert!(again(true).status.success());
    assert_eq!(probe_video(&precious).1, 2);
}

fn fails_with(args: &[&str], needle: &str) {
    let out = hrigym().args(args).output().unwrap();
    assert!(!out.status.success(), "{args:?} succeeded");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(needle),
        "{args:?}: stderr lacks '{needle}': {err}"
    );
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
}

#[test]
fn unknown_camera_lists_the_valid_ones() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.mp4");
    fails_with(
        &[
            "render",
            "--camera",
            "fisheye",
            "--out",
            out.to_str().unwrap(),
        ],
        "front, top, side, sensor",
    );
    assert!(!out.exists());
}

#[test]
fn unwritable_output_is_reported_before_rendering() {
    fails_with(
        &["render", "--out", "/no/such/folder/x.mp4"],
        "/no/such/folder",
    );
}

#[test]
fn missing_and_malformed_scenes_name_the_file() {
    fails_with(
        &[
            "render",
            "--scene",
            "/no/such.xml",
            "--out",
            "/tmp/hrigym-never.mp4",
        ],
        "/no/such.xml",
    );
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.xml");
    std::fs::write(
        &bad,
        "<mujoco><worldbody><geom size='x'/></worldbody></mujoco>",
    )
    .unwrap();
    let out = dir.path().join("x.mp4");
    fails_with(
        &[
            "render",
            "--scene",
            bad.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        "bad.xml",
    );
    assert!(!out.exists());
}

#[test]
fn a_policy_episode_with_overlays_renders_every_frame() {
    let dir = tempfile::tempdir().unwrap();
    let (plain, drawn) = (dir.path().join("plain.mp4"), dir.path().join("overlay.mp4"));
    let mut lines = Vec::new();
    for (out, overlay) in [(&plain, false), (&drawn, true)] {
        let mut c = hrigym();
        c.args([
            "render",
            "--task",
            "handover-h2r",
            "--controller",
            "kalman-ca",
            "--seed",
            "2",
            "--camera",
            "side",
            "--fps",
            "10",
            "--width",
            "160",
            "--height",
            "120",
            "--out",
        ])
        .arg(out);
        if overlay {
            c.arg("--overlay");
        }
        let o = c.output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        lines.push(String::from_utf8_lossy(&o.stdout).into_owned());
    }
    // The overlay changes the pictures, not the episode.
    let outcome = |l: &str| l.split("seed 2: ").nth(1).unwrap().to_string();
    assert_eq!(outcome(&lines[0]), outcome(&lines[1]), "{lines:?}");
    let (_, n_plain, _) = probe_video(&plain);
    let (_, n_drawn, size) = probe_video(&drawn);
    assert_eq!((n_plain, size.as_str()), (n_drawn, "160x120"));
    assert_ne!(
        std::fs::read(&plain).unwrap(),
        std::fs::read(&drawn).unwrap()
    );
}

#[test]
fn the_cli_finds_its_scene_from_any_folder() {
    let dir = tempfile::tempdir().unwrap();
    let run = |args: &[&str]| {
        let o = Command::new(env!("CARGO_BIN_EXE_hrigym"))
            .current_dir(dir.path())
            .args(args)
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    };
    run(&[
        "eval-controllers",
        "--task",
        "handover-r2h",
        "--episodes",
        "1",
    ]);
    run(&[
        "render",
        "--seconds",
        "0.1",
        "--width",
        "64",
        "--height",
        "48",
        "--out",
        "a.mp4",
    ]);
    run(&[
        "data",
        "generate",
        "--kind",
        "walk",
        "--participants",
        "2",
        "--per-goal",
        "1",
        "--out",
        "w",
    ]);
    assert!(dir.path().join("a.mp4").is_file() && dir.path().join("w/manifest.csv").is_file());
}

#[test]
fn a_video_of_no_frames_is_refused_and_nothing_is_left() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("none.mp4");
    let o = hrigym()
        .args(["render", "--seconds", "1e-9", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("no frames"), "{err}");
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        0,
        "nothing left"
    );
}

/// Starts a long render into `dir/long.mp4` and waits until its partial file exists.
fn start_long_render(dir: &Path) -> std::process::Child {
    let child = hrigym()
        .args([
            "render",
            "--seconds",
            "120",
            "--width",
            "64",
            "--height",
            "48",
            "--out",
        ])
        .arg(dir.join("long.mp4"))
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = std::time::Instant::now();
    while !std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .any(|e| e.file_name().to_string_lossy().contains(".partial-"))
    {
        assert!(t0.elapsed().as_secs() < 60, "no partial file appeared");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    std::thread::sleep(std::time::Duration::from_millis(300));
    child
}

fn signal(child: &std::process::Child, sig: &str) {
    let ok = Command::new("kill")
        .args([sig, &child.id().to_string()])
        .status()
        .unwrap();
    assert!(ok.success());
}

#[test]
fn ctrl_c_and_sigterm_clean_up_and_a_killed_render_is_swept_by_the_next() {
    let dir = tempfile::tempdir().unwrap();
    let mut child = start_long_render(dir.path());
    signal(&child, "-INT");
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130), "{status:?}");
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        0,
        "Ctrl-C left litter"
    );
    // SIGTERM (a scheduler's stop, `timeout`) cleans up the same way.
    let mut child = start_long_render(dir.path());
    signal(&child, "-TERM");
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130), "{status:?}");
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        0,
        "SIGTERM left litter"
    );

    let mut child = start_long_render(dir.path());
    signal(&child, "-KILL");
    child.wait().unwrap();
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        1,
        "kill -9 leaves the partial"
    );
    let o = hrigym()
        .args([
            "render",
            "--seconds",
            "0.2",
            "--width",
            "64",
            "--height",
            "48",
            "--out",
        ])
        .arg(dir.path().join("long.mp4"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("no longer runs"), "the sweep says so: {err}");
    let names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["long.mp4"]);
}
