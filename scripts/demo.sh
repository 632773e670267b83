#!/usr/bin/env bash
# The main job (README): set up, build, generate the study-sized synthetic grasp dataset, run the
# grasp study's preprocessing, train the phase detector through `hrigym train` (a run folder with
# TensorBoard events and a checkpoint) and evaluate the prediction baselines with it, run the scripted
# and observation-only handover controllers and the telemanipulation controllers, train the attention
# and LSTM intent predictors briefly on generated telemanipulation data and run their delay-compensating
# policies, train InfoGAIL briefly on the preprocessed grasp study and score it by [infogail-thesis]'s
# evaluation, train PPO and DAgger briefly on handover-r2h and run their policies, render the scene, a
# reach-to-grasp, a handover, a telemanipulation episode and a handover with prediction overlays to MP4,
# and write a short report. Everything goes to out/ (replaced on every run).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bash scripts/setup.sh
cargo build --release --quiet
BIN=./target/release/hrigym
rm -rf out
mkdir -p out
$BIN data generate --kind grasp --seed 0 --out out/grasp_raw
$BIN data preprocess out/grasp_raw --out out/grasp_mdp
$BIN data generate --kind walk --seed 0 --out out/walk_raw
$BIN train phase-ann --dataset out/grasp_raw --out out/runs/phase-ann-reach > out/train_phase_ann.txt
$BIN train phase-ann --dataset out/walk_raw --task walk --out out/runs/phase-ann-walk > /dev/null
$BIN train medirl --dataset out/grasp_raw --out out/runs/medirl > out/train_medirl.txt
$BIN eval-predictors --task reach --dataset out/grasp_raw --out out/predict_reach --checkpoint out/runs/phase-ann-reach \
  --checkpoint out/runs/medirl
$BIN eval-predictors --task walk --dataset out/walk_raw --out out/predict_walk --checkpoint out/runs/phase-ann-walk
$BIN benchmark --suite walk --level study --out out/benchmark_walk > /dev/null
$BIN benchmark --suite reach --level study --participants 4 --per-goal 2 --out out/benchmark_reach > /dev/null
$BIN render --scene assets/scene.xml --camera front --seconds 3 --fps 30 --width 640 --height 480 \
  --out out/scene.mp4
$BIN render --motion grasp --cube 2 --goal 1 --camera sensor --seconds 2 --out out/grasp_episode.mp4
$BIN render --motion grasp --cube 2 --goal 2 --participant 5 --camera side --seconds 1.6 --overlay \
  --irl out/runs/medirl --gaze --out out/medirl_episode.mp4
$BIN eval-controllers --task handover-r2h --episodes 20 --seed 0 > out/controllers_r2h.md
$BIN render --task handover-r2h --controller oracle --seed 3 --camera side --out out/handover_episode.mp4
$BIN render --task handover-r2h --controller oracle --seed 3 --view front,handover_close,sensor \
  --width 320 --height 240 --out out/handover_tiles.mp4
$BIN eval-controllers --task handover-h2r --controller oracle --controller reactive --controller kalman-ca \
  --episodes 20 --seed 0 --out out/controllers_h2r > /dev/null
$BIN render --task handover-h2r --controller kalman-ca --overlay --seed 4 --camera side --out out/overlay_episode.mp4
$BIN train bip --task handover-r2h --episodes 40 --out out/runs/bip-r2h > out/train_bip.txt
$BIN eval-controllers --task handover-r2h --controller reactive --controller bip --controller ebip \
  --controller oracle --policy-run out/runs/bip-r2h --episodes 20 --seed 1000 > out/controllers_bip_r2h.md
$BIN render --task handover-r2h --controller bip --policy-run out/runs/bip-r2h --overlay --seed 1003 \
  --camera side --out out/bip_episode.mp4
$BIN render --task handover-r2h --compare --controller oracle --controller reactive --controller ebip \
  --policy-run out/runs/bip-r2h --seed 1000 --camera handover_close --overlay --width 320 --height 240 \
  --out out/compare_r2h.mp4 > out/compare_r2h.txt
$BIN eval-controllers --task telemanip --episodes 20 --seed 0 > out/controllers_telemanip.md
$BIN render --task telemanip --controller naive --seed 1 --camera dial_view --seconds 4 --out out/telemanip_episode.mp4
$BIN data generate --kind telemanip --operators 6 --episodes 10 --seed 0 --out out/telemanip_data > /dev/null
for m in attention lstm; do
  $BIN train intent --model $m --data out/telemanip_data --config assets/configs/intent_demo.toml \
    --out out/runs/intent-$m > out/train_intent_$m.txt
done
$BIN eval-intent --run out/runs/intent-attention --run out/runs/intent-lstm > out/intent_table.md
$BIN train infogail --data out/grasp_mdp --config assets/configs/infogail_demo.toml \
  --out out/runs/infogail-B-all > out/train_infogail.txt
$BIN eval-infogail --run out/runs/infogail-B-all --out out/infogail_eval > /dev/null
$BIN train ppo --config assets/configs/ppo_demo.toml --out out/runs/ppo-r2h > out/train_ppo.txt
$BIN train dagger --config assets/configs/dagger_demo.toml --out out/runs/dagger-r2h > out/train_dagger.txt
$BIN eval-controllers --task handover-r2h --controller reactive --policy out/runs/ppo-r2h \
  --policy out/runs/dagger-r2h --episodes 10 --seed 1000 > out/controllers_ppo.md
$BIN eval-controllers --task telemanip --controller naive --controller oracle --policy out/runs/intent-attention \
  --policy out/runs/intent-lstm --episodes 20 --seed 1000 > out/controllers_intent.md
$BIN render --task telemanip --policy out/runs/intent-attention --overlay --seed 1001 --camera dial_view \
  --out out/intent_episode.mp4
{
  echo "# hrigym demo report"
  echo
  echo "- grasp dataset: out/grasp_raw ($(($(wc -l < out/grasp_raw/manifest.csv) - 1)) movements, OpenPose CSV layout)"
  echo "- preprocessed MDP arrays: out/grasp_mdp (summary.json below)"
  echo "- walking dataset: out/walk_raw ($(($(wc -l < out/walk_raw/manifest.csv) - 1)) paths)"
  echo "- phase detector runs (hrigym train: config, metrics.jsonl, TensorBoard events in tb/, checkpoint, plots):"
  echo "  out/runs/phase-ann-reach, out/runs/phase-ann-walk ($(head -1 out/train_phase_ann.txt))"
  echo "- predictor reports (the phase detector loaded from its run): out/predict_reach/report.md, out/predict_walk/report.md"
  echo "- leaderboards of the study-level synthetic human (95 % bootstrap intervals): out/benchmark_walk/leaderboard.md,"
  echo "  out/benchmark_reach/leaderboard.md (4 participants: wide intervals; the full suite is hrigym benchmark --suite all)"
  echo "- MEDIRL run (reward and value maps in plots/): out/runs/medirl ($(head -1 out/train_medirl.txt)); SMEIRL trained inside eval-predictors"
  echo "- videos: out/scene.mp4 (showcase), out/grasp_episode.mp4 (synthetic reach-to-grasp, sensor camera),"
  echo "  out/handover_episode.mp4 (robot-to-human handover, oracle controller),"
  echo "  out/handover_tiles.mp4 (the same episode from the front, the handover_close camera and the sensor, tiled),"
  echo "  out/medirl_episode.mp4 (a reach with MEDIRL's p(G) per goal in orange, its forecast path in blue, the eye tracker's gaze in yellow),"
  echo "  out/telemanip_episode.mp4 (glove telemanipulation of the dial over a 70 ms network, naive controller),"
  echo "  out/overlay_episode.mp4 (human-to-robot handover by the observation-only kalman-ca policy, with the true"
  echo "  goal in green, its predicted stop point in orange and its forecast path in blue),"
  echo "  out/bip_episode.mp4 (robot-to-human handover by the observation-only bip policy: predicted handover"
  echo "  point in orange, predicted path of the cube in blue)"
  echo "  out/intent_episode.mp4 (telemanipulation by predictive-attention: intended angle green, received white,"
  echo "  commanded from the prediction orange, on the dial)"
  echo "  out/compare_r2h.mp4 (oracle, reactive and ebip on seed 1000 side by side, close up, each tile ending on its"
  echo "  outcome: $(grep '^tile' out/compare_r2h.txt | cut -d" " -f3- | paste -sd";" - | sed "s/;/; /g"))"
  echo "- intent runs (telemanip data of 6 operators, 5 epochs each): out/runs/intent-attention ($(head -1 out/train_intent_attention.txt)),"
  echo "  out/runs/intent-lstm ($(head -1 out/train_intent_lstm.txt))"
  echo "- BIP run (oracle demonstrations, primitive, plots/primitive.png): out/runs/bip-r2h ($(head -1 out/train_bip.txt))"
  echo "- InfoGAIL run (dataset B, all features; 5-fold BC then 150 episodes of 2000 pairs; figures fig_*.png):"
  echo "  out/runs/infogail-B-all ($(head -1 out/train_infogail.txt)); evaluation out/infogail_eval/report.md"
  echo "- PPO run (8192 env steps on handover-r2h, a demonstration of the machinery, not a trained policy): out/runs/ppo-r2h ($(head -1 out/train_ppo.txt))"
  echo "- DAgger run (3 iterations of 8 episodes: the privileged oracle labels what the observation-only student visits): out/runs/dagger-r2h ($(head -1 out/train_dagger.txt))"
  echo
  echo '```json'
  cat out/grasp_mdp/summary.json
  echo '```'
  echo
  sed -n '/## Accuracy/,/## Sensitivity/p' out/predict_reach/report.md
  echo
  echo "## Robot-to-human handover: BIP and eBIP (observation only) beside the scripted controllers (20 episodes, unseen participants)"
  echo
  cat out/controllers_bip_r2h.md
  echo
  echo "## Scripted handover controllers (20 episodes)"
  echo
  cat out/controllers_r2h.md
  echo
  echo "## Human-to-robot handover: scripted (privileged) controllers and the observation-only kalman-ca (20 episodes)"
  echo
  sed -n '/^| controller/,/^$/p' out/controllers_h2r/report.md
  echo
  echo "## Telemanipulation controllers (20 episodes)"
  echo
  cat out/controllers_telemanip.md
  echo
  echo "## Telemanipulation intent lookahead: MSE per lookahead (briefly trained; test operators unseen)"
  echo
  sed -n '/^Test operators/,/^Training operators/p' out/intent_table.md | sed '$d'
  echo "## Delay compensation: the predictive policies beside naive and oracle (20 episodes, seeds 1000-1019)"
  echo
  cat out/controllers_intent.md
  echo
  echo "## InfoGAIL (briefly trained): size recovery from partial reaches, beside the baseline and [infogail-thesis]"
  echo
  sed -n '/^Size recovery/,/^Posterior on expert/p' out/infogail_eval/report.md
  echo
  echo "## PPO after 8192 env steps and DAgger after 3 iterations, beside the reactive controller (10 episodes, seeds 1000-1009)"
  echo
  cat out/controllers_ppo.md
} > out/report.md
echo "demo report: $(pwd)/out/report.md"
echo "demo videos: $(pwd)/out/scene.mp4 $(pwd)/out/grasp_episode.mp4 $(pwd)/out/handover_episode.mp4 $(pwd)/out/handover_tiles.mp4 $(pwd)/out/compare_r2h.mp4 $(pwd)/out/telemanip_episode.mp4 $(pwd)/out/overlay_episode.mp4 $(pwd)/out/bip_episode.mp4 $(pwd)/out/intent_episode.mp4 $(pwd)/out/medirl_episode.mp4"
