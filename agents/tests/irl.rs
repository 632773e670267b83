//! MEDIRL / SMEIRL building blocks: soft value iteration against a closed form, the MaxEnt
//! gradient against finite differences, recovery of a planted reward, goal inference symmetry
//! and convergence, the gaze prior, SMEIRL's objective gradient.

use std::sync::Arc;

use hrigym_agents::irl::demos::Demos;
use hrigym_agents::irl::features::{FeatureConfig, FeatureSet, Features};
use hrigym_agents::irl::gaze_prior::{GazeCalibration, GazePrior, GazePriorConfig};
use hrigym_agents::irl::grid::{Grid, STAY};
use hrigym_agents::irl::medirl::{
    MedirlConfig, Problem, RewardForm, RewardNet, goal_gradient, medirl_step,
};
use hrigym_agents::irl::model::GoalModel;
use hrigym_agents::irl::predictor::{ForecastGoals, InferenceConfig, IrlPredictor};
use hrigym_agents::irl::smeirl::{Smeirl, SmeirlConfig, SmeirlData, proposal_log_q, sample_paths};
use hrigym_agents::irl::soft_vi::{
    SoftViConfig, log_policy, path_log_likelihood, soft_value_iteration,
};
use hrigym_agents::nn::adam::Adam;
use hrigym_agents::predict::Predictor;
use hrigym_agents::trial::{GazeObs, Trial};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn tight() -> SoftViConfig {
    SoftViConfig {
        tolerance: 1e-13,
        visit_tolerance: 1e-14,
        max_sweeps: 100_000,
        max_visit_steps: 100_000,
        ..Default::default()
    }
}

#[test]
fn soft_value_iteration_matches_the_closed_form_on_a_three_state_chain() {
    // Cells 0 - 1 - 2 in a row, goal 2; moves left, stay, right where they exist.
    let grid = Grid::new([0.0; 3], 1.0, [3, 1, 1]).unwrap();
    let r = [-3.4, -4.1, 0.0];
    let sol = soft_value_iteration(&grid, 2, &r, &tight()).unwrap();
    // With z = exp(V), a = exp(r): z0 = a0 (z0 + z1), z1 = a1 (z0 + z1 + 1).
    let (a0, a1) = (r[0].exp(), r[1].exp());
    let z1 = a1 / ((1.0 - a1) - a1 * a0 / (1.0 - a0));
    let z0 = a0 * z1 / (1.0 - a0);
    assert!(
        (sol.v[0] - z0.ln()).abs() < 1e-10,
        "{} vs {}",
        sol.v[0],
        z0.ln()
    );
    assert!(
        (sol.v[1] - z1.ln()).abs() < 1e-10,
        "{} vs {}",
        sol.v[1],
        z1.ln()
    );
    assert_eq!(sol.v[2], 0.0);
    // The policy sums to one and pi(right | 1) = a1 / z1 (z at the goal is 1).
    let lp = log_policy(&grid, 2, &r, &sol.v, 1.0);
    for row in &lp[..2] {
        let s: f64 = row.iter().map(|l| l.exp()).sum();
        assert!((s - 1.0).abs() < 1e-10);
    }
    let right = grid.action_between(1, 2).unwrap();
    assert!((lp[1][right].exp() - a1 / z1).abs() < 1e-10);
    // A discounted chain: V1 = log(e^(r1 + g V0) + e^(r1 + g V1) + e^(r1)) holds at the fixed point.
    let cfg = SoftViConfig {
        gamma: 0.9,
        ..tight()
    };
    let r = [0.5, -0.2, 0.0];
    let v = soft_value_iteration(&grid, 2, &r, &cfg).unwrap().v;
    let rhs = ((r[1] + 0.9 * v[0]).exp() + (r[1] + 0.9 * v[1]).exp() + r[1].exp()).ln();
    assert!((v[1] - rhs).abs() < 1e-10);
    // A reward at or above -ln 27 with gamma = 1 is refused, naming the cell.
    let err = soft_value_iteration(&grid, 2, &[-1.0, -4.0, 0.0], &tight()).unwrap_err();
    assert!(err.to_string().contains("cell 0"), "{err}");
}

/// A tiny grid, its goal, demonstrations and a reward.
fn tiny() -> (Grid, usize, Vec<Vec<usize>>, Vec<f64>) {
    let grid = Grid::new([0.0; 3], 1.0, [4, 3, 1]).unwrap();
    let goal = grid.index([3, 2, 0]);
    let paths = vec![
        vec![
            grid.index([0, 0, 0]),
            grid.index([1, 1, 0]),
            grid.index([2, 2, 0]),
            goal,
        ],
        vec![
            grid.index([0, 1, 0]),
            grid.index([1, 1, 0]),
            grid.index([2, 1, 0]),
            grid.index([3, 1, 0]),
            goal,
        ],
        vec![grid.index([1, 0, 0]), grid.index([2, 1, 0]), goal],
    ];
    let reward: Vec<f64> = (0..grid.len())
        .map(|s| -3.5 - 0.37 * ((s * 7) % 5) as f64)
        .collect();
    (grid, goal, paths, reward)
}

fn log_lik(grid: &Grid, goal: usize, r: &[f64], paths: &[Vec<usize>], vi: &SoftViConfig) -> f64 {
    let v = soft_value_iteration(grid, goal, r, vi).unwrap().v;
    let lp = log_policy(grid, goal, r, &v, vi.gamma);
    paths
        .iter()
        .map(|p| path_log_likelihood(grid, &lp, p))
        .sum()
}

#[test]
fn the_maxent_gradient_matches_finite_differences_of_the_log_likelihood() {
    let (grid, goal, paths, reward) = tiny();
    // gamma = 1 (the capped reward's MDP) and gamma = 0.9 with rewards of both signs (the free
    // reward's): the discounted forward pass from gamma p0 + (1 - gamma) mu_D is exact at both.
    let shifted: Vec<f64> = reward.iter().map(|r| r + 3.9).collect();
    for (gamma, reward) in [(1.0, reward), (0.9, shifted)] {
        let vi = SoftViConfig { gamma, ..tight() };
        let (grad, nll, _) = goal_gradient(&grid, goal, &reward, &paths, &vi).unwrap();
        assert!((nll + log_lik(&grid, goal, &reward, &paths, &vi)).abs() < 1e-9);
        let h = 1e-5;
        let mut worst = 0.0f64;
        for s in 0..grid.len() {
            if s == goal {
                assert_eq!(grad[s], 0.0);
                continue;
            }
            let mut up = reward.clone();
            up[s] += h;
            let mut down = reward.clone();
            down[s] -= h;
            let fd = (log_lik(&grid, goal, &up, &paths, &vi)
                - log_lik(&grid, goal, &down, &paths, &vi))
                / (2.0 * h);
            worst = worst.max((fd - grad[s]).abs());
            assert!(
                (fd - grad[s]).abs() < 1e-5 * (1.0 + fd.abs()),
                "gamma {gamma}, cell {s}: finite difference {fd}, gradient {}",
                grad[s]
            );
        }
        eprintln!("gamma {gamma}: largest |finite difference - gradient| = {worst:.2e}");
    }
}

/// Samples a path from `log_pi` starting at `s` until `goal`.
fn sample_path(
    grid: &Grid,
    lp: &[[f64; 27]],
    goal: usize,
    mut s: usize,
    rng: &mut ChaCha8Rng,
) -> Vec<usize> {
    let mut path = vec![s];
    while s != goal && path.len() < 500 {
        let mut u: f64 = rng.random();
        let mut a = STAY;
        for (k, l) in lp[s].iter().enumerate() {
            u -= l.exp();
            if u <= 0.0 {
                a = k;
                break;
            }
        }
        s = grid.next(s, a).unwrap_or(s);
        // Stays are kept: they are moves of the MaxEnt policy like any other.
        path.push(s);
    }
    path
}

#[test]
fn medirl_recovers_a_planted_reward() {
    const ITERS: usize = 500;
    const DEMOS: usize = 1500;
    hrigym_agents::init_torch(None);
    // A 9 x 9 room with a costly bump in the middle; the goal in a corner.
    let grid = Grid::new([0.0; 3], 1.0, [9, 9, 1]).unwrap();
    let goal = grid.index([8, 8, 0]);
    // The study's four features (distance, speed, acceleration, jerk), here a coordinate and
    // the bump; learned by the study's free reward at the default discount. The planted cost
    // exceeds ln 27 a move, so the demonstrations head for the goal instead of wandering.
    let feats: Vec<[f64; 4]> = (0..grid.len())
        .map(|s| {
            let c = grid.coords(s);
            let bump = (-(((c[0] as f64 - 4.0).powi(2) + (c[1] as f64 - 4.0).powi(2)) / 4.0)).exp();
            [c[0] as f64 / 8.0, 0.0, bump, 0.0]
        })
        .collect();
    let truth: Vec<f64> = feats
        .iter()
        .map(|f| -(27f64.ln() + 0.3 + 4.0 * f[2] + 1.0 * f[0]))
        .collect();
    let cfg = MedirlConfig::default();
    assert_eq!(cfg.reward, RewardForm::Free);
    let vi = cfg.soft_vi.clone();
    assert!(vi.gamma < 1.0);
    let v = soft_value_iteration(&grid, goal, &truth, &vi).unwrap().v;
    let lp = log_policy(&grid, goal, &truth, &v, vi.gamma);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let paths: Vec<Vec<usize>> = (0..DEMOS)
        .map(|_| {
            let start = rng.random_range(0..grid.len() - 1);
            sample_path(&grid, &lp, goal, start, &mut rng)
        })
        .collect();
    let net = RewardNet::new(&cfg, 4, 0);
    let params = net.parameters();
    let mut opt = Adam::new(&params, cfg.adam.clone());
    let flat: Vec<f32> = feats.iter().flatten().map(|v| *v as f32).collect();
    let inputs = tch::Tensor::from_slice(&flat).view([-1, 4]);
    let all_paths = vec![paths];
    let problem = Problem {
        grid: &grid,
        goal_cells: &[goal],
        paths: &all_paths,
    };
    let (_, truth_nll, _) = goal_gradient(&grid, goal, &truth, &all_paths[0], &vi).unwrap();
    let truth_nll = truth_nll / DEMOS as f64;
    let first = medirl_step(&net, &params, &mut opt, problem, &inputs, &vi).unwrap();
    let mut last = first.clone();
    for _ in 0..ITERS {
        last = medirl_step(&net, &params, &mut opt, problem, &inputs, &vi).unwrap();
    }
    assert!(last.nll < first.nll, "NLL {} -> {}", first.nll, last.nll);
    // Trained to within 2 % of the planted reward's own likelihood.
    assert!(
        last.nll < 1.02 * truth_nll,
        "NLL {} vs the truth's {truth_nll}",
        last.nll
    );
    let learned: Vec<f64> =
        Vec::<f64>::try_from(tch::no_grad(|| net.forward(&inputs)).to_kind(tch::Kind::Double))
            .unwrap();
    let cells: Vec<usize> = (0..grid.len()).filter(|&s| s != goal).collect();
    let mean = |v: &[f64]| cells.iter().map(|&s| v[s]).sum::<f64>() / cells.len() as f64;
    let (ml, mt) = (mean(&learned), mean(&truth));
    let cov: f64 = cells
        .iter()
        .map(|&s| (learned[s] - ml) * (truth[s] - mt))
        .sum();
    let var = |v: &[f64], m: f64| cells.iter().map(|&s| (v[s] - m).powi(2)).sum::<f64>();
    let corr = cov / (var(&learned, ml) * var(&truth, mt)).sqrt();
    eprintln!(
        "planted reward: NLL {:.3} -> {:.3} (truth {truth_nll:.3}), correlation of learned and true reward {corr:.3}",
        first.nll, last.nll
    );
    assert!(corr >= 0.9, "correlation {corr}");
}

/// Straight synthetic reaches from a start to two goals mirrored in y, on a grid symmetric in y.
fn mirrored() -> (Arc<GoalModel>, Vec<Vec<f64>>) {
    let r = 0.02;
    let grid = Grid::new([-0.01, -0.11, -0.01], r, [16, 11, 1]).unwrap();
    let start = [0.29, 0.0, 0.0];
    let goals = vec![vec![0.05, 0.1, 0.0], vec![0.05, -0.1, 0.0]];
    let trials: Vec<Trial> = (0..2)
        .map(|g| Trial {
            id: format!("t{g}"),
            participant: 0,
            goal: g,
            samples: (0..=30)
                .map(|i| {
                    let u = i as f64 / 30.0;
                    let p = (0..3)
                        .map(|k| start[k] + u * (goals[g][k] - start[k]))
                        .collect();
                    (u, p)
                })
                .collect(),
            gaze: Vec::new(),
        })
        .collect();
    let g3: Vec<[f64; 3]> = goals.iter().map(|g| [g[0], g[1], g[2]]).collect();
    let features = Features::build(&grid, &trials, &g3, &FeatureConfig::default()).unwrap();
    let goal_cells: Vec<usize> = g3.iter().map(|g| grid.cell_of(g)).collect();
    let paths = (0..2)
        .map(|g| {
            vec![hrigym_agents::irl::demos::trial_path(
                &grid,
                &trials[g],
                goal_cells[g],
            )]
        })
        .collect();
    let reward: Vec<Vec<f64>> = (0..2)
        .map(|g| {
            (0..grid.len())
                .map(|s| -(27f64.ln() + 0.1 + 3.0 * features.of(g, s)[0]))
                .collect()
        })
        .collect();
    let demos = Demos {
        grid,
        goals: g3,
        goal_cells,
        features,
        paths,
    };
    let model = GoalModel::new(demos, reward, &SoftViConfig::default()).unwrap();
    (Arc::new(model), goals)
}

fn posterior_after(model: &Arc<GoalModel>, goals: &[Vec<f64>], points: &[[f64; 3]]) -> Vec<f64> {
    let mut p = IrlPredictor::new("m", model.clone(), InferenceConfig::default(), None);
    for (i, z) in points.iter().enumerate() {
        p.observe(i as f64 * 0.02, z).unwrap();
    }
    p.predict(goals).unwrap().goals
}

#[test]
fn goal_inference_is_symmetric_under_mirrored_goals_and_converges_on_a_straight_reach() {
    let (model, goals) = mirrored();
    // Straight down the mirror line: the two goals stay equally likely.
    let mid: Vec<[f64; 3]> = (0..8).map(|i| [0.29 - 0.02 * i as f64, 0.0, 0.0]).collect();
    let p = posterior_after(&model, &goals, &mid);
    assert!((p[0] - 0.5).abs() < 1e-9, "{p:?}");
    // A path and its mirror image give mirrored posteriors.
    let bent: Vec<[f64; 3]> = (0..8)
        .map(|i| [0.29 - 0.02 * i as f64, 0.012 * i as f64, 0.0])
        .collect();
    let mirror: Vec<[f64; 3]> = bent.iter().map(|p| [p[0], -p[1], p[2]]).collect();
    let (a, b) = (
        posterior_after(&model, &goals, &bent),
        posterior_after(&model, &goals, &mirror),
    );
    assert!(
        (a[0] - b[1]).abs() < 1e-9 && (a[1] - b[0]).abs() < 1e-9,
        "{a:?} {b:?}"
    );
    assert!(a[0] > 0.5, "bending toward goal 0 favours it: {a:?}");
    // Straight to goal 1: p(1) rises toward 1 as the reach goes on.
    let mut last = 0.0;
    let mut seen = Vec::new();
    for n in [3usize, 6, 9, 12] {
        let pts: Vec<[f64; 3]> = (0..n)
            .map(|i| {
                let u = i as f64 / 12.0;
                [0.29 - u * 0.24, -0.1 * u, 0.0]
            })
            .collect();
        let p = posterior_after(&model, &goals, &pts)[1];
        seen.push(p);
        assert!(p >= last - 1e-12, "p(goal 1) fell: {seen:?}");
        last = p;
    }
    assert!(last > 0.99, "p(goal 1) at the end {last} ({seen:?})");
    // The forecast of a reach toward goal 1 moves toward it.
    let mut p = IrlPredictor::new("m", model.clone(), InferenceConfig::default(), None);
    for i in 0..6 {
        let u = i as f64 / 12.0;
        p.observe(i as f64 * 0.03, &[0.29 - u * 0.24, -0.1 * u, 0.0])
            .unwrap();
    }
    let here = [0.29 - 5.0 / 12.0 * 0.24, -0.1 * 5.0 / 12.0];
    let f = p.forecast(0.2).unwrap();
    let d = |q: &[f64]| ((q[0] - 0.05).powi(2) + (q[1] + 0.1).powi(2)).sqrt();
    assert!(d(&f) < d(&here), "forecast {f:?} from {here:?}");
}

#[test]
fn the_gaze_prior_follows_fixations_and_ignores_dropouts() {
    let cal = GazeCalibration {
        directions: vec![[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        sigma: 0.02,
    };
    let mut prior = GazePrior::new(cal, GazePriorConfig::default());
    let u = prior.prior();
    assert!(u.iter().all(|p| (p - 1.0 / 3.0).abs() < 1e-12));
    let obs = |t: f64, d: Option<[f64; 3]>| GazeObs {
        t,
        eye: [0.0; 3],
        direction: d,
        confidence: if d.is_some() { 0.9 } else { 0.0 },
    };
    for i in 0..10 {
        prior.observe(&obs(i as f64 / 60.0, Some([0.0, 0.9998, 0.02])));
    }
    let p = prior.prior();
    assert!(p[1] > 0.9, "{p:?}");
    // Dropouts only let the belief relax toward uniform (by the switch rate), never toward a goal.
    let before = prior.prior();
    prior.observe(&obs(11.0 / 60.0, None));
    let after = prior.prior();
    assert!(
        after[1] <= before[1] && after[1] > 0.85,
        "{before:?} -> {after:?}"
    );
    // The floor keeps every goal possible.
    assert!(after.iter().all(|p| *p >= 0.05 / 3.0 - 1e-12));
}

#[test]
fn the_demonstration_among_its_samples_has_the_proposal_s_probability_and_bounds_the_objective() {
    hrigym_agents::init_torch(None);
    let (model, _) = mirrored();
    let demos = &model.demos;
    let cfg = SmeirlConfig {
        demo_in_samples: true,
        ..Default::default()
    };
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    // The sampler's own log q of each path is what proposal_log_q computes for it.
    let start = demos.paths[0][0][0];
    for (path, lq) in sample_paths(demos, 0, start, 20, &cfg, &mut rng) {
        let again = proposal_log_q(demos, 0, &path, &cfg).unwrap();
        assert!((again - lq).abs() < 1e-9, "{again} vs {lq}");
    }
    // A stay is not a proposal move.
    assert_eq!(proposal_log_q(demos, 0, &[start, start], &cfg), None);
    // With each demonstration among its own samples, R(tau) - log Z <= ln(K + 1) + log q(tau)
    // for any weights, so L is bounded above: large weights cannot raise it without limit.
    let data = SmeirlData::new(demos, &cfg, &mut rng).unwrap();
    let bound: f64 = demos
        .paths
        .iter()
        .enumerate()
        .flat_map(|(g, ps)| ps.iter().map(move |p| (g, p)))
        .map(|(g, p)| proposal_log_q(demos, g, p, &cfg).unwrap())
        .sum::<f64>()
        / data.m as f64
        + ((cfg.samples_per_demo + 1) as f64).ln();
    let sm = Smeirl::new(data.width);
    for scale in [1.0, 10.0, 1e3] {
        tch::no_grad(|| {
            sm.w.shallow_clone().copy_(&tch::Tensor::from_slice(
                &[1.0f64, -1.0, 0.5, 1.0, 2.0].map(|v| v * scale),
            ));
        });
        let objective = -sm.loss(&data, 0.0).double_value(&[]);
        assert!(
            objective <= bound + 1e-9,
            "scale {scale}: L {objective} > {bound}"
        );
    }
}

#[test]
fn smeirl_objective_gradient_matches_finite_differences() {
    hrigym_agents::init_torch(None);
    let (model, goals) = mirrored();
    let demos = &model.demos;
    let cfg = SmeirlConfig {
        samples_per_demo: 50,
        ..Default::default()
    };
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let data = SmeirlData::new(demos, &cfg, &mut rng).unwrap();
    let sm = Smeirl::new(data.width);
    assert_eq!(
        data.width, 5,
        "the study's four features and the per-move constant"
    );
    tch::no_grad(|| {
        sm.w.shallow_clone()
            .copy_(&tch::Tensor::from_slice(&[-0.3f64, 0.2, 0.1, 0.4, -0.5]));
    });
    let loss = sm.loss(&data, cfg.l2);
    loss.backward();
    let grad = Vec::<f64>::try_from(sm.w.grad()).unwrap();
    let w0 = sm.weights().unwrap();
    let at = |w: &[f64]| {
        let s = Smeirl::new(data.width);
        tch::no_grad(|| {
            s.w.shallow_clone().copy_(&tch::Tensor::from_slice(w));
        });
        s.loss(&data, cfg.l2).double_value(&[])
    };
    for k in 0..data.width {
        let (mut up, mut down) = (w0.clone(), w0.clone());
        up[k] += 1e-6;
        down[k] -= 1e-6;
        let fd = (at(&up) - at(&down)) / 2e-6;
        assert!(
            (fd - grad[k]).abs() < 1e-5 * (1.0 + fd.abs()),
            "w{k}: {fd} vs {}",
            grad[k]
        );
    }
    assert_eq!(goals.len(), 2);
}

#[test]
fn the_study_features_are_four_and_defined_off_the_demonstrations_support() {
    let r = 0.02;
    let grid = Grid::new([-0.01, -0.11, -0.01], r, [16, 11, 1]).unwrap();
    let (start, goal) = ([0.29, 0.0, 0.0], [0.05, 0.1, 0.0]);
    // One straight reach with a bell-shaped speed profile (minimum jerk in time).
    let trial = Trial {
        id: "t".into(),
        participant: 0,
        goal: 0,
        samples: (0..=40)
            .map(|i| {
                let u = i as f64 / 40.0;
                let s = 10.0 * u.powi(3) - 15.0 * u.powi(4) + 6.0 * u.powi(5);
                (
                    u,
                    (0..3)
                        .map(|k| start[k] + s * (goal[k] - start[k]))
                        .collect(),
                )
            })
            .collect(),
        gaze: Vec::new(),
    };
    let build = |set| {
        let cfg = FeatureConfig {
            set,
            ..Default::default()
        };
        Features::build(&grid, std::slice::from_ref(&trial), &[goal], &cfg).unwrap()
    };
    let study = build(FeatureSet::Study);
    let density = build(FeatureSet::Density);
    assert_eq!((study.width(), density.width()), (4, 5));
    let (mut on, mut off) = (0, 0);
    for s in 0..grid.len() {
        let (a, b) = (study.of(0, s), density.of(0, s));
        assert_eq!(a[0], b[0], "distance is the same feature");
        if b[4] > 0.0 {
            // On the support both sets hold the same kinematics.
            on += 1;
            assert_eq!(&a[1..4], &b[1..4], "cell {s}");
        } else {
            // Off it the density set has none; the study's takes a supported cell's.
            off += 1;
            assert_eq!(&b[1..4], &[0.0; 3], "cell {s}");
            assert!(a[1] > 0.0, "cell {s}: speed {}", a[1]);
            assert!(
                (0..grid.len())
                    .any(|t| density.of(0, t)[4] > 0.0 && study.of(0, t)[1..4] == a[1..4]),
                "cell {s}: its kinematics are no supported cell's"
            );
        }
    }
    assert!(
        on > 10 && off > 50,
        "{on} supported and {off} unsupported cells"
    );
}

#[test]
fn the_forecast_rolls_out_the_predicted_goal_or_the_mixture() {
    let (model, goals) = mirrored();
    // Bending a little toward goal 0 (y > 0): goal 0 is predicted, goal 1 still possible.
    let bent: Vec<[f64; 3]> = (0..4)
        .map(|i| [0.29 - 0.02 * i as f64, 0.004 * i as f64, 0.0])
        .collect();
    let forecast = |forecast| {
        let cfg = InferenceConfig {
            forecast,
            ..Default::default()
        };
        let mut p = IrlPredictor::new("m", model.clone(), cfg, None);
        for (i, z) in bent.iter().enumerate() {
            p.observe(i as f64 * 0.02, z).unwrap();
        }
        (p.predict(&goals).unwrap().goals, p.forecast(0.3).unwrap())
    };
    assert_eq!(
        InferenceConfig::default().forecast,
        ForecastGoals::Predicted
    );
    let (post, predicted) = forecast(ForecastGoals::Predicted);
    let (_, mixture) = forecast(ForecastGoals::Mixture);
    assert!(post[0] > 0.5 && post[1] > 0.01, "{post:?}");
    // The predicted goal's rollout heads for goal 0; the mixture is pulled toward goal 1 by
    // p(1), so it lies between the two goals' rollouts.
    assert!(
        predicted[1] > mixture[1] + 1e-3,
        "predicted {predicted:?}, mixture {mixture:?}"
    );
    assert!(
        mixture[1] > -1e-9,
        "the mixture favours goal 0's side: {mixture:?}"
    );
}
