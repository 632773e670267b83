//! Headless rendering: a real image comes back, bad cameras and sizes are errors.

use std::path::PathBuf;

use hrigym_sim::render::{RenderOptions, Renderer};
use hrigym_sim::scene::load_model;

fn scene() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../assets/scene.xml")
}

#[test]
fn renders_a_nontrivial_image_from_every_camera() {
    let model = load_model(scene()).unwrap();
    let mut data = model.make_data();
    data.forward();
    for camera in ["front", "top", "side", "sensor", "handover_close"] {
        let opts = RenderOptions {
            width: 160,
            height: 120,
            camera: camera.into(),
            ..Default::default()
        };
        let mut r = Renderer::new(&model, &opts).unwrap();
        let rgb = r.render(&mut data).unwrap();
        assert_eq!(rgb.len(), 160 * 120 * 3);
        let mean = rgb.iter().map(|&v| f64::from(v)).sum::<f64>() / rgb.len() as f64;
        let var = rgb
            .iter()
            .map(|&v| (f64::from(v) - mean).powi(2))
            .sum::<f64>()
            / rgb.len() as f64;
        assert!(
            var.sqrt() > 10.0,
            "camera {camera}: image is nearly uniform (std {})",
            var.sqrt()
        );
    }
}

#[test]
fn unknown_camera_lists_valid_ones() {
    let model = load_model(scene()).unwrap();
    let opts = RenderOptions {
        camera: "nope".into(),
        ..Default::default()
    };
    let msg = Renderer::new(&model, &opts).unwrap_err().to_string();
    for name in ["nope", "front", "top", "side", "sensor"] {
        assert!(msg.contains(name), "{msg}");
    }
}

#[test]
fn oversized_image_is_rejected_before_gl() {
    let model = load_model(scene()).unwrap();
    let opts = RenderOptions {
        width: 4000,
        height: 3000,
        ..Default::default()
    };
    let msg = Renderer::new(&model, &opts).unwrap_err().to_string();
    assert!(msg.contains("4000x3000"), "{msg}");
}

#[test]
fn shadows_off_changes_the_model_only_visually() {
    let mut model = load_model(scene()).unwrap();
    let mass: f64 = model.body_mass().iter().sum();
    RenderOptions::default().apply_to_model(&mut model);
    assert_eq!(model.vis().quality.shadowsize, 0);
    assert!(model.mat_reflectance().iter().all(|&r| r == 0.0));
    assert_eq!(model.body_mass().iter().sum::<f64>(), mass);
}

#[test]
fn overlay_markers_appear_where_the_goal_projects() {
    use hrigym_sim::human::camera::SensorCamera;
    use hrigym_sim::overlay::{GoalMarker, Overlay};
    let model = load_model(scene()).unwrap();
    let mut data = model.make_data();
    data.forward();
    let (w, h) = (320u32, 240u32);
    let opts = RenderOptions {
        width: w,
        height: h,
        camera: "sensor".into(),
        ..Default::default()
    };
    let mut r = Renderer::new(&model, &opts).unwrap();
    let plain = r.render(&mut data).unwrap().to_vec();
    // A point above the table in front of the robot, in the sensor camera's view.
    let goal = [0.1, 0.05, 1.1];
    let overlay = Overlay {
        goals: vec![GoalMarker {
            pos: goal,
            probability: 1.0,
        }],
        text: Some("t 0.00 s, goal 0 p 1.00".into()),
        ..Default::default()
    };
    let drawn = r.render_overlay(&mut data, &overlay).unwrap().to_vec();
    let [px, py] = SensorCamera::from_data(&data, "sensor", w, h)
        .unwrap()
        .project(goal)
        .unwrap();
    let at = |img: &[u8], x: f64, y: f64| {
        let i = 3 * (y.round() as usize * w as usize + x.round() as usize);
        [img[i], img[i + 1], img[i + 2]]
    };
    let c = at(&drawn, px, py);
    assert!(
        c[0] > 150 && c[2] < 100 && c[0] > c[2] + 80,
        "an orange marker at the projected goal ({px:.0}, {py:.0}): {c:?}"
    );
    assert_ne!(at(&plain, px, py), c, "the plain frame has no marker there");
    // The sensor camera's pinhole model (SensorCamera::project, used for the keypoint
    // observations) agrees with MuJoCo's OpenGL projection: the marker's centroid is where the
    // model says.
    let (mut sx, mut sy, mut n) = (0.0, 0.0, 0.0);
    for y in 0..h as usize {
        for x in 0..w as usize {
            let i = 3 * (y * w as usize + x);
            let (d, q) = (&drawn[i..i + 3], &plain[i..i + 3]);
            let orange = d[0] > 150 && d[2] < 100 && d[0] > d[2] + 80;
            if orange && d != q && ((x as f64 - px).abs() < 30.0 && (y as f64 - py).abs() < 30.0) {
                sx += x as f64 + 0.5;
                sy += y as f64 + 0.5;
                n += 1.0;
            }
        }
    }
    assert!(n > 10.0, "marker pixels found: {n}");
    let (cx, cy) = (sx / n, sy / n);
    assert!(
        (cx - px).abs() < 1.5 && (cy - py).abs() < 1.5,
        "marker centroid ({cx:.1}, {cy:.1}) vs projection ({px:.1}, {py:.1})"
    );
    // Far from the marker (a corner), the frames agree up to the text label.
    assert_eq!(
        at(&plain, 5.0, (h - 5) as f64),
        at(&drawn, 5.0, (h - 5) as f64)
    );
    // Rendering plainly again removes the overlay.
    assert_eq!(r.render(&mut data).unwrap(), &plain[..]);
}

#[test]
fn a_render_thread_gives_the_callers_image_to_every_thread() {
    use hrigym_sim::World;
    use hrigym_sim::render_thread::RenderThread;
    let mut world = World::load(scene()).unwrap();
    world.reset_keyframe("arm/home").unwrap();
    world.step_n(20).unwrap();
    let opts = RenderOptions {
        width: 96,
        height: 72,
        ..Default::default()
    };
    let here = Renderer::new(world.model(), &opts)
        .unwrap()
        .render(world.data_mut())
        .unwrap()
        .to_vec();
    let worker = RenderThread::spawn(world.model().clone(), opts.clone()).unwrap();
    assert_eq!(worker.render(world.data(), None).unwrap(), here);
    // Several threads, one context: each gets the same frame.
    std::thread::scope(|s| {
        let handles: Vec<_> = (0..3)
            .map(|_| s.spawn(|| worker.render(world.data(), None).unwrap()))
            .collect();
        for h in handles {
            assert_eq!(h.join().unwrap(), here);
        }
    });
    // A bad camera is refused by spawn itself.
    let bad = RenderOptions {
        camera: "nope".into(),
        ..opts
    };
    let e = RenderThread::spawn(world.model().clone(), bad).unwrap_err();
    assert!(e.to_string().contains("nope"), "{e}");
}

#[test]
fn a_tiled_frame_is_each_cameras_labelled_render() {
    use hrigym_sim::overlay::Overlay;
    use hrigym_sim::tiles::{TiledRenderer, grid};
    assert_eq!(
        [1, 2, 3, 4, 5, 9].map(grid),
        [(1, 1), (2, 1), (3, 1), (2, 2), (3, 2), (3, 3)]
    );
    let model = load_model(scene()).unwrap();
    let mut data = model.make_data();
    data.forward();
    let (w, h) = (96usize, 72usize);
    let opts = RenderOptions {
        width: w as u32,
        height: h as u32,
        ..Default::default()
    };
    let cams: Vec<String> = ["front", "handover_close", "sensor", "top"]
        .map(String::from)
        .to_vec();
    let mut tiled = TiledRenderer::new(&model, &opts, &cams).unwrap();
    assert_eq!(
        (tiled.width(), tiled.height()),
        (2 * w as u32, 2 * h as u32)
    );
    let frame = tiled
        .render(&mut data, &Overlay::default())
        .unwrap()
        .to_vec();
    assert_eq!(frame.len(), 4 * w * h * 3);
    let tile = |k: usize| -> Vec<u8> {
        let (cx, cy) = (k % 2, k / 2);
        (0..h)
            .flat_map(|y| {
                let at = ((cy * h + y) * 2 * w + cx * w) * 3;
                frame[at..at + w * 3].to_vec()
            })
            .collect()
    };
    for (k, cam) in cams.iter().enumerate() {
        let mut single = Renderer::new(
            &model,
            &RenderOptions {
                camera: cam.clone(),
                ..opts.clone()
            },
        )
        .unwrap();
        let labelled = Overlay {
            text: Some(cam.clone()),
            ..Default::default()
        };
        let want = single
            .render_overlay(&mut data, &labelled)
            .unwrap()
            .to_vec();
        assert!(
            tile(k) == want,
            "tile {k} is not camera {cam} with its label"
        );
        // The label is drawn: the same camera without it differs.
        let bare = single.render(&mut data).unwrap().to_vec();
        assert!(bare != want, "camera {cam}: its label left no mark");
    }
    assert!(TiledRenderer::new(&model, &opts, &[]).is_err());
    let err = TiledRenderer::new(&model, &opts, &["front".into(), "front".into()])
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("named twice"), "{err}");
}

/// Pixels of `img` (RGB, `w` wide) inside the box `[x0, x1) x [y0, y1)` whose colour is close
/// to `rgb` (each channel within 60) and that differ from `plain`.
fn near_colour(
    img: &[u8],
    plain: &[u8],
    w: usize,
    (x0, x1, y0, y1): (usize, usize, usize, usize),
    rgb: [f32; 3],
) -> usize {
    let mut n = 0;
    for y in y0..y1 {
        for x in x0..x1 {
            let i = 3 * (y * w + x);
            let close = (0..3).all(|c| (f32::from(img[i + c]) - 255.0 * rgb[c]).abs() < 60.0);
            if close && img[i..i + 3] != plain[i..i + 3] {
                n += 1;
            }
        }
    }
    n
}

#[test]
fn the_legend_names_each_mark_present_in_its_colour_in_the_lower_left() {
    use hrigym_sim::overlay::{GoalMarker, Overlay};
    let model = load_model(scene()).unwrap();
    let mut data = model.make_data();
    data.forward();
    let (w, h) = (320usize, 240usize);
    let mut r = Renderer::new(
        &model,
        &RenderOptions {
            width: w as u32,
            height: h as u32,
            camera: "front".into(),
            ..Default::default()
        },
    )
    .unwrap();
    let marks = Overlay {
        truth_goal: Some([0.5, 0.0, 2.5]),
        goals: vec![GoalMarker {
            pos: [0.5, 0.1, 2.5],
            probability: 0.6,
        }],
        path: vec![[0.5, 0.0, 2.4], [0.5, 0.05, 2.45]],
        ..Default::default()
    };
    let entries = marks.legend_entries();
    let labels: Vec<&str> = entries.iter().map(|e| e.label).collect();
    assert_eq!(
        labels,
        [
            "true goal",
            "predicted goals (size: probability)",
            "forecast path"
        ]
    );
    let without = r.render_overlay(&mut data, &marks).unwrap().to_vec();
    let with = r
        .render_overlay(
            &mut data,
            &Overlay {
                legend: true,
                status: Some("t 1.00 s".into()),
                ..marks.clone()
            },
        )
        .unwrap()
        .to_vec();
    if let Ok(dir) = std::env::var("HRIGYM_KEEP_FRAMES") {
        let p = std::path::Path::new(&dir).join("legend.png");
        hrigym_sim::video::write_png(&p, w as u32, h as u32, &with).unwrap();
    }
    // One swatch a line, bottom-up from 12 px above the lower edge, 12 px from the left.
    let n = entries.len();
    for (k, e) in entries.iter().enumerate() {
        let cy = h - 12 - (n - 1 - k) * 18;
        let rgb = [e.rgba[0], e.rgba[1], e.rgba[2]];
        let found = near_colour(&with, &without, w, (6, 18, cy - 6, cy + 6), rgb);
        assert!(found >= 10, "{}: {found} swatch pixels at y {cy}", e.label);
        // And nowhere else in that column band is that swatch drawn without the legend.
        assert_eq!(
            near_colour(&without, &with, w, (6, 18, cy - 6, cy + 6), rgb),
            0
        );
    }
    // The labels: text pixels right of the swatches, and nothing changes in the upper right.
    let text = near_colour(&with, &without, w, (22, 200, h - 60, h), [1.0, 1.0, 1.0]);
    assert!(text > 50, "legend label pixels: {text}");
    let corner = |img: &[u8]| {
        (0..40)
            .flat_map(|y| (w - 60..w).map(move |x| 3 * (y * w + x)))
            .map(|i| img[i..i + 3].to_vec())
            .collect::<Vec<_>>()
    };
    assert_eq!(corner(&with), corner(&without));
    // No marks, no legend: an overlay of text only draws no swatch.
    assert!(
        Overlay {
            legend: true,
            ..Default::default()
        }
        .legend_entries()
        .is_empty()
    );
}
