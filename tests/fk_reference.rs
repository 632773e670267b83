//! Forward kinematics of the project's own robot models against the reference models
//! (MuJoCo Menagerie's Wonik Allegro right hand and KUKA iiwa 14 in `../shared/reference-models`,
//! or `$HRIGYM_REFERENCE_MODELS`): fingertips in the palm frame and the flange pose in the base
//! frame, over random joint configurations, both for the standalone files and as mounted in the
//! scene. Fails, naming the folder, where the reference models are absent.

use std::path::PathBuf;

use hrigym_sim::mujoco_rs::prelude::*;
use hrigym_sim::scene::load_model;
use rand::{Rng, SeedableRng};

const CONFIGS: usize = 200;
/// Fingertip points on each tip's axis beyond the reference's tip body frame: 26.7 mm (fingers),
/// 42.3 mm (thumb).
const TIPS: [(&str, f64); 4] = [
    ("ff_tip", 0.0267),
    ("mf_tip", 0.0267),
    ("rf_tip", 0.0267),
    ("th_tip", 0.0423),
];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The reference models' folder; missing models fail the test (the checkout's `../shared`, or
/// `HRIGYM_REFERENCE_MODELS`), since a comparison that does not run must not pass.
fn reference_dir() -> PathBuf {
    let dir = std::env::var_os("HRIGYM_REFERENCE_MODELS")
        .map(PathBuf::from)
        .unwrap_or_else(|| root().join("../shared/reference-models"));
    assert!(
        dir.join("wonik_allegro/right_hand.xml").is_file()
            && dir.join("kuka_iiwa_14/iiwa14.xml").is_file(),
        "reference models not found at {} (put ../shared beside the checkout or set \
         HRIGYM_REFERENCE_MODELS): the FK comparison cannot run",
        dir.display()
    );
    dir
}

type Mat = [f64; 9];

fn mat_t_vec(m: &Mat, v: [f64; 3]) -> [f64; 3] {
    [
        m[0] * v[0] + m[3] * v[1] + m[6] * v[2],
        m[1] * v[0] + m[4] * v[1] + m[7] * v[2],
        m[2] * v[0] + m[5] * v[1] + m[8] * v[2],
    ]
}

fn mat_vec(m: &Mat, v: [f64; 3]) -> [f64; 3] {
    [
        m[0] * v[0] + m[1] * v[1] + m[2] * v[2],
        m[3] * v[0] + m[4] * v[1] + m[5] * v[2],
        m[6] * v[0] + m[7] * v[1] + m[8] * v[2],
    ]
}

fn mat_t_mat(a: &Mat, b: &Mat) -> Mat {
    let mut r = [0.0; 9];
    for i in 0..3 {
        for j in 0..3 {
            r[3 * i + j] = (0..3).map(|k| a[3 * k + i] * b[3 * k + j]).sum();
        }
    }
    r
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn norm(a: [f64; 3]) -> f64 {
    a.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// Angle (degrees) of the rotation between two frames.
fn angle_between(a: &Mat, b: &Mat) -> f64 {
    let d = mat_t_mat(a, b);
    ((d[0] + d[4] + d[8] - 1.0) / 2.0)
        .clamp(-1.0, 1.0)
        .acos()
        .to_degrees()
}

/// A point given in a body's frame, expressed in another body's frame.
fn in_frame(data: &MjData<&MjModel>, frame_body: usize, body: usize, offset: [f64; 3]) -> [f64; 3] {
    let (xpos, xmat) = (data.xpos(), data.xmat());
    let p = mat_vec(&xmat[body], offset);
    let world = [
        xpos[body][0] + p[0],
        xpos[body][1] + p[1],
        xpos[body][2] + p[2],
    ];
    mat_t_vec(&xmat[frame_body], sub(world, xpos[frame_body]))
}

fn site_in_frame(data: &MjData<&MjModel>, frame_body: usize, site: usize) -> [f64; 3] {
    let (xpos, xmat) = (data.xpos(), data.xmat());
    mat_t_vec(
        &xmat[frame_body],
        sub(data.site_xpos()[site], xpos[frame_body]),
    )
}

fn id(model: &MjModel, kind: MjtObjBase, name: &str) -> usize {
    model
        .name_to_id(kind, name)
        .unwrap_or_else(|| panic!("model has no {kind:?} '{name}'"))
}

/// Sets every joint of `reference` to a random value in its range and the same-named joint (with
/// `prefix`) of `mine` to the same value.
fn random_pose(
    rng: &mut impl Rng,
    reference: &MjModel,
    rd: &mut MjData<&MjModel>,
    mine: &MjModel,
    md: &mut MjData<&MjModel>,
    prefix: &str,
) {
    for j in 0..reference.ffi().njnt as usize {
        let [lo, hi] = reference.jnt_range()[j];
        let q = rng.random_range(lo..=hi);
        let name = reference
            .id_to_name(MjtObjBase::mjOBJ_JOINT, j)
            .expect("named joint");
        let mj = id(mine, MjtObjBase::mjOBJ_JOINT, &format!("{prefix}{name}"));
        rd.qpos_mut()[reference.jnt_qposadr()[j] as usize] = q;
        md.qpos_mut()[mine.jnt_qposadr()[mj] as usize] = q;
    }
    rd.kinematics();
    md.kinematics();
}

fn compare_hand(mine_path: PathBuf, prefix: &str) {
    let dir = reference_dir();
    let reference =
        load_model(dir.join("wonik_allegro/right_hand.xml")).expect("reference hand loads");
    let mine = load_model(&mine_path).expect("hrigym hand loads");
    let (mut rd, mut md) = (reference.make_data(), mine.make_data());
    let r_palm = id(&reference, MjtObjBase::mjOBJ_BODY, "palm");
    let m_palm = id(&mine, MjtObjBase::mjOBJ_BODY, &format!("{prefix}palm"));
    let mut rng = rand::rngs::StdRng::seed_from_u64(7);
    let mut worst: f64 = 0.0;
    for _ in 0..CONFIGS {
        random_pose(&mut rng, &reference, &mut rd, &mine, &mut md, prefix);
        for (tip, along) in TIPS {
            let expected = in_frame(
                &rd,
                r_palm,
                id(&reference, MjtObjBase::mjOBJ_BODY, tip),
                [0.0, 0.0, along],
            );
            let got = site_in_frame(
                &md,
                m_palm,
                id(&mine, MjtObjBase::mjOBJ_SITE, &format!("{prefix}{tip}")),
            );
            worst = worst.max(norm(sub(expected, got)));
        }
    }
    eprintln!(
        "{}: worst fingertip error {:.6} mm over {CONFIGS} poses",
        mine_path.display(),
        worst * 1e3
    );
    assert!(worst < 1e-3, "fingertip error {worst} m exceeds 1 mm");
}

fn compare_arm(mine_path: PathBuf, prefix: &str) {
    let dir = reference_dir();
    let reference = load_model(dir.join("kuka_iiwa_14/iiwa14.xml")).expect("reference arm loads");
    let mine = load_model(&mine_path).expect("hrigym arm loads");
    let (mut rd, mut md) = (reference.make_data(), mine.make_data());
    let r_base = id(&reference, MjtObjBase::mjOBJ_BODY, "base");
    let m_base = id(&mine, MjtObjBase::mjOBJ_BODY, &format!("{prefix}base"));
    let r_site = id(&reference, MjtObjBase::mjOBJ_SITE, "attachment_site");
    let m_site = id(
        &mine,
        MjtObjBase::mjOBJ_SITE,
        &format!("{prefix}attachment_site"),
    );
    let mut rng = rand::rngs::StdRng::seed_from_u64(11);
    let (mut worst_pos, mut worst_ang): (f64, f64) = (0.0, 0.0);
    for _ in 0..CONFIGS {
        random_pose(&mut rng, &reference, &mut rd, &mine, &mut md, prefix);
        let dp = sub(
            site_in_frame(&rd, r_base, r_site),
            site_in_frame(&md, m_base, m_site),
        );
        worst_pos = worst_pos.max(norm(dp));
        let r_rel = mat_t_mat(&rd.xmat()[r_base], &rd.site_xmat()[r_site]);
        let m_rel = mat_t_mat(&md.xmat()[m_base], &md.site_xmat()[m_site]);
        worst_ang = worst_ang.max(angle_between(&r_rel, &m_rel));
    }
    eprintln!(
        "{}: worst flange error {:.6} mm, {:.6} deg over {CONFIGS} poses",
        mine_path.display(),
        worst_pos * 1e3,
        worst_ang
    );
    assert!(
        worst_pos < 1e-3,
        "flange position error {worst_pos} m exceeds 1 mm"
    );
    assert!(
        worst_ang < 0.5,
        "flange orientation error {worst_ang} deg exceeds 0.5 deg"
    );
}

#[test]
fn allegro_fingertips_match_reference() {
    compare_hand(root().join("assets/allegro_right.xml"), "");
}

#[test]
fn mounted_allegro_fingertips_match_reference() {
    compare_hand(root().join("assets/scene.xml"), "hand/");
}

#[test]
fn iiwa_flange_matches_reference() {
    compare_arm(root().join("assets/iiwa14.xml"), "");
}

#[test]
fn mounted_iiwa_flange_matches_reference() {
    compare_arm(root().join("assets/scene.xml"), "arm/");
}

#[test]
fn hand_sits_flush_on_the_flange() {
    // The palm's wrist face (palm frame z = -0.095) lies on the flange, fingers along the flange axis.
    let model = load_model(root().join("assets/scene.xml")).expect("scene loads");
    let mut data = model.make_data();
    data.kinematics();
    let flange = id(&model, MjtObjBase::mjOBJ_SITE, "arm/attachment_site");
    let palm = id(&model, MjtObjBase::mjOBJ_BODY, "hand/palm");
    let face_world = {
        let p = mat_vec(&data.xmat()[palm], [0.0, 0.0, -0.095]);
        [
            data.xpos()[palm][0] + p[0],
            data.xpos()[palm][1] + p[1],
            data.xpos()[palm][2] + p[2],
        ]
    };
    let gap = norm(sub(face_world, data.site_xpos()[flange]));
    assert!(gap < 1e-9, "palm wrist face is {gap} m from the flange");
    let fm = data.site_xmat()[flange];
    let pm = data.xmat()[palm];
    let (flange_z, palm_z) = ([fm[2], fm[5], fm[8]], [pm[2], pm[5], pm[8]]);
    let dot: f64 = flange_z.iter().zip(palm_z).map(|(a, b)| a * b).sum();
    assert!(
        (dot - 1.0).abs() < 1e-9,
        "fingers do not point along the flange axis (cos = {dot})"
    );
}
