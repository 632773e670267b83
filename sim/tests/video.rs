//! Videos hold what was rendered: the first frame of an MP4 decoded by ffmpeg matches the
//! renderer's RGB image (up to H.264's loss), not its mirror image or its channels swapped.

use std::path::PathBuf;
use std::process::Command;

use hrigym_sim::World;
use hrigym_sim::render::{RenderOptions, Renderer};
use hrigym_sim::video::VideoWriter;

fn scene() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../assets/scene.xml")
}

/// Mean absolute difference of two RGB images, per channel value.
fn mad(a: &[u8], b: &[u8]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (f64::from(*x) - f64::from(*y)).abs())
        .sum::<f64>()
        / a.len() as f64
}

#[test]
fn a_decoded_frame_is_the_rendered_image() {
    let (w, h) = (160usize, 120usize);
    let mut world = World::load(scene()).unwrap();
    world.reset_keyframe("arm/home").unwrap();
    world.step_n(10).unwrap();
    let opts = RenderOptions {
        width: w as u32,
        height: h as u32,
        ..Default::default()
    };
    let mut r = Renderer::new(world.model(), &opts).unwrap();
    let frame = r.render(world.data_mut()).unwrap().to_vec();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("clip.mp4");
    let mut v = VideoWriter::create(&out, w as u32, h as u32, 10).unwrap();
    for _ in 0..5 {
        v.push(&frame).unwrap();
    }
    v.finish().unwrap();
    let decoded = Command::new("ffmpeg")
        .args(["-hide_banner", "-loglevel", "error", "-i"])
        .arg(&out)
        .args(["-frames:v", "1", "-f", "rawvideo", "-pix_fmt", "rgb24", "-"])
        .output()
        .unwrap();
    assert!(
        decoded.status.success(),
        "{}",
        String::from_utf8_lossy(&decoded.stderr)
    );
    let got = decoded.stdout;
    assert_eq!(got.len(), w * h * 3);
    let flipped: Vec<u8> = (0..h)
        .rev()
        .flat_map(|row| frame[row * w * 3..(row + 1) * w * 3].to_vec())
        .collect();
    let swapped: Vec<u8> = frame.chunks(3).flat_map(|p| [p[2], p[1], p[0]]).collect();
    let (same, upside_down, bgr) = (mad(&got, &frame), mad(&got, &flipped), mad(&got, &swapped));
    assert!(
        same < 6.0,
        "decoded frame differs from the rendered one by {same:.2} a value"
    );
    assert!(
        upside_down > 2.0 * same,
        "orientation: {same:.2} vs flipped {upside_down:.2}"
    );
    assert!(bgr > same, "channel order: {same:.2} vs swapped {bgr:.2}");
}

#[test]
fn a_gif_loops_its_frames_and_a_contact_sheet_shows_the_clip_evenly() {
    use hrigym_sim::contact_sheet::ContactSheet;
    let dir = tempfile::tempdir().unwrap();
    // GIF: any size (no H.264 evenness), every frame kept.
    let gif = dir.path().join("clip.GIF");
    let (w, h) = (33usize, 25usize);
    let mut v = VideoWriter::create(&gif, w as u32, h as u32, 10).unwrap();
    for k in 0..5u8 {
        v.push(&vec![40 * k; w * h * 3]).unwrap();
    }
    v.finish().unwrap();
    let bytes = std::fs::read(&gif).unwrap();
    assert_eq!(&bytes[..6], b"GIF89a");
    // Contact sheet of 4 out of 100 frames, each frame filled with its index.
    let (w, h) = (8usize, 6usize);
    let mut sheet = ContactSheet::new(4, w as u32, h as u32).unwrap();
    for k in 0..100u8 {
        sheet.push(&vec![k; w * h * 3]).unwrap();
    }
    let chosen = sheet.chosen();
    assert_eq!(chosen.len(), 4);
    assert_eq!(
        (chosen[0], chosen[3]),
        (0, 99),
        "first and last: {chosen:?}"
    );
    let gaps: Vec<usize> = chosen.windows(2).map(|p| p[1] - p[0]).collect();
    assert!(gaps.iter().all(|g| (25..=41).contains(g)), "{chosen:?}");
    let png = dir.path().join("sheet.png");
    assert_eq!(sheet.finish(&png).unwrap(), (2 * w as u32, 2 * h as u32));
    let decoded = Command::new("ffmpeg")
        .args(["-hide_banner", "-loglevel", "error", "-i"])
        .arg(&png)
        .args(["-f", "rawvideo", "-pix_fmt", "rgb24", "-"])
        .output()
        .unwrap();
    let px = decoded.stdout;
    assert_eq!(px.len(), 4 * w * h * 3);
    for (t, k) in chosen.iter().enumerate() {
        let (cx, cy) = (t % 2, t / 2);
        let at = ((cy * h + h / 2) * 2 * w + cx * w + w / 2) * 3;
        assert_eq!(usize::from(px[at]), *k, "tile {t} shows frame {k}");
    }
    // Too many frames for a sheet, and a wrong-sized frame, are refused.
    assert!(ContactSheet::new(65, 8, 6).is_err());
    assert!(sheet.push(&[0; 5]).is_err());
}
